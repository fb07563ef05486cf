#pragma once
// One alignment run on a station, as both forms of `ringalign align` and the
// GUI's worker do it: point the laser at the target, measure the spectrum,
// align, measure again, decide success, journal every read to a session, and
// put the heaters in their safe state if the station faults.
#include <functional>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "alignment.hpp"
#include "calibration.hpp"
#include "retarget.hpp"
#include "error.hpp"
#include "heater_limits.hpp"
#include "metrics.hpp"
#include "session.hpp"  // SessionLabels
#include "station.hpp"

namespace ringalign {

// A session file or journal could not be written (exit code 3 in the CLI).
class FileError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// Runs a session write; the session layer reports failures as InputError,
// which to the caller are file errors.
template <class Write>
void sessionFileWrite(Write&& write);

// What the GUI sees after every read (called in the thread that runs the alignment).
struct AlignmentProgress {
    std::string stage;
    long reads = 0;
    std::vector<double> codes;
    Reading reading;
    double seconds = 0;
};

struct AlignmentRunOptions {
    double targetNm = 1550.0;
    AlignmentOptions alignment;
    std::string sessionPath;            // empty: no session file
    SessionLabels labels;               // recorded in the session: sample, operator, notes
    nlohmann::json profile;             // the station profile in use (object), recorded; null: none
    // Spectra before and after: target +- halfWidth (2.5 FSR of the paper's rings shows a neighbour passband).
    double spectrumHalfWidthNm = 3.0;
    int spectrumPoints = 3001;
    // Which spectra to measure: before and after the run (both), after only, or none.
    bool spectrumBefore = true, spectrumAfter = true;
    // Success on simulators: drop at the target within this of the perfectly aligned filter's.
    double successToleranceDb = 0.2;
    // Success on hardware, where the aligned peak is not known: the passband's
    // centre within this of the target and its ripple below maxRippleDb.
    double centreToleranceNm = 0.05;
    double maxRippleDb = 1.0;
    std::function<void(const AlignmentProgress&)> progress;  // optional
    // Re-target from an aligned session instead of aligning (its toTargetNm
    // and fullScaleV are set from the run): method "retarget".
    std::optional<RetargetOptions> retarget;
    // Measure the heater calibration once aligned (`ringalign calibrate`):
    // method "calibrate", the run's calibration the measured one, its reads
    // journaled with the alignment's. fullScaleV and the slopes the fit starts
    // from are set from the run; the design is the caller's.
    std::optional<CalibrationOptions> measureCalibration;
};

struct AlignmentRun {
    bool success = false;
    std::string method;
    double targetNm = 0;
    std::string station;
    AlignmentResult result;
    std::vector<double> voltagesV;
    Spectrum spectrumBefore, spectrumAfter;
    PassbandMetrics metricsBefore, metricsAfter;
    // simulators only: the wrapped norm of the rings' phases at the target, and the chip
    double phaseErrorRad = std::numeric_limits<double>::quiet_NaN();
    double dropShortfallDb = std::numeric_limits<double>::quiet_NaN();
    nlohmann::json chip;  // null on hardware
    // The heater efficiencies the method estimated on the way in (crosstalk
    // unknown), the measured calibration with measureCalibration, or the one
    // a re-targeting started from; empty when there is none.
    Calibration calibration;
    // Not aligned under a heater voltage limit: the rings the limit keeps from
    // resonance, from the method's heater estimates (heater_limits.hpp).
    std::vector<HeaterLimit> limits;

    // success, reads, seconds, codes, voltages_v, metrics_before, metrics_after,
    // and for simulators chip and phase_error_rad; plus method, target_nm,
    // station, aborted, stages; limits when the voltage limit explains a failure.
    nlohmann::json toJson() const;
};

// The method's parameters as JSON (for the session record).
nlohmann::json alignmentParametersJson(const AlignmentOptions& options);

// Throws DeviceError after putting the heaters in their safe state (the
// session, if any, is finished with the error recorded), FileError if the
// session cannot be written, InputError on bad options. An abort returns
// normally with result.aborted set and success false.
AlignmentRun runAlignment(Station& station, const AlignmentRunOptions& options);

template <class Write>
void sessionFileWrite(Write&& write) {
    try {
        write();
    } catch (const InputError& e) {
        throw FileError(e.what());
    }
}

}  // namespace ringalign
