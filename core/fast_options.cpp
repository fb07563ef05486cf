#include "fast_options.hpp"

#include <cmath>
#include <string>

#include "error.hpp"

namespace ringalign {

namespace {

void require(bool ok, const std::string& what) {
    if (!ok) throw InputError("fast method: " + what);
}

void validateThrough(const FastOptions::ThroughPass& t) {
    require(t.homeDriveFraction > 0 && t.homeDriveFraction < 1, "through.homeDriveFraction must be in (0, 1)");
    require(t.samplesKnownSlope >= 5, "through.samplesKnownSlope must be at least 5 (a ratio of sinusoids has 5 terms)");
    require(t.samplesUnknownSlope >= 6, "through.samplesUnknownSlope must be at least 6 (5 terms and the slope)");
    require(t.coarseSamples >= 8, "through.coarseSamples must be at least 8 (the range holds more than a period)");
    require(t.minCoarseSamples >= 8, "through.minCoarseSamples must be at least 8 (the range holds more than a period)");
    require(t.coarseSpacingHalfWidths > 0 && std::isfinite(t.coarseSpacingHalfWidths),
            "through.coarseSpacingHalfWidths must be a positive number");
    require(t.neighbourCrosstalkGuess >= 0 && t.neighbourCrosstalkGuess < 1,
            "through.neighbourCrosstalkGuess must be in [0, 1)");
    require(t.fineSamples >= 3, "through.fineSamples must be at least 3 (a parabola through the feature)");
    require(t.aliasDepthFraction > 0 && t.aliasDepthFraction <= 1, "through.aliasDepthFraction must be in (0, 1]");
    require(t.splitDepthFraction > 0 && t.splitDepthFraction <= 1, "through.splitDepthFraction must be in (0, 1]");
    require(t.splitDetuneDrive > 0 && t.splitDetuneDrive < 1, "through.splitDetuneDrive must be in (0, 1)");
    require(t.dropInformsRatio >= 1, "through.dropInformsRatio must be at least 1");
    require(t.restartFromBestDropRatio >= 1, "through.restartFromBestDropRatio must be at least 1");
}

void validateCycles(const FastOptions::DropCycles& c) {
    require(c.maxCycles >= 1, "cycles.maxCycles must be at least 1");
    require(c.firstCycleSamples >= 4, "cycles.firstCycleSamples must be at least 4 (3 terms and the slope)");
    require(c.firstCycleSamplesKnownSlope >= 3, "cycles.firstCycleSamplesKnownSlope must be at least 3");
    require(c.probeOffsetKnownSlopeRad > 0 && c.probeOffsetKnownSlopeRad <= M_PI &&
                c.probeOffsetUnknownSlopeRad > 0 && c.probeOffsetUnknownSlopeRad <= M_PI,
            "cycles probe offsets must be in (0, pi] rad");
    require(c.convergedPhaseRad > 0 && c.convergedCodes > 0, "cycles convergence limits must be positive");
}

void validateJoint(const FastOptions::JointStep& j) {
    require(j.cyclesBeforeKnownSlope >= 0 && j.cyclesBeforeUnknownSlope >= 0,
            "joint cycles before the stage must be zero or positive");
    require(j.maxSteps >= 0 && j.retries >= 0, "joint.maxSteps and joint.retries must be zero or positive");
    require(j.probeKnownSlopeRad > 0 && j.probeUnknownSlopeRad > 0, "joint probe offsets must be positive");
    require(j.probeFractionOfHalfWidth > 0 && j.noisyProbeFractionOfHalfWidth > 0,
            "joint probe fractions of the half-width must be positive");
    require(j.maxStepRad > 0, "joint.maxStepRad must be positive");
}

void validateModel(const FastOptions::Model& m, int ringCount) {
    if (m.design) {
        require(m.design->ringCount() == ringCount, "model.design has " + std::to_string(m.design->ringCount()) +
                                                        " rings, the objective " + std::to_string(ringCount));
        try {
            m.design->validate();
        } catch (const InputError& e) {
            require(false, std::string("model.design: ") + e.what());
        }
    }
    require(m.randomStartsPerRing >= 0, "model.randomStartsPerRing must be zero or positive");
    require(m.rounds >= 1, "model.rounds must be at least 1");
    require(m.exactRms > 0, "model.exactRms must be positive");
}

}  // namespace

void validateFastOptions(const FastOptions& o, int ringCount, const std::vector<double>& startCodes) {
    require(startCodes.empty() || static_cast<int>(startCodes.size()) == ringCount,
            "start settings: " + std::to_string(startCodes.size()) + " given for " + std::to_string(ringCount) +
                " rings");
    require(o.heater.minFullScalePhaseRad > 0 && o.heater.maxFullScalePhaseRad > o.heater.minFullScalePhaseRad,
            "heater full-scale phase range must be positive and increasing");
    validateThrough(o.through);
    validateCycles(o.cycles);
    validateJoint(o.joint);
    require(o.polish.maxPasses >= 0, "polish.maxPasses must be zero or positive");
    require(o.polish.curvatureCandidates >= 1, "polish.curvatureCandidates must be at least 1");
    require(o.polish.curvatureRadiusCodes >= 1 && std::isfinite(o.polish.curvatureRadiusCodes),
            "polish.curvatureRadiusCodes must be at least 1");
    require(o.edges.recentreMarginRad >= 0 && o.edges.recentreMarginRad < M_PI && o.edges.escapeMarginRad >= 0 &&
                o.edges.escapeMarginRad < M_PI,
            "edge margins must be in [0, pi) rad");
    require(o.retry.afterReadsPerRing >= 0, "retry.afterReadsPerRing must be zero or positive");
    for (double f : o.retry.homeDriveFractions)
        require(f > 0 && f < 1, "retry.homeDriveFractions must each be in (0, 1)");
    require(o.retry.widthRatio == 0 || o.retry.widthRatio > 1, "retry.widthRatio must be 0 (off) or above 1");
    validateModel(o.model, ringCount);
}

}  // namespace ringalign
