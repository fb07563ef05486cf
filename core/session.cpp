#include "session.hpp"
#include "session_result.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <ctime>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <utility>

#include "error.hpp"
#include "json_fields.hpp"

namespace ringalign {

namespace {

using nlohmann::json;

constexpr const char* kSessionFormat = "ringalign-session";
constexpr const char* kJournalFormat = "ringalign-journal";
// Every journal starts with exactly these bytes (headerLine writes "format" first).
constexpr const char* kJournalPrefix = "{\"format\":\"ringalign-journal\"";

const double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string systemError(const std::string& path, const std::string& what) {
    return path + ": " + what + ": " + std::strerror(errno);
}

// JSON has no NaN: unknown figures are written as null and read back as NaN.
json numberOrNull(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

bool toNumberOrNull(const json& v, double& out) {
    if (v.is_null()) {
        out = kNaN;
        return true;
    }
    if (!v.is_number()) return false;
    out = v.get<double>();
    return true;
}

double numberOrNullField(const json& object, const char* key, const std::string& origin) {
    double out;
    if (!toNumberOrNull(json_fields::require(object, key, origin), out))
        throw InputError(origin + ": field '" + key + "' must be a number or null");
    return out;
}

std::string stringField(const json& object, const char* key, const std::string& origin) {
    const json& v = json_fields::require(object, key, origin);
    if (!v.is_string()) throw InputError(origin + ": field '" + key + "' must be a string");
    return v.get<std::string>();
}

std::string optionalStringField(const json& object, const char* key, const char* fallback, const std::string& origin) {
    if (!object.contains(key)) return fallback;
    return stringField(object, key, origin);
}

json optionalObjectField(const json& object, const char* key, const std::string& origin) {
    const json v = object.value(key, json());
    if (!v.is_null() && !v.is_object()) throw InputError(origin + ": field '" + key + "' must be an object or null");
    return v;
}

json numbersOrNull(const std::vector<double>& values) {
    json a = json::array();
    for (double v : values) a.push_back(numberOrNull(v));
    return a;
}

std::vector<double> numbersOrNullField(const json& object, const char* key, const std::string& origin) {
    const json& v = json_fields::require(object, key, origin);
    if (!v.is_array()) throw InputError(origin + ": field '" + key + "' must be an array of numbers");
    std::vector<double> out(v.size());
    for (size_t i = 0; i < v.size(); ++i)
        if (!toNumberOrNull(v[i], out[i]))
            throw InputError(origin + ": field '" + key + "' element " + std::to_string(i) + " must be a number");
    return out;
}

json spectrumJson(const Spectrum& s) {
    return json{{"wavelength_nm", numbersOrNull(s.wavelengthNm)},
                {"drop_db", numbersOrNull(s.dropDb)},
                {"thru_db", numbersOrNull(s.thruDb)}};
}

Spectrum spectrumFromJson(const json& v, const std::string& origin) {
    if (v.is_null()) return {};
    if (!v.is_object()) throw InputError(origin + ": must be an object or null");
    Spectrum s;
    s.wavelengthNm = numbersOrNullField(v, "wavelength_nm", origin);
    s.dropDb = numbersOrNullField(v, "drop_db", origin);
    s.thruDb = numbersOrNullField(v, "thru_db", origin);
    if (s.dropDb.size() != s.size() || s.thruDb.size() != s.size())
        throw InputError(origin + ": wavelength_nm, drop_db and thru_db must have the same length (" +
                         std::to_string(s.size()) + ", " + std::to_string(s.dropDb.size()) + ", " +
                         std::to_string(s.thruDb.size()) + ")");
    return s;
}

// A read row: [stage, time_s, drop, thru, code_0, code_1, ...]. In the session
// file `stage` is an index into read_stages (13,000 reads stay small); in the
// journal it is the stage's name, so that every line stands alone.
// Heater codes are integers on hardware: written as such ("120", not "120.0").
json codeJson(double c) {
    if (c == std::floor(c) && std::fabs(c) < 9e15 && !(c == 0 && std::signbit(c)))
        return json(static_cast<long long>(c));
    return numberOrNull(c);
}

json readRow(const SessionRead& r, json stage) {
    json row = json::array();
    row.push_back(std::move(stage));
    row.push_back(numberOrNull(r.timeS));
    row.push_back(numberOrNull(r.reading.drop));
    row.push_back(numberOrNull(r.reading.thru));
    for (double c : r.codes) row.push_back(codeJson(c));
    return row;
}

// Fills everything but the stage; returns an empty string on success, else what is wrong.
std::string parseReadRow(const json& row, SessionRead& r) {
    if (!row.is_array() || row.size() < 4) return "a read must be [stage, time_s, drop, thru, codes...]";
    if (!toNumberOrNull(row[1], r.timeS)) return "time_s must be a number";
    if (!toNumberOrNull(row[2], r.reading.drop)) return "drop must be a number";
    if (!toNumberOrNull(row[3], r.reading.thru)) return "thru must be a number";
    r.codes.resize(row.size() - 4);
    for (size_t i = 4; i < row.size(); ++i)
        if (!toNumberOrNull(row[i], r.codes[i - 4])) return "code " + std::to_string(i - 4) + " must be a number";
    return {};
}

const json kReadColumns = json::array({"stage", "time_s", "drop", "thru", "codes..."});

// What the session says about what was measured: the header's fields that
// the exports carry as metadata too (sessionMetadata).
std::vector<std::pair<std::string, json>> measurementFields(const Session& s) {
    return {
        {"sample_id", s.labels.sampleId},  // first: what a CSV reader sees at the top
        {"operator", s.labels.operatorName},
        {"notes", s.labels.notes},
        {"software_version", s.softwareVersion},
        {"created_utc", s.createdUtc},
        {"station", s.station},
        {"board_firmware", s.boardFirmware},
        {"laser_idn", s.laserIdn},
        {"method", s.method},
        {"target_nm", numberOrNull(s.targetNm)},
        {"drop_unit", s.dropUnit},
        {"thru_unit", s.thruUnit},
        {"profile", s.profile},
        {"calibration", s.calibration},
    };
}

// Every field but the reads, in the order they are written (readers do not care;
// people reading the file do).
std::vector<std::pair<std::string, json>> headerFields(const Session& s, const char* format) {
    std::vector<std::pair<std::string, json>> fields = {{"format", format}, {"schema_version", s.schemaVersion}};
    for (auto& field : measurementFields(s)) fields.push_back(std::move(field));
    std::vector<std::pair<std::string, json>> rest = {
        {"parameters", s.parameters},
        {"result", s.result},
        {"metrics_before", metricsJson(s.metricsBefore)},
        {"metrics_after", metricsJson(s.metricsAfter)},
        {"chip", s.chip},
        {"spectrum_before", spectrumJson(s.spectrumBefore)},
        {"spectrum_after", spectrumJson(s.spectrumAfter)},
        {"read_columns", kReadColumns},
    };
    for (auto& field : rest) fields.push_back(std::move(field));
    return fields;
}

std::string quoted(const std::string& key) { return json(key).dump(); }

// The header line of a journal: one compact object, "format" first.
std::string journalHeaderLine(const Session& s) {
    std::string line = "{";
    bool first = true;
    for (const auto& [key, value] : headerFields(s, kJournalFormat)) {
        if (!first) line += ',';
        first = false;
        line += quoted(key) + ":" + value.dump();
    }
    return line + "}\n";
}

void checkSchemaVersion(const json& doc, const std::string& origin) {
    const int version = json_fields::integer(doc, "schema_version", origin);
    if (version > kSessionSchemaVersion)
        throw InputError(origin + ": schema_version " + std::to_string(version) +
                         " is newer than this RingAlign reads (" + std::to_string(kSessionSchemaVersion) +
                         "); open it with a newer RingAlign");
    if (version < 1) throw InputError(origin + ": invalid schema_version " + std::to_string(version));
}

// The fields a session file and a journal header share.
Session headerFromJson(const json& doc, const std::string& origin) {
    Session s;
    s.schemaVersion = json_fields::integer(doc, "schema_version", origin);
    s.createdUtc = stringField(doc, "created_utc", origin);
    s.station = stringField(doc, "station", origin);
    s.method = stringField(doc, "method", origin);
    s.targetNm = numberOrNullField(doc, "target_nm", origin);
    // Added in 0.1.0 after the first sessions were written: optional, so older files open.
    s.labels.sampleId = optionalStringField(doc, "sample_id", "", origin);
    s.labels.operatorName = optionalStringField(doc, "operator", "", origin);
    s.labels.notes = optionalStringField(doc, "notes", "", origin);
    s.softwareVersion = optionalStringField(doc, "software_version", "", origin);
    s.boardFirmware = optionalStringField(doc, "board_firmware", "", origin);
    s.laserIdn = optionalStringField(doc, "laser_idn", "", origin);
    s.dropUnit = optionalStringField(doc, "drop_unit", kDefaultReadingUnit, origin);
    s.thruUnit = optionalStringField(doc, "thru_unit", kDefaultReadingUnit, origin);
    s.profile = optionalObjectField(doc, "profile", origin);
    s.calibration = optionalObjectField(doc, "calibration", origin);
    s.parameters = doc.value("parameters", json());
    s.result = doc.value("result", json());
    sessionResultFromJson(s.result, origin + ": result");  // a malformed result is refused here, named
    s.chip = doc.value("chip", json());
    if (doc.contains("metrics_before")) s.metricsBefore = metricsFromJson(doc["metrics_before"], origin + ": metrics_before");
    if (doc.contains("metrics_after")) s.metricsAfter = metricsFromJson(doc["metrics_after"], origin + ": metrics_after");
    if (doc.contains("spectrum_before"))
        s.spectrumBefore = spectrumFromJson(doc["spectrum_before"], origin + ": spectrum_before");
    if (doc.contains("spectrum_after"))
        s.spectrumAfter = spectrumFromJson(doc["spectrum_after"], origin + ": spectrum_after");
    return s;
}

// What a document claims to be; InputError when it is not a RingAlign session at all.
std::string formatOf(const json& doc, const std::string& origin) {
    const auto it = doc.is_object() ? doc.find("format") : doc.end();
    if (!doc.is_object() || it == doc.end() || !it->is_string() ||
        (*it != kSessionFormat && *it != kJournalFormat))
        throw InputError(origin + ": not a RingAlign session (expected \"format\": \"" + kSessionFormat + "\")");
    return it->get<std::string>();
}

bool looksLikeJournal(const std::string& text) {
    return text.compare(0, std::strlen(kJournalPrefix), kJournalPrefix) == 0;
}

Session journalFromText(const std::string& text, const std::string& origin) {
    if (text.empty()) throw InputError(origin + ": empty file");
    size_t begin = 0;
    int lineNo = 0;
    Session s;
    while (begin < text.size()) {
        const size_t newline = text.find('\n', begin);
        const bool terminated = newline != std::string::npos;
        const size_t end = terminated ? newline : text.size();
        const std::string line = text.substr(begin, end - begin);
        begin = terminated ? newline + 1 : text.size();
        ++lineNo;
        const std::string where = origin + ": line " + std::to_string(lineNo);
        // An unterminated last line is the read in flight when the run was cut
        // off: kept if it happens to be whole, otherwise dropped.
        const json doc = json::parse(line, nullptr, false);
        if (lineNo == 1) {
            if (doc.is_discarded()) {
                if (!terminated)
                    throw InputError(where + ": the journal's header line is cut off; the journal holds no reads");
                throw InputError(where + ": the journal's header line is not valid JSON");
            }
        }
        if (line.empty() && lineNo > 1) continue;
        if (doc.is_discarded()) {
            if (!terminated) break;
            throw InputError(where + ": not valid JSON");
        }
        if (doc.is_object() || lineNo == 1) {
            // The header, or a later header line (SessionJournal::updateHeader): the latest wins.
            if (formatOf(doc, where) != kJournalFormat) throw InputError(where + ": not a RingAlign journal");
            checkSchemaVersion(doc, where);
            std::vector<SessionRead> reads = std::move(s.reads);
            s = headerFromJson(doc, where);
            s.reads = std::move(reads);
            continue;
        }
        SessionRead r;
        std::string problem = parseReadRow(doc, r);
        if (problem.empty() && !doc[0].is_string()) problem = "stage must be a string";
        if (!problem.empty()) {
            if (!terminated) break;
            throw InputError(where + ": " + problem);
        }
        r.stage = doc[0].get<std::string>();
        s.reads.push_back(std::move(r));
    }
    s.complete = false;
    return s;
}

std::string readWholeFile(const std::string& path) {
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(path + ": is a directory");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw InputError(systemError(path, "cannot open file"));
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw InputError(systemError(path, "read failed"));
    return text.str();
}

// write(2) until all is written (a regular file may take it in pieces).
bool writeAll(int fd, const char* data, size_t size) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            return false;
        }
        data += n;
        size -= static_cast<size_t>(n);
    }
    return true;
}

std::string directoryOf(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    if (slash == std::string::npos) return ".";
    if (slash == 0) return "/";
    return path.substr(0, slash);
}

}  // namespace

PassbandMetrics metricsFromJson(const json& object, const std::string& origin) {
    if (object.is_null()) return {};
    if (!object.is_object()) throw InputError(origin + ": metrics must be an object");
    PassbandMetrics m;
    const std::pair<const char*, double*> fields[] = {
        {"center_nm", &m.centerNm},   {"insertion_loss_db", &m.insertionLossDb},
        {"fsr_nm", &m.fsrNm},         {"bw_1db_nm", &m.bw1dbNm},
        {"bw_3db_nm", &m.bw3dbNm},    {"ripple_db", &m.rippleDb},
        {"thru_extinction_db", &m.thruExtinctionDb},
    };
    for (const auto& [key, target] : fields)
        if (object.contains(key)) *target = numberOrNullField(object, key, origin);
    return m;
}

std::string sessionToJson(const Session& s) {
    // Hand-laid out: one top-level field per line and one read per line, so the
    // file stays small and readable (json::dump(2) would put every number on a line).
    std::string out = "{\n";
    for (const auto& [key, value] : headerFields(s, kSessionFormat))
        out += "  " + quoted(key) + ": " + value.dump() + ",\n";
    out += "  \"complete\": " + std::string(s.complete ? "true" : "false") + ",\n";

    std::map<std::string, int> stageIndex;
    json stages = json::array();
    for (const SessionRead& r : s.reads)
        if (stageIndex.emplace(r.stage, static_cast<int>(stageIndex.size())).second) stages.push_back(r.stage);
    out += "  \"read_stages\": " + stages.dump() + ",\n";
    out += "  \"reads\": [";
    for (size_t i = 0; i < s.reads.size(); ++i) {
        out += i ? ",\n    " : "\n    ";
        out += readRow(s.reads[i], stageIndex[s.reads[i].stage]).dump();
    }
    out += s.reads.empty() ? "]\n}\n" : "\n  ]\n}\n";
    return out;
}

Session sessionFromJson(const std::string& text, const std::string& origin) {
    if (looksLikeJournal(text)) return journalFromText(text, origin);
    if (text.find_first_not_of(" \t\r\n") == std::string::npos) throw InputError(origin + ": empty file");
    const json doc = json_fields::parse(text, origin);
    if (formatOf(doc, origin) == kJournalFormat) return journalFromText(text, origin);
    checkSchemaVersion(doc, origin);
    Session s = headerFromJson(doc, origin);
    const json& complete = json_fields::require(doc, "complete", origin);
    if (!complete.is_boolean()) throw InputError(origin + ": field 'complete' must be true or false");
    s.complete = complete.get<bool>();

    const json& stagesJson = json_fields::require(doc, "read_stages", origin);
    if (!stagesJson.is_array()) throw InputError(origin + ": field 'read_stages' must be an array of strings");
    std::vector<std::string> stages;
    for (const json& st : stagesJson) {
        if (!st.is_string()) throw InputError(origin + ": field 'read_stages' must hold only strings");
        stages.push_back(st.get<std::string>());
    }
    const json& reads = json_fields::require(doc, "reads", origin);
    if (!reads.is_array()) throw InputError(origin + ": field 'reads' must be an array");
    s.reads.resize(reads.size());
    for (size_t i = 0; i < reads.size(); ++i) {
        std::string problem = parseReadRow(reads[i], s.reads[i]);
        if (problem.empty()) {
            const json& stage = reads[i][0];
            if (!stage.is_number_integer() || stage.get<long long>() < 0 ||
                stage.get<long long>() >= static_cast<long long>(stages.size()))
                problem = "stage must be an index into read_stages";
            else
                s.reads[i].stage = stages[stage.get<size_t>()];
        }
        if (!problem.empty()) throw InputError(origin + ": reads[" + std::to_string(i) + "]: " + problem);
    }
    return s;
}

void writeFileAtomically(const std::string& path, const std::string& text, const std::string& what) {
    struct stat st;
    if (::stat(path.c_str(), &st) == 0 && S_ISDIR(st.st_mode)) throw InputError(path + ": " + what + ": is a directory");

    // A unique temporary beside the target: rename(2) is atomic only within a file system.
    static std::atomic<unsigned> counter{0};
    const std::string tmp =
        path + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter.fetch_add(1));
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) throw InputError(systemError(path, what + ": cannot create a temporary file"));
    const auto fail = [&](const char* why) {
        const std::string message = systemError(path, what + ": " + why);
        if (fd >= 0) ::close(fd);
        ::unlink(tmp.c_str());
        throw InputError(message);
    };
    if (!writeAll(fd, text.data(), text.size())) fail("write failed");
    if (::fsync(fd) != 0) fail("fsync failed");
    if (::close(fd) != 0) {
        const std::string message = systemError(path, what + ": close failed");
        ::unlink(tmp.c_str());
        throw InputError(message);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string message = systemError(path, what + ": rename failed");
        ::unlink(tmp.c_str());
        throw InputError(message);
    }
    // Make the rename itself durable; failing here leaves a good file, so it is not an error.
    const int dir = ::open(directoryOf(path).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (dir >= 0) {
        ::fsync(dir);
        ::close(dir);
    }
}

void saveSession(const Session& session, const std::string& path) {
    writeFileAtomically(path, sessionToJson(session), "cannot save session");
}

Session loadSession(const std::string& path) { return sessionFromJson(readWholeFile(path), path); }

Session loadJournal(const std::string& path) {
    const std::string text = readWholeFile(path);
    if (!looksLikeJournal(text)) {
        // Still name the problem precisely: a session file, garbage, or empty.
        if (text.empty()) throw InputError(path + ": empty file");
        const json first = json::parse(text.substr(0, text.find('\n')), nullptr, false);
        if (first.is_discarded() || formatOf(first, path + ": line 1") != kJournalFormat)
            throw InputError(path + ": line 1: not a RingAlign journal (expected a header line starting " +
                             kJournalPrefix + ")");
    }
    return journalFromText(text, path);
}

std::string journalPathFor(const std::string& sessionPath) { return sessionPath + ".journal"; }

SessionJournal::SessionJournal(const std::string& sessionPath, const Session& header)
    : sessionPath_(sessionPath), journalPath_(journalPathFor(sessionPath)) {
    // O_EXCL: a journal already there is a run that was cut off (or one still going); never overwrite it.
    fd_ = ::open(journalPath_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd_ < 0 && errno == EEXIST)
        throw InputError(journalPath_ +
                         ": a journal of an earlier run that was cut off is still there; open it (it holds that "
                         "run's reads) or remove it before starting a new run with this session file");
    if (fd_ < 0) throw InputError(systemError(journalPath_, "cannot create session journal"));
    const std::string line = journalHeaderLine(header);
    // The header is synced so that the journal is there to recover whatever follows.
    if (!writeAll(fd_, line.data(), line.size()) || ::fsync(fd_) != 0) {
        const std::string message = systemError(journalPath_, "cannot write session journal");
        ::close(fd_);
        fd_ = -1;
        throw InputError(message);
    }
    for (const SessionRead& r : header.reads) append(r);
}

SessionJournal::~SessionJournal() {
    if (fd_ >= 0) ::close(fd_);
}

void SessionJournal::append(const SessionRead& read) {
    if (fd_ < 0) throw std::logic_error("SessionJournal::append after finish()");
    const std::string line = readRow(read, read.stage).dump() + "\n";
    if (!writeAll(fd_, line.data(), line.size()))
        throw InputError(systemError(journalPath_, "session journal write failed"));
    reads_.push_back(read);
}

void SessionJournal::updateHeader(const Session& header) {
    if (fd_ < 0) throw std::logic_error("SessionJournal::updateHeader after finish()");
    const std::string line = journalHeaderLine(header);
    if (!writeAll(fd_, line.data(), line.size()))
        throw InputError(systemError(journalPath_, "session journal write failed"));
}

void SessionJournal::finish(const Session& complete) {
    if (fd_ < 0) throw std::logic_error("SessionJournal::finish called twice");
    Session s = complete;
    s.complete = true;
    if (s.reads.empty()) s.reads = reads_;
    saveSession(s, sessionPath_);  // throws with the journal still in place
    ::close(fd_);
    fd_ = -1;
    ::unlink(journalPath_.c_str());
    finished_ = true;
}

std::vector<std::pair<std::string, json>> sessionMetadata(const Session& s) {
    std::vector<std::pair<std::string, json>> fields = measurementFields(s);
    fields.emplace_back("complete", s.complete);
    return fields;
}

std::vector<std::string> sessionCsvComments(const Session& s) {
    std::vector<std::string> lines;
    for (const auto& [key, value] : sessionMetadata(s)) lines.push_back(key + ": " + value.dump());
    return lines;
}

std::string initialSpectrumCsvPath(const std::string& path) {
    const size_t slash = path.find_last_of('/');
    const size_t dot = path.find_last_of('.');
    const bool hasSuffix = dot != std::string::npos && (slash == std::string::npos || dot > slash + 1);
    return (hasSuffix ? path.substr(0, dot) : path) + "-initial.csv";
}

std::vector<std::string> exportSessionSpectraCsv(const Session& s, const std::string& path) {
    const std::vector<std::string> comments = sessionCsvComments(s);
    if (s.spectrumBefore.empty() && s.spectrumAfter.empty())
        throw InputError(path + ": the session holds no spectrum to export");
    if (s.spectrumAfter.empty()) {
        writeSpectrumCsv(s.spectrumBefore, path, comments);
        return {path};
    }
    writeSpectrumCsv(s.spectrumAfter, path, comments);
    if (s.spectrumBefore.empty()) return {path};
    const std::string initial = initialSpectrumCsvPath(path);
    writeSpectrumCsv(s.spectrumBefore, initial, comments);
    return {path, initial};
}

std::string utcTimestampNow() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    ::gmtime_r(&now, &utc);
    char text[32];
    std::strftime(text, sizeof text, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return text;
}

}  // namespace ringalign
