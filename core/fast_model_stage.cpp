// The model stage of `fast` (docs/fast-method.md#model-stage): with the
// design given, fit the model to every reading of the attempt, jump to the
// resonances it predicts, and trust the jump only when its reading agrees.
#include <cmath>

#include "fast_run.hpp"
#include "filter_response.hpp"

namespace ringalign::fast_detail {

ModelObservation FastRun::observation(const std::vector<double>& codes, const Reading& r) const {
    ModelObservation o;
    o.drive.resize(rings_);
    for (int i = 0; i < rings_; ++i) o.drive[i] = drive(codes[i]);
    o.reading = r;
    return o;
}

ModelFitConfig FastRun::modelConfig() const {
    ModelFitConfig c;
    const ModelParameters nominal = modelStart();
    // Exact readings are transmissions: buried drops count down to a
    // millionth of the design's peak, which still pins far rings.
    c.dropFloor = 1e-6 * model_->alignedDrop(nominal);
    c.thruScale = 1.0;
    c.targetRms = 0.1 * opt_.model.exactRms;
    return c;
}

// The first guess: every ring on resonance where the pass left it (the
// through minima are the resonances once the rings before are tuned).
ModelParameters FastRun::modelStart() const {
    ModelParameters p;
    p.slopeRad = slopeRad_;
    p.offsetRad.resize(rings_);
    for (int i = 0; i < rings_; ++i) p.offsetRad[i] = wrapPhase(-slopeRad_[i] * drive(codes_[i]));
    return p;
}

std::vector<double> FastRun::resonanceSettings(const ModelParameters& p) {
    std::vector<double> settings(rings_);
    for (int i = 0; i < rings_; ++i) {
        // the smallest drive whose phase is a whole number of periods
        double s = -p.offsetRad[i] / p.slopeRad[i];
        const double period = kTwoPi / p.slopeRad[i];
        s -= std::floor(s / period) * period;
        settings[i] = settingForDrive(s);
    }
    return settings;
}

bool FastRun::modelAgrees(const ModelFit& fit, const Reading& predicted, const Reading& measured) const {
    const ModelFitConfig c = modelConfig();
    const double dropError = std::log(measured.drop + c.dropFloor) - std::log(predicted.drop + c.dropFloor);
    const double thruError = (measured.thru - predicted.thru) / c.thruScale;
    const double tolerance = std::max(10.0 * fit.rms, opt_.model.exactRms);
    return std::fabs(dropError) <= tolerance && std::fabs(thruError) <= tolerance;
}

bool FastRun::modelStage() {
    if (static_cast<int>(observations_.size()) < rings_ + 1) return false;  // too few readings to fit
    if (power_) return false;  // hardware: not yet
    beginStage("model");
    const std::vector<double> passCodes = codes_;
    const Reading passReading = currentReading();
    const ModelFitConfig config = modelConfig();
    ModelParameters start = modelStart();
    for (int round = 0; round < opt_.model.rounds; ++round) {
        const ModelFit fit = fitFromStarts(*model_, observations_, start, config, opt_.model.randomStarts,
                                           0x5EED + 7919 * rings_ + round);
        // A fit that leaves readings unexplained still jumps: its reading,
        // near where the resonances should be, is the most telling one to add.
        const std::vector<double> target = resonanceSettings(fit.parameters);
        std::vector<double> applied;
        const Reading measured = readAt(target, &applied);
        const Reading predicted = model_->predict(fit.parameters, observation(applied, measured).drive);
        if (fit.rms <= opt_.model.exactRms && modelAgrees(fit, predicted, measured)) {
            applyWithReading(applied, measured);
            endStage();
            return true;
        }
        // Not explained yet: more readings where the drop is strongest so
        // far, a drop cycle's over each ring's period (the pass's readings
        // may have left the far rings in the dark).
        if (round + 1 < opt_.model.rounds) {
            applyWithReading(attemptBestCodes_, attemptBestReading_);
            dropCycles(1, true);
        }
        start = fit.parameters;
        for (int i = 0; i < rings_; ++i)  // the cycle moved the rings: where they are is the better guess
            if (fit.rms > opt_.model.exactRms) start.offsetRad[i] = wrapPhase(-slopeRad_[i] * drive(codes_[i]));
    }
    applyWithReading(passCodes, passReading);
    endStage();
    return false;
}

}  // namespace ringalign::fast_detail
