#pragma once
// The model stage of `fast` (docs/fast-method.md#model-stage): with the
// filter's design known, drop and through at the target are an exact function
// of the ring phases (filter_response.hpp). Every reading taken so far then
// constrains each ring's phase offset at once; a least-squares fit of the
// offsets (and, on hardware, of heater slopes, detector gains and a few
// global chip parameters) says where every resonance is.
#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "filter_design.hpp"
#include "filter_response.hpp"
#include "objective.hpp"

namespace ringalign::fast_detail {

// One reading with each ring's heater drive (code/codeMax, squared under the power law).
struct ModelObservation {
    std::vector<double> drive;
    Reading reading;
};

// What the model knows of a chip besides its design: ring i's phase is
//   offsetRad[i] + slopeRad[i] drive[i] + neighbourCrosstalk (slope drive of rings i-1 and i+1).
struct ModelParameters {
    std::vector<double> offsetRad, slopeRad;
    double innerKappaScale = 1.0;    // every inter-ring coupling scaled alike
    double lossScale = 1.0;          // propagation loss (dB) relative to the design's
    double neighbourCrosstalk = 0.0;
    // Readings per unit transmission; fitted in closed form when fitted at all.
    double dropGain = 1.0, thruGain = 1.0;

    std::vector<double> phasesRad(const std::vector<double>& drive) const;
};

// Which parameters a fit frees, and how readings are weighed.
struct ModelFitConfig {
    bool fitSlopes = false, fitInnerKappa = false, fitLoss = false, fitCrosstalk = false;
    bool fitGains = false;  // else readings are transmissions (gains 1)
    // The drop enters as log(drop + floor): buried readings count, but no
    // more than their noise allows. In reading units.
    double dropFloor = 1e-9;
    // The through residual is divided by this (a reading's scale).
    double thruScale = 1.0;
    int maxIterations = 100;
    // Bounds a step is projected onto: slopes within the heaters' specified
    // range (0, 0: unbounded), crosstalk and loss not negative.
    double minSlopeRad = 0, maxSlopeRad = 0;
    // Stop once the residual's RMS is below this (the readings are explained).
    double targetRms = 0.0;
};

struct ModelFit {
    ModelParameters parameters;
    double rms = 0;  // of the weighted residuals
    int iterations = 0;
};

class FilterModel {
public:
    explicit FilterModel(const FilterDesign& design);
    const FilterDesign& design() const { return design_; }
    int ringCount() const { return design_.ringCount(); }

    // The readings the model predicts at the drives (gains applied).
    Reading predict(const ModelParameters& p, const std::vector<double>& drive) const;
    // The response of the model's chip (its couplings and loss).
    FilterResponse response(const ModelParameters& p) const;
    // Drop transmission of the model's chip with every ring on resonance.
    double alignedDrop(const ModelParameters& p) const;
    // Levenberg-Marquardt from `start` on the config's free parameters.
    ModelFit fit(const std::vector<ModelObservation>& observations, const ModelParameters& start,
                 const ModelFitConfig& config) const;
    // The weighted residuals of all observations (two per reading).
    void residuals(const std::vector<ModelObservation>& observations, ModelParameters& p,
                   const ModelFitConfig& config, std::vector<double>& out) const;

private:
    FilterDesign design_;
    // Fills the offset (and slope) columns; returns how many.
    int phaseJacobian(const std::vector<ModelObservation>& observations, const ModelParameters& p,
                      const ModelFitConfig& config, const std::vector<double>& residuals,
                      Eigen::MatrixXd& jacobian) const;
    FilterDesign chipDesign(const ModelParameters& p) const;
};

// Heater slopes a scan also tries (count 0: the slopes stay): evenly over the
// range the heaters are specified for.
struct SlopeGrid {
    double minRad = 0, maxRad = 0;
    int count = 0;
};

// Each ring's offset in turn to the best of a grid over its period (and its
// slope to the best of the slope grid), the others held, for up to `sweeps`
// sweeps over the rings.
void scanOffsets(const FilterModel& model, const std::vector<ModelObservation>& observations, ModelParameters& p,
                 const ModelFitConfig& config, int gridPoints, int sweeps, const SlopeGrid& slopes = {});

// The best of several fits: from `start`, from its scanned offsets, and from
// starts with offsets redrawn at random (seeded) and scanned, stopping at the
// first that explains the readings (config.targetRms).
ModelFit fitFromStarts(const FilterModel& model, const std::vector<ModelObservation>& observations,
                       const ModelParameters& start, const ModelFitConfig& config, int randomStarts,
                       std::uint64_t seed, const SlopeGrid& slopes = {});

}  // namespace ringalign::fast_detail
