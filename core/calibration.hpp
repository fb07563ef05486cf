#pragma once
// A chip's heater calibration: each ring's heater efficiency (the voltage
// that adds 2 pi of round-trip phase on its own, phase growing with V^2, as
// ChipSpec::v2piV) and the thermal crosstalk matrix (ChipSpec::crosstalk's
// convention: entry (i, j) is the phase of ring i from heater j per phase heater
// j gives its own ring; diagonal 1), each with its 1-sigma uncertainty, and
// the reads it took. The one calibration type of the project: `calibrate`
// measures it, `align` reports what it estimated on the way in, the hold and
// re-targeting start from it, sessions keep it (result key "calibration").
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "filter_design.hpp"
#include "objective.hpp"

namespace ringalign {

// How one heater's v2pi was known. AtBound: the fit's best lay at an end of
// the range it searched, so the readings did not pin it (the truth can lie
// either side); Borrowed: no reading of that heater told, the other heaters'
// value stands in (heaters are nominally alike).
enum class V2piBasis { Measured, AtBound, Borrowed };
const char* v2piBasisName(V2piBasis basis);  // "measured", "at_bound", "borrowed"

// Where a fit that explains the readings leaves 1-3 (the noise, plus about
// one from the 8-bit codes' steps), its gross failures leave hundreds to 1e5
// (strong crosstalk the fit did not find; bench_calibration's chips): above
// this, residuals of over three times the noise, the model has not found the chip.
constexpr double kTrustedChiSquarePerDof = 10.0;

struct Calibration {
    std::vector<double> v2piV;             // N, volts
    std::vector<V2piBasis> v2piBasis;      // N; empty: every one measured
    std::vector<double> v2piUncertaintyV;  // N, 1 sigma; empty: not known
    Eigen::MatrixXd crosstalk;             // N x N; 0 x 0: not measured (JSON null)
    Eigen::MatrixXd crosstalkUncertainty;  // N x N, 1 sigma; 0 x 0: not known
    long reads = 0;                        // the reads the estimate took
    // measureCalibration's fit: chi-square per degree of freedom of its
    // residuals against the measured noise (about 1-2 where the model
    // explains the readings); NaN: not from that fit.
    double reducedChiSquare = std::numeric_limits<double>::quiet_NaN();

    int ringCount() const { return static_cast<int>(v2piV.size()); }
    // From the fit, whose residuals the design's model does not explain
    // (reducedChiSquare above kTrustedChiSquarePerDof): the estimates are not
    // to be used, whatever their uncertainties say.
    bool fitRejected() const { return reducedChiSquare > kTrustedChiSquarePerDof; }
    bool empty() const { return v2piV.empty(); }
    bool hasCrosstalk() const { return crosstalk.rows() == ringCount() && crosstalk.cols() == ringCount() && !empty(); }

    // The phase (rad) each heater adds to its own ring at the code range's top,
    // which drives fullScaleV: 2 pi (fullScaleV / v2pi)^2 (fast's and the hold's slopes).
    std::vector<double> fullScalePhaseRad(double fullScaleV) const;
    static Calibration fromFullScalePhase(const std::vector<double>& fullScalePhaseRad, double fullScaleV);

    // The median of each heater's crosstalk onto the ring before it (entries
    // (k-1, k)): what fast's through pass compensates, heaters taken alike
    // (FastOptions::ThroughPass::neighbourCrosstalkGuess). NaN without a
    // measured crosstalk or with one ring.
    double medianCrosstalkOntoRingBefore() const;

    // {"v2pi_v", "v2pi_basis", "crosstalk", "v2pi_uncertainty_v", "crosstalk_uncertainty", "reads",
    // "reduced_chi_square"}; what is not known is null.
    nlohmann::json toJson() const;
};

// The object toJson writes; InputError naming the field when it is malformed.
// Older hold sessions' {"full_scale_phase_rad": [...]} is read too when
// fullScaleV > 0 is given (the station's voltage at the top code).
Calibration calibrationFromJson(const nlohmann::json& object, const std::string& origin, double fullScaleV = 0);

// How measureCalibration reads the chip.
struct CalibrationOptions {
    FilterDesign design;        // the filter's design: its response is fitted to the readings
    double fullScaleV = 0;      // heater volts at the top code (Station::voltageForCode(codeMax))
    // Where to look for each heater's full-scale phase (as FastOptions::Heater).
    double minFullScalePhaseRad = 1.0 * 6.283185307179586;
    double maxFullScalePhaseRad = 3.0 * 6.283185307179586;
    // Each heater's full-scale phase if already estimated (fast's slopes): the fit starts there.
    std::vector<double> fullScalePhaseGuessRad;
    // The read budget per ring (the goal: 80).
    int readsPerRing = 80;
};

// Measures the calibration from the settings now applied, which should be
// an aligned (or nearly aligned) filter: the drop is then sensitive to every
// ring. Reads the noise at the start, sweeps each heater over its whole range
// and finely across its resonance (others held), puts the settings back and
// fits the design's response (couplings, loss and gains free) to every
// reading. Sees only the Objective, so it runs on hardware as on the simulator.
// Throws InputError on bad options, DeviceError/AlignmentAborted from the objective.
Calibration measureCalibration(Objective& objective, const CalibrationOptions& options);

}  // namespace ringalign
