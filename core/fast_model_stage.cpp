// The model stage of `fast` (docs/fast-method.md#model-stage): with the
// design given, fit the model to every reading of the attempt, jump to the
// resonances it predicts, and trust the jump only when its reading agrees.
#include <algorithm>
#include <cmath>
#include <cstdint>

#include "align_fast_detail.hpp"
#include "fast_run.hpp"
#include "filter_response.hpp"

namespace ringalign::fast_detail {

// Slopes a hardware scan tries per ring: over the specified range 2 pi..6 pi
// at full drive, steps of ~pi/12 there, finer than a dip's half-width.
constexpr int kHardwareSlopeCandidates = 48;
// Readings along one ring for its own slope fit: the pass's coarse sweep has ~32.
constexpr size_t kMinSweepForSlope = 12;

ModelObservation FastRun::observation(const std::vector<double>& codes, const Reading& r) const {
    ModelObservation o;
    o.drive.resize(rings_);
    for (int i = 0; i < rings_; ++i) o.drive[i] = drive(codes[i]);
    o.reading = r;
    return o;
}

ModelFitConfig FastRun::modelConfig() const {
    ModelFitConfig c;
    if (!power_) {
        // Exact readings are transmissions: buried drops count down to a
        // millionth of the design's peak, which still pins far rings.
        c.dropFloor = 1e-6 * model_->alignedDrop(modelStart());
        c.thruScale = 1.0;
        c.targetRms = 0.1 * opt_.model.exactRms;
        return c;
    }
    // Hardware: a chip is not its design, and readings are volts through
    // unknown gains. The drop's floor starts at the noise fraction of the
    // strongest drop read (refined once the gain is fitted).
    c.fitSlopes = c.fitInnerKappa = c.fitLoss = c.fitCrosstalk = c.fitGains = true;
    double maxDrop = 0, maxThru = 0;
    for (const ModelObservation& o : observations_) {
        maxDrop = std::max(maxDrop, o.reading.drop);
        maxThru = std::max(maxThru, o.reading.thru);
    }
    c.dropFloor = std::max(opt_.model.noiseFloorFraction * maxDrop, 1e-300);
    c.thruScale = std::max(maxThru, 1e-300);
    c.targetRms = 0;
    c.maxIterations = opt_.model.hardwareIterations;
    c.minSlopeRad = opt_.heater.minFullScalePhaseRad;
    c.maxSlopeRad = opt_.heater.maxFullScalePhaseRad;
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
    if (power_) return resonanceCodes(p);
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

// Power law: each ring's own heater phase u_i must cancel its offset and
// what its neighbours' heaters add, u_i = 2 pi m_i - theta_i - c (u_(i-1) +
// u_(i+1)); the smallest non-negative branch per ring, by fixed-point steps
// (c is a few per cent), then the nearest codes within the station's limit.
std::vector<double> FastRun::resonanceCodes(const ModelParameters& p) {
    std::vector<double> u(rings_, 0.0);
    for (int step = 0; step < 8; ++step)
        for (int i = 0; i < rings_; ++i) {
            double neighbours = 0;
            if (i > 0) neighbours += u[i - 1];
            if (i + 1 < rings_) neighbours += u[i + 1];
            double v = -p.offsetRad[i] - p.neighbourCrosstalk * neighbours;
            u[i] = v - std::floor(v / kTwoPi) * kTwoPi;
        }
    std::vector<double> codes(rings_);
    for (int i = 0; i < rings_; ++i)
        codes[i] = std::clamp(settingForDrive(u[i] / p.slopeRad[i]), 0.0, topSetting(i));
    return codes;
}

bool FastRun::modelAgrees(const ModelFit& fit, const Reading& predicted, const Reading& measured) const {
    // Hardware: the model is the design, not the chip; a jump is right when
    // it finds the drop near the peak the model predicts.
    if (power_) return measured.drop >= opt_.model.hardwareAgreeFraction * predicted.drop;
    const ModelFitConfig c = modelConfig();
    const double dropError = std::log(measured.drop + c.dropFloor) - std::log(predicted.drop + c.dropFloor);
    const double thruError = (measured.thru - predicted.thru) / c.thruScale;
    const double tolerance = std::max(10.0 * fit.rms, opt_.model.exactRms);
    return std::fabs(dropError) <= tolerance && std::fabs(thruError) <= tolerance;
}

// One round's fit. Ideal: the first guess, its scan, random starts until
// the readings are explained. Hardware: the first round fits from the pass
// alone, later ones add random starts; each fit is redone with the drop's
// floor at the noise of the fitted peak.
ModelFit FastRun::fitModel(const ModelParameters& start, int round) {
    ModelFitConfig config = modelConfig();
    const std::uint64_t seed = 0x5EED + 7919 * rings_ + round;
    if (!power_)
        return fitFromStarts(*model_, observations_, start, config, opt_.model.randomStartsPerRing * rings_, seed);
    const int starts = round == 0 ? 0 : opt_.model.hardwareRandomStarts;
    // the pass measures a slope only where two dips show: scan them all
    const SlopeGrid slopes{config.minSlopeRad, config.maxSlopeRad, slopesSwept_ ? 0 : kHardwareSlopeCandidates};
    ModelFit fit = fitFromStarts(*model_, observations_, start, config, starts, seed, slopes);
    ModelParameters p = fit.parameters;
    config.dropFloor = opt_.model.noiseFloorFraction * p.dropGain * model_->alignedDrop(p);
    return model_->fit(observations_, p, config);
}

// Power law: each ring's slope from its own longest sweep among the readings
// (the others held). The through along one ring is a ratio of sinusoids in
// its phase, so a 1-D fit over the heater range finds the slope where the
// pass's dip test saw no alias. Returns how many rings got one.
int FastRun::sweptSlopes() {
    int found = 0;
    const size_t m = observations_.size();
    for (int i = 0; i < rings_; ++i) {
        size_t bestFirst = 0, bestLength = 0;
        for (size_t a = 0; a < m;) {
            size_t b = a + 1;
            auto others = [&](size_t k) {
                for (int j = 0; j < rings_; ++j)
                    if (j != i && observations_[k].drive[j] != observations_[a].drive[j]) return false;
                return observations_[k].drive[i] > observations_[k - 1].drive[i];
            };
            while (b < m && others(b)) ++b;
            if (b - a > bestLength) bestFirst = a, bestLength = b - a;
            a = b;
        }
        if (bestLength < kMinSweepForSlope) continue;
        std::vector<double> driveOf, thru;
        for (size_t k = bestFirst; k < bestFirst + bestLength; ++k) {
            driveOf.push_back(observations_[k].drive[i]);
            thru.push_back(observations_[k].reading.thru);
        }
        const SlopedSinusoidRatio fit = fitSinusoidRatioAndSlope(driveOf, thru, opt_.heater.minFullScalePhaseRad,
                                                                 opt_.heater.maxFullScalePhaseRad);
        if (!fit.ratio.ok) continue;
        setFittedSlope(i, fit.slopeRad);
        ++found;
    }
    return found;
}

bool FastRun::modelStage(bool returnToBest) {
    if (static_cast<int>(observations_.size()) < rings_ + 1) return false;  // too few readings to fit
    if (power_ && !opt_.model.onHardware) return false;
    beginStage("model");
    if (power_) slopesSwept_ = sweptSlopes() == rings_;
    const Reading passReading = currentReading();
    const std::vector<double> startCodes = codes_;
    ModelParameters start = modelStart(), previous = start;
    for (int round = 0; round < opt_.model.rounds; ++round) {
        ModelFit fit = fitModel(start, round);
        // the last round's fit, with the new readings, may be nearer than the rings' positions
        if (round > 0 && !power_ && fit.rms > opt_.model.exactRms) {
            const ModelFit again = fitModel(previous, round + opt_.model.rounds);
            if (again.rms < fit.rms) fit = again;
        }
        previous = fit.parameters;
        // A fit that leaves readings unexplained still jumps: its reading,
        // near where the resonances should be, is the most telling one to add.
        const std::vector<double> target = resonanceSettings(fit.parameters);
        std::vector<double> applied;
        const double bestBefore = attemptBestReading_.drop;
        const Reading measured = readAt(target, &applied);
        const Reading predicted = model_->predict(fit.parameters, observation(applied, measured).drive);
        // hardware: a jump below a drop already read cannot be the peak
        const bool explained = power_ ? measured.drop > bestBefore : fit.rms <= opt_.model.exactRms;
        if (explained && modelAgrees(fit, predicted, measured)) {
            modelPeakDrop_ = fit.parameters.dropGain * model_->alignedDrop(fit.parameters);
            applyWithReading(applied, measured);
            if (power_) refineJump(fit.parameters, round);
            endStage();
            return true;
        }
        // Not explained yet: more readings where the drop is strongest so
        // far, a drop cycle's over each ring's period (the pass's readings
        // may have left the far rings in the dark).
        // (Hardware: the jumps alone; a wide cycle there costs eight readings per ring.)
        if (!power_ && round + 1 < opt_.model.rounds) {
            applyWithReading(attemptBestCodes_, attemptBestReading_);
            dropCycles(1, true);
        }
        start = fit.parameters;
        for (int i = 0; i < rings_; ++i)  // the cycle moved the rings: where they are is the better guess
            if (!explained || power_) start.offsetRad[i] = wrapPhase(-slopeRad_[i] * drive(codes_[i]));
    }
    // the other stages go on from the strongest drop read
    if (!returnToBest)
        applyWithReading(startCodes, passReading);
    else if (attemptBestReading_.drop > passReading.drop)
        applyWithReading(attemptBestCodes_, attemptBestReading_);
    endStage();
    return false;
}

// Hardware: the jump's reading, near the peak, tells the model most; fit
// again with it and jump once more if that moves a ring; keep the better.
void FastRun::refineJump(const ModelParameters& fitted, int round) {
    const std::vector<double> here = codes_;
    const Reading hereReading = currentReading();
    const ModelFit fit = fitModel(fitted, round);
    const std::vector<double> target = resonanceSettings(fit.parameters);
    if (target == here) return;
    std::vector<double> applied;
    const Reading r = readAt(target, &applied);
    if (r.drop > hereReading.drop)
        applyWithReading(applied, r);
    else
        applyWithReading(here, hereReading);
}

}  // namespace ringalign::fast_detail
