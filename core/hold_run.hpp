#pragma once
// One hold on a station, as `ringalign hold` and the window run it: point the
// laser at the target, align (or start from a session's codes and heater
// calibration), hold for a time, journal every read to a session. On a
// simulator time is simulated and the true drop is scored against the
// perfectly aligned filter's.
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "alignment.hpp"
#include "calibration.hpp"
#include "hold.hpp"
#include "session.hpp"  // SessionLabels
#include "station.hpp"

namespace ringalign {

struct HoldRunOptions {
    double targetNm = 1550.0;
    AlignmentOptions alignment;          // the alignment before the hold
    // Hold from these codes instead of aligning first (a session's result);
    // with hold.fullScalePhaseRad from its calibration, no calibration sweep.
    std::vector<double> startCodes;
    HoldOptions hold;                    // keepGoing and lockStarted are set by runHold
    double seconds = 60;                 // the lock's length; <= 0: until stopRequested()
    std::function<bool()> stopRequested;  // SIGINT, Abort: ends the hold cleanly
    std::string sessionPath;             // empty: no session file
    std::function<void()> lockEnded;     // right when the lock has stopped (before the session is written)
    SessionLabels labels;                // recorded in the session: sample, operator, notes
    nlohmann::json profile;              // the station profile in use, recorded; null: none
    // After every read (GUI): stage, codes, reading, seconds since the start.
    std::function<void(const std::string&, const std::vector<double>&, const Reading&, double)> progress;
};

struct HoldRun {
    std::string station;
    double targetNm = 0;
    bool aligned = false;        // an alignment ran first (not a session's codes)
    long alignmentReads = 0;
    HoldResult hold;
    std::vector<double> voltagesV;
    // simulators: over the locked time, the true drop against the perfectly aligned filter's
    double fractionWithin02Db = std::numeric_limits<double>::quiet_NaN();
    double fractionWithin05Db = std::numeric_limits<double>::quiet_NaN();
    double worstShortfallDb = std::numeric_limits<double>::quiet_NaN();
    double temperatureChangeK = std::numeric_limits<double>::quiet_NaN();
    double temperatureSpanK = std::numeric_limits<double>::quiet_NaN();
    nlohmann::json chip;         // null on hardware
    double fullScaleV = 0;       // the heaters' voltage at the top code (the calibration's volts)

    bool held() const { return !hold.lost && !hold.aborted; }
    // seconds, reads (locked), total_reads (the alignment's too), reads_per_second, relocks, relock_events, fraction_within_0_2_db,
    // fraction_within_0_5_db, worst_shortfall_db, temperature_change_k (null where
    // unknown), held, lost, aborted, realignments, codes, voltages_v, calibration, ...
    nlohmann::json toJson() const;
};

// Throws DeviceError (heaters left as they are: a hold never throws an aligned
// state away; the session is finished with the error), FileError, InputError.
HoldRun runHold(Station& station, const HoldRunOptions& options);

// The codes and heater calibration a session's result holds (a hold's or an
// alignment's); InputError when it has none, or (ringCount > 0) not one per ring.
struct SessionSettings {
    std::vector<double> codes;
    Calibration calibration;  // empty when the session has none
    double targetNm = std::numeric_limits<double>::quiet_NaN();  // the session's target
};
// fullScaleV: the station's voltage at the top code, to read an older hold
// session's calibration (its heaters' full-scale phases); 0: those are skipped.
SessionSettings sessionSettings(const std::string& sessionPath, int ringCount, double fullScaleV = 0);
// The calibration a session's result holds (empty when it has none, or an
// older hold session's without fullScaleV); InputError, prefixed with
// `origin`, when the field is malformed.
Calibration sessionCalibration(const Session& session, const std::string& origin, double fullScaleV = 0);

}  // namespace ringalign
