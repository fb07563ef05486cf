// The `fast` alignment method (docs/fast-method.md): one attempt runs the
// stages in order (through pass, drop cycles, joint step, grid polish, edge
// escape; each in its own core/fast_*.cpp), a hard attempt on hardware runs
// again from other home powers, an exact one that ends off the design's drop
// fits the model again, and alignFast() validates the options and runs
// it all inside the shared RunScaffold.
#include <cmath>
#include <string>

#include "error.hpp"
#include "fast_options.hpp"
#include "fast_run.hpp"

namespace ringalign {

namespace fast_detail {

void FastRun::run(const std::vector<double>& startCodes) {
    attempt(startCodes, opt_.through.homeDriveFraction);
    // A run that needed far more than the usual work after the pass took a
    // hard path: a trapped state that cost retries and long polish walks,
    // or one it never left. The pass from another home power takes another
    // path (Retry::afterReadsPerRing); the best run is kept.
    const bool retries = power_ && integer_ && opt_.retry.afterReadsPerRing > 0;
    size_t retried = 0;
    while (retries && retried < opt_.retry.homeDriveFractions.size() &&
           readsAfterPass_ > static_cast<long>(opt_.retry.afterReadsPerRing) * rings_ && !attemptAligned()) {
        stagePrefix_ = retried == 0 ? "retry " : "retry " + std::to_string(retried + 1) + " ";
        attempt(startCodes, opt_.retry.homeDriveFractions[retried++]);
        stagePrefix_.clear();
    }
    if (!power_ && model_ && opt_.model.refitWhenOffDesign && offDesignDrop()) {
        stagePrefix_ = "refit ";
        modelStage(false);
        stagePrefix_.clear();
    }
    if (retried > 0 && scaffold_.bestReading().drop > currentReading().drop) {
        applyWithReading(scaffold_.bestCodes(), scaffold_.bestReading());
    }
    if (power_ && integer_ && rings_ >= 3 && opt_.polish.relaxEndRings) {
        beginStage("relaxed-polish");
        relaxedPolish();
        endStage();
    }
    if (power_ && integer_ && opt_.polish.curvatureSteps && designLogCurvature_.rows() == rings_) {
        beginStage("curvature-polish");
        curvaturePolish();
        endStage();
    }
    finish();
}

void FastRun::attempt(const std::vector<double>& startCodes, double homeDriveFraction) {
    attemptBestCodes_.clear();
    readings_.clear();  // recalled only within the attempt, on a chip that can drift
    lastFineRing_ = -1;
    observations_.clear();
    haveJointHessian_ = false;
    flatPassband_ = false;
    std::vector<double> start = startCodes;
    start.resize(rings_, 0.0);
    // Heaters start at the home power: any phase is then within half a
    // period, and a ring's tuning warms its tuned neighbours the least.
    if (power_) {
        homeSetting_ = codeForDrive(homeDriveFraction);
        if (integer_) homeSetting_ = std::round(homeSetting_);
        start.assign(rings_, homeSetting_);
    }
    obj_.setCodes(start);
    codes_ = obj_.codes();
    haveCurrent_ = false;

    // Off only where the slope is known (the pass measures it on hardware).
    if (opt_.through.enabled || power_) throughPass();
    const long readsAtPassEnd = obj_.readCount();
    if (model_ && modelStage()) {
        // continuous settings: the model put every ring on resonance; on the
        // grid the polish finds the best code around it
        if (integer_) {
            beginStage("grid-polish");
            polishFrom(codes_, currentReading());
            endStage();
        }
        // Hardware: a polish that stalls well below the peak the model
        // expects of this chip leaves the rest to the other stages.
        if (!power_ || currentReading().drop >= opt_.model.hardwareAgreeFraction * modelPeakDrop_) {
            readsAfterPass_ = obj_.readCount() - readsAtPassEnd;
            return;
        }
    }
    beginStage("drop-cycles");
    const int beforeJoint = power_ ? opt_.joint.cyclesBeforeUnknownSlope : opt_.joint.cyclesBeforeKnownSlope;
    dropCycles(opt_.joint.maxSteps > 0 ? std::min(beforeJoint, opt_.cycles.maxCycles) : opt_.cycles.maxCycles, true);
    endStage();

    // A ring pinned at an end of its range cannot follow its optimum any
    // further; its alias one period away can. The jump warms (or cools) the
    // neighbours by 2 pi times the crosstalk, so cycle again after it.
    if (power_ && recentreEdges()) dropCycles(2, false);

    if (opt_.joint.maxSteps > 0) {
        beginStage("joint-newton");
        // Far from the optimum the quadratic model can fail: cycle more, retry once.
        // Not near a maximum yet (on hardware: the drop may still be weak):
        // cycle again, the first cycle wide, and retry.
        for (int retry = 0; retry < opt_.joint.retries && !jointStage(); ++retry)
            dropCycles(power_ ? 3 : opt_.cycles.maxCycles, power_);
        endStage();
    }

    if (power_ && recentreEdges()) dropCycles(2, false);
    // The centre and the differential optimum pull on each other slightly
    // (docs/fast-method.md#centring): alternate until the centre stands.
    for (int round = 0; flatPassband_ && opt_.centre.enabled && round < opt_.centre.rounds; ++round) {
        if (std::fabs(centrePassband()) < opt_.cycles.convergedPhaseRad) break;
        if (opt_.joint.maxSteps > 0) {
            beginStage("joint-newton");
            jointStage(true);
            endStage();
        }
    }

    if (integer_) {
        beginStage("grid-polish");
        polish();
        endStage();
    }
    if (power_ && integer_) escapeEdges();
    readsAfterPass_ = obj_.readCount() - readsAtPassEnd;
}

// One more drop cycle measures each ring's drop half-width where the attempt
// ended; every one near the design's at alignment says the attempt aligned
// (FastOptions::Retry::widthRatio). A ring whose design line is wider than
// the half-width measure can tell (pi/2) is not judged.
bool FastRun::attemptAligned() {
    if (!model_ || !(opt_.retry.widthRatio > 1)) return false;
    beginStage("aligned-check");
    dropCycles(1, false);
    endStage();
    const double limit = std::log(opt_.retry.widthRatio);
    for (int ring = 0; ring < rings_; ++ring) {
        const double design = designHalfWidthRad_[ring];
        if (!(design < 0.5 * M_PI)) continue;
        if (!(halfWidthRad_[ring] > 0) || std::fabs(std::log(halfWidthRad_[ring] / design)) > limit) return false;
    }
    return true;
}

// Exact readings: the drop off the design's aligned one by more than a jump
// the model agrees with may leave (Model::exactRms, in log drop).
bool FastRun::offDesignDrop() {
    const double drop = currentReading().drop;
    return !(drop > 0) || std::fabs(std::log(model_->alignedDrop(modelStart()) / drop)) > 10 * opt_.model.exactRms;
}

void FastRun::finish() {
    obj_.setCodes(codes_);  // a probe may have been the last setting applied
    codes_ = obj_.codes();
    result_.codes = codes_;
    result_.finalReading = currentReading(true);
    if (power_) {  // kept as the run's calibration
        result_.fullScalePhaseRad = slopeRad_;
        result_.fullScalePhaseBasis = slopeBasis_;
    }
}

}  // namespace fast_detail

AlignmentResult alignFast(Objective& objective, const FastOptions& options, const std::vector<double>& startCodes) {
    validateFastOptions(options, objective.ringCount(), startCodes);
    AlignmentResult result;
    RunScaffold scaffold(objective, result);
    fast_detail::FastRun run(objective, options, result, scaffold);
    scaffold.run([&] { run.run(startCodes); });
    return result;
}

}  // namespace ringalign
