#pragma once
// The record of one alignment run (issue 3, "Sessions"): the station, the
// target, the method, every read, the spectra and metrics before and after,
// and the result. Saved as one JSON document; while a run goes on it is
// journaled (JSON Lines, one line per read, written through before the read
// returns) so a crash or an unplugged board loses at most the read in flight.
// Format: README.md, "Session files".
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "metrics.hpp"
#include "objective.hpp"
#include "spectrum.hpp"

namespace ringalign {

// Bump when a field changes meaning or a required field is added; files with a
// newer version are refused with a clear error rather than half-read.
constexpr int kSessionSchemaVersion = 1;

struct SessionRead {
    std::string stage;            // the method's stage ("through-pass", "nelder-mead", ...)
    std::vector<double> codes;    // heater settings applied for this read
    Reading reading;              // drop and through, in the station's units
    double timeS = 0;             // seconds since the run started
};

// What the engineer says about a run: which die, who, anything else.
struct SessionLabels {
    std::string sampleId;         // "wafer 7, die B3", as the lab names its samples
    std::string operatorName;     // who ran it
    std::string notes;            // free text, may hold newlines
};

// The unit of readings from a session file that does not name one: every
// station before units were recorded read volts at the ADC.
constexpr const char* kDefaultReadingUnit = "V";

struct Session {
    int schemaVersion = kSessionSchemaVersion;
    std::string createdUtc;       // ISO 8601, e.g. 2026-12-13T07:10:26Z (utcTimestampNow())
    SessionLabels labels;         // sample_id, operator, notes ("" when not given)
    std::string softwareVersion;  // the RingAlign that measured it ("0.1.0"); "" in older files
    std::string station;          // "simulator: die C", "board /dev/ttyACM0 + TSL-570 /dev/ttyUSB0", ...
    // The instruments' own identity: board name and firmware version, the
    // laser's *IDN? reply. Empty on a simulator and in older files.
    std::string boardFirmware, laserIdn;
    // The unit of every read's drop and thru numbers ("V": volts at the ADC).
    std::string dropUnit = kDefaultReadingUnit, thruUnit = kDefaultReadingUnit;
    nlohmann::json profile;       // the station profile the run used (object), null if none
    nlohmann::json calibration;   // how readings map to transmission (the detector chain), null if unknown
    std::string method;           // "paper", "fast", ...
    double targetNm = std::numeric_limits<double>::quiet_NaN();
    nlohmann::json chip;          // simulators: chipToJson's object; null otherwise
    nlohmann::json parameters;    // the method's parameters (object), null if none
    nlohmann::json result;        // success, reads, seconds, codes, voltages_v, phase_error_rad, error, aborted
    std::vector<SessionRead> reads;
    Spectrum spectrumBefore, spectrumAfter;  // empty when not measured
    PassbandMetrics metricsBefore, metricsAfter;
    // true for a finished session file; false for one recovered from a journal
    // (the run was cut off before SessionJournal::finish()).
    bool complete = false;
};

// The whole session as a JSON document (the session file's text).
std::string sessionToJson(const Session& session);
// Parses a session file's text; `origin` (usually the path) prefixes every
// error. Throws InputError naming the field: not a session, missing or newer
// schema_version, malformed fields.
Session sessionFromJson(const std::string& text, const std::string& origin);

// Atomic: writes a temporary file in the same directory, fsyncs it, renames it
// over `path`. On any failure the old file at `path` is left as it was and
// InputError names the path and the reason.
void saveSession(const Session& session, const std::string& path);
// The same for any text file (a station profile): InputError "PATH: WHAT: reason".
void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what);
// Accepts a complete session file or a journal (recognised by its header line).
Session loadSession(const std::string& path);

// Where the journal of a session that will be saved to `sessionPath` lives.
std::string journalPathFor(const std::string& sessionPath);

// Journals a run to journalPathFor(sessionPath) while it goes on. Thread-confined:
// use it from the thread that reads (the Objective's read observer runs there).
class SessionJournal {
public:
    // Creates the journal and writes the header line (every field of `header`
    // except its reads, which are appended as read lines). Throws InputError if
    // the journal cannot be created, or if one is already there (a run that was
    // cut off: it is never overwritten).
    SessionJournal(const std::string& sessionPath, const Session& header);
    ~SessionJournal();  // closes the journal and leaves it on disk unless finished
    SessionJournal(const SessionJournal&) = delete;
    SessionJournal& operator=(const SessionJournal&) = delete;

    // One line, handed to the kernel (write(2)) before returning: a crash of the
    // process loses at most the read in flight. Throws InputError on a write error.
    void append(const SessionRead& read);
    // Records fields learnt after the start (spectrum and metrics before, a partial
    // result): appends a header line with every field of `header` but its reads;
    // loading the journal takes the latest header line and all the reads.
    void updateHeader(const Session& header);
    // Writes `complete` atomically (saveSession) to the session path, marked
    // complete, and removes the journal. If complete.reads is empty the reads
    // appended to this journal are written. On failure the journal is kept.
    void finish(const Session& complete);

    const std::string& journalPath() const { return journalPath_; }
    const std::string& sessionPath() const { return sessionPath_; }
    const std::vector<SessionRead>& reads() const { return reads_; }
    bool finished() const { return finished_; }

private:
    std::string sessionPath_, journalPath_;
    std::vector<SessionRead> reads_;
    int fd_ = -1;
    bool finished_ = false;
};

// Loads a journal. A journal cut anywhere (even mid-line) loads every read it
// holds whole; the result has complete = false. A malformed line before the
// last gives InputError naming the line number.
Session loadJournal(const std::string& path);

// metricsJson's object back to PassbandMetrics (null -> NaN, a missing key -> NaN).
PassbandMetrics metricsFromJson(const nlohmann::json& object, const std::string& origin);

// What a session says about its measurement, by the file's key names, in
// order: sample_id, operator, notes, software_version, created_utc, station,
// board_firmware, laser_idn, method, target_nm (a number, null if unknown),
// drop_unit, thru_unit, profile and calibration (objects or null), complete.
// The `#` lines of a CSV export and the root attributes of an HDF5 export.
std::vector<std::pair<std::string, nlohmann::json>> sessionMetadata(const Session& session);

// sessionMetadata as the "#" lines of a CSV export, "key: value" with the
// value as JSON ("sample_id: \"B3\"", "target_nm: 1550.6"), so no line breaks.
std::vector<std::string> sessionCsvComments(const Session& session);
// Where the spectrum before a run goes beside a CSV export at `path`: NAME-initial.csv.
std::string initialSpectrumCsvPath(const std::string& path);
// The session's spectra as CSV with sessionCsvComments: the spectrum after
// the run (the one before, if the run ended first) to `path`, and the one
// before to initialSpectrumCsvPath(path) when both were measured. Returns the
// paths written; InputError if there is no spectrum or a file cannot be written.
std::vector<std::string> exportSessionSpectraCsv(const Session& session, const std::string& path);

// The current UTC time as ISO 8601 with seconds, e.g. 2026-12-13T07:10:26Z.
std::string utcTimestampNow();

}  // namespace ringalign
