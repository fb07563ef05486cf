#pragma once
// The state of one `fast` run and its stages (docs/fast-method.md). Each
// stage is a member defined in its own file, so a reader finds it alone and a
// test can run it alone on any Objective:
//   through pass   core/fast_through_pass.cpp   throughPass()
//                  core/fast_neighbour.cpp      the ring before: its crosstalk, compensation
//   drop cycles    core/fast_drop_cycles.cpp    dropCycles()
//   joint step     core/fast_joint_step.cpp     jointStage()
//   grid polish    core/fast_polish.cpp         polish(), relaxedPolish()
//                  core/fast_curvature_polish.cpp  curvaturePolish()
//   edges          core/fast_edges.cpp          recentreEdges(), escapeEdges()
//   model          core/fast_model_stage.cpp    modelStage()
//   retry          core/align_fast.cpp          run()
// Shared moves (reading, sampling a ring, choosing a setting): core/fast_run.cpp.
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "alignment.hpp"
#include "fast_model.hpp"
#include "run_scaffold.hpp"

namespace ringalign::fast_detail {

constexpr double kTwoPi = 2.0 * M_PI;

class FastRun {
public:
    FastRun(Objective& objective, const FastOptions& options, AlignmentResult& result, RunScaffold& scaffold);

    // The whole method with its retries; fills the result's codes and final reading.
    void run(const std::vector<double>& startCodes);

    // Stages, each callable alone from the settings now applied.
    void throughPass();
    // Up to `cycles` cycles of dropStep over the rings (the first wide if asked),
    // stopping early once no ring moves by more than the convergence limit.
    void dropCycles(int cycles, bool firstWide);
    // Returns false when the quadratic model is unusable (no maximum, degenerate).
    // keepModel: start from the last model's curvature (chord steps only).
    bool jointStage(bool keepModel = false);
    void polish() { polishFrom(attemptBestCodes_, attemptBestReading_); }
    // From the current setting: inner rings' single-code steps with the end
    // rings re-tuned after each (Polish::relaxEndRings); 3 rings or more.
    void relaxedPolish();
    // From the current setting, with the design's curvature known: the drop's
    // slope along every ring (a code either way), the peak the curvature puts
    // there, and the grid points nearest it read in turn; until none gains.
    void curvaturePolish();
    bool recentreEdges();
    void escapeEdges();
    // Continuous settings: every ring moved by one phase to the passband's centre.
    // Returns the common phase shift applied.
    double centrePassband();
    // With a design given (FastOptions::Model): fits the model to every
    // reading of the attempt and jumps to the resonances it predicts. Returns
    // false when the readings disagree with every fit (the design is not this
    // filter), the rings then at the strongest drop read (returnToBest) or
    // where the stage found them.
    bool modelStage(bool returnToBest = true);
    bool offDesignDrop();

    // What the stages share, for tests and for each other.
    const std::vector<double>& codes() const { return codes_; }
    const std::vector<double>& slopesRad() const { return slopeRad_; }
    // Heater slopes known beforehand (the pass measures them), for a stage run alone.
    void setSlopesRad(std::vector<double> slopes) {
        slopeRad_ = std::move(slopes);
        slopeBasis_.assign(slopeRad_.size(), V2piBasis::Measured);
    }
    // The design's log-drop curvature at alignment (designLogCurvature_), for a stage run alone.
    void setDesignCurvature(Eigen::MatrixXd logCurvature) { designLogCurvature_ = std::move(logCurvature); }
    bool powerLaw() const { return power_; }
    // Applies settings; the next currentReading() reads them.
    void applyCodes(const std::vector<double>& codes);
    // The reading at codes_, taken once per setting (measured: not a fit's prediction).
    const Reading& currentReading(bool measured = false);

private:
    struct Samples {
        std::vector<double> code, drive;
        std::vector<Reading> reading;
        void add(double c, double s, const Reading& r) {
            code.push_back(c);
            drive.push_back(s);
            reading.push_back(r);
        }
        bool has(double c) const { return std::find(code.begin(), code.end(), c) != code.end(); }
    };
    // The coarse sweep of one ring over its whole range and the dips it shows.
    struct CoarseDips {
        Samples coarse;
        // +1: the resonance is a through dip; -1: a bump (throughFeatureSign)
        double sign = 1.0;
        std::vector<double> dipDrive;  // the ring's resonance and its aliases, in drive
        int reference = -1;            // the coarse sample taken as the resonance
        bool split = false;            // a dip of some depth that is no alias (ThroughPass::splitDepthFraction)
        double referenceDepth = 0;     // the reference's depth below the background
        int backgroundSample = -1;     // the coarse sample nearest the background level
    };

    void attempt(const std::vector<double>& startCodes, double homeDriveFraction);
    // With the design known: whether the attempt ended aligned (Retry::widthRatio).
    bool attemptAligned();
    void finish();

    double drive(double code) const {
        const double x = code / codeMax_;
        return power_ ? x * x : x;
    }
    double codeForDrive(double s) const {
        s = std::clamp(s, 0.0, 1.0);
        return codeMax_ * (power_ ? std::sqrt(s) : s);
    }
    double settingForDrive(double s) const {
        const double c = codeForDrive(s);
        return integer_ ? std::round(c) : c;
    }
    void beginStage(const std::string& name);
    void endStage();

    // Applies settings and reads; returns the applied settings' reading.
    Reading readAt(const std::vector<double>& codes, std::vector<double>* applied = nullptr);
    // The attempt's earlier reading at exactly these settings, or a new one.
    Reading recallOrRead(const std::vector<double>& codes, std::vector<double>* applied = nullptr);
    // The highest setting ring `ring` can take (the station's limit), found without a reading.
    double topSetting(int ring);
    // An on-board sweep of ring `ring` (others held) over first..last by step;
    // returns the settings swept with their readings. Leaves the ring there.
    Samples sweepLine(int ring, int first, int last, int step);
    // The drive of ring `ring` whose phase is `offsetRad` from the current one,
    // moved by whole periods into the range where possible.
    double driveAtOffset(int ring, double offsetRad) const { return wrappedDrive(ring, drive(codes_[ring]) + offsetRad / slopeRad_[ring]); }
    // A drive moved by whole periods into [0, 1] where possible, then clamped.
    double wrappedDrive(int ring, double s) const;
    // The setting of ring `ring` whose phase is offsetRad from baseCode's:
    // by whole periods into the range under the linear law (one period spans
    // it), plainly under the power law (whose alias is a jump the neighbours feel).
    double settingAtOffset(int ring, double baseCode, double offsetRad) const;
    // The phase ring `ring` moves by from one setting to another (wrapped
    // under the linear law, where the range is one period).
    double phaseBetween(int ring, double fromCode, double toCode) const;
    // Reads ring `ring` at each requested setting (others held, or following
    // the compensated line), skipping repeats.
    void sampleRing(int ring, const std::vector<double>& settings, Samples& samples);
    // A line of one ring along which its neighbours' heaters are taken back by
    // their estimated crosstalk onto them (DropCycles::compensateWideLine):
    // ring -1, none.
    struct CompensatedLine {
        int ring = -1;
        double startDrive = 0;
        std::vector<int> neighbour;
        std::vector<double> crosstalk, neighbourStartDrive;  // per neighbour
    };
    CompensatedLine line_;
    void beginCompensatedLine(int ring);
    // With codes[line_.ring] set, the neighbours' codes that follow it.
    void compensateLine(std::vector<double>& codes);
    // Heater `heater`'s crosstalk onto ring `onto`, in that ring's drive per
    // the heater's: measured for the ring before, else the median of those
    // measured, else the guess (ThroughPass::neighbourCrosstalkGuess).
    double crosstalkEstimate(int heater, int onto) const;
    // The setting whose predicted value is highest (core/fast_run.cpp).
    template <typename Predict>
    double chooseSetting(int ring, double bestPhaseRad, double nearSetting, Predict predict) const;
    // Moves ring `ring` to its setting and marks whether a reading there exists.
    double moveRing(int ring, double setting, const Samples& samples);
    // Applies settings whose reading is already known (taken earlier, not a prediction).
    void applyWithReading(const std::vector<double>& codes, const Reading& reading);
    void setRingAndApply(int ring, double setting);
    // The settings for a probe displaced by `offset` (phase) from `centre`: at
    // least one code on the integer grid, mirrored when beyond the range.
    std::vector<double> probeSettings(const std::vector<double>& centre, const Eigen::VectorXd& offset) const;
    // A ring whose slope is unknown borrows the others' (the heaters are nominally alike),
    // with alsoKnownRad among them (the coarse sweep's fitted slopes).
    double fallbackSlope(const std::vector<double>& alsoKnownRad = {}) const;
    // A slope fitted within the heater's search range: a bound when the fit's best lies at its end.
    void setFittedSlope(int ring, double slopeRad);

    // through pass
    void throughStep(int ring);
    void throughDipStep(int ring);
    Samples fineFeature(int ring, double centreDrive, int top);
    // The setting of the ring before the swept one that keeps it tuned while
    // the swept ring is at `setting` (rounded on integer codes), and its drive between codes.
    double compensatedNeighbour(double setting) const;
    double compensatedNeighbourDrive(double setting) const;
    // A sweep segment read at the ring before's codes either side of its
    // compensation and interpolated between them (ThroughPass::interpolateNeighbour).
    Samples interpolatedSegment(int ring, int code, int end, int step);
    // interpolate: the ring before interpolated between codes (interpolatedSegment)
    CoarseDips coarseDips(int ring, int top, bool interpolate);
    // The coarse sweep's readings for `ring` (ThroughPass::coarseSpacingHalfWidths).
    int coarseCount(int ring, int top) const;
    void noteSweptSlope(int ring, const Samples& coarse, double featureDepth);
    // The largest through change one code of the ring before makes, ring `ring` at ringCode.
    double neighbourCodeStep(int ring, double ringCode);
    // Readings of ring `ring` at `count` settings evenly in drive over [fromDrive, toDrive].
    Samples sweepDrive(int ring, double fromDrive, double toDrive, int count, int top, bool interpolate = false);
    // core/fast_neighbour.cpp: the crosstalk of ring `ring`'s heater onto the
    // ring before it, measured before `ring`'s sweep (ThroughPass::measureNeighbourCrosstalk);
    // sets crosstalkEstimate_; returns the ring before's tuned drive between codes (NaN: none).
    double measureBeforeCrosstalk(int ring);
    // Its two sweeps a period of `ring` apart (core/fast_neighbour.cpp); NaN: no feature found.
    double crosstalkOverPeriod(int ring, double reference, double halfWidthRad, double pair);
    // The drive of ring `ring`'s through feature in a sweep along it, by the
    // exact ratio fit (NaN when the fit fails or the feature is not inside the sweep).
    double featureDriveByFit(int ring, const Samples& samples, double* halfWidthRad = nullptr) const;
    // drop cycles: one ring; returns how far it moved (codes or phase)
    double dropStep(int ring, bool wide);
    // joint step
    std::vector<double> jointProbesRad() const;
    bool jointMove(const Eigen::MatrixXd& hess, const Eigen::VectorXd& g, Eigen::VectorXd& move);
    double tryJointMove(const std::vector<double>& centre, const Reading& here, const Eigen::MatrixXd& hess,
                        const Eigen::VectorXd& g, Eigen::VectorXd move);
    // centring: the settings with every ring moved by offsetRad from codes_
    std::vector<double> commonShift(double offsetRad) const;
    // edges
    std::vector<double> aliasesAcrossEdges(double marginRad);
    // model stage
    ModelFitConfig modelConfig() const;
    ModelParameters modelStart() const;
    // Settings that put every ring of the fitted model on resonance, within the range.
    std::vector<double> resonanceSettings(const ModelParameters& p);
    std::vector<double> resonanceCodes(const ModelParameters& p);  // power law
    ModelFit fitModel(const ModelParameters& start, int round);
    void refineJump(const ModelParameters& fitted, int round);
    int sweptSlopes();
    ModelObservation observation(const std::vector<double>& codes, const Reading& r) const;
    bool modelAgrees(const ModelFit& fit, const Reading& predicted, const Reading& measured) const;
    // polish
    void polishFrom(std::vector<double> best, Reading bestReading);
    std::vector<double> commonStep(const std::vector<double>& codes, double sign) const;
    // The phase one code up from `code` moves ring `ring` by (its slope; power law).
    double codeStepRad(int ring, double code) const;
    // Whether re-tuning end ring `end` after a code of ring `ring` can move
    // it: the design's pull moves its best setting by more than one of its
    // codes (relaxedPolish); false without a design, true where the design's
    // end ring has no maximum to pull.
    bool endFollows(int end, int ring, const std::vector<double>& codes) const;

    template <typename Score>
    static double bestSampled(const Samples& samples, Score score) {
        size_t best = 0;
        for (size_t k = 1; k < samples.code.size(); ++k)
            if (score(samples.reading[k]) > score(samples.reading[best])) best = k;
        return samples.code[best];
    }
    static std::vector<double> thruOf(const Samples& samples);
    static std::vector<double> dropOf(const Samples& samples);

    Objective& obj_;
    const FastOptions& opt_;
    AlignmentResult& result_;
    RunScaffold& scaffold_;
    int rings_;
    double codeMax_;
    bool integer_;
    bool power_ = false;
    std::vector<double> slopeRad_;  // phase per unit drive, per ring
    std::vector<V2piBasis> slopeBasis_;  // how each was known
    std::vector<double> throughSign_;  // per ring: +1 its resonance is a through dip, -1 a bump
    double fineSetting_ = 0;           // fineFeature's result
    double sweptNeighbourSetting_ = 0; // the ring before's setting during the last sweep segment
    // neighbour heater crosstalk, as a ring's drive per neighbour's drive
    // (ThroughPass::neighbourCrosstalkGuess)
    double crosstalkEstimate_ = 0;
    // per ring: the crosstalk of its heater onto the ring before, as measured
    // (NaN until then; kept across attempts)
    std::vector<double> measuredCrosstalk_;
    bool interpolating_ = false;  // this ring's sweeps interpolate the ring before
    Samples lastFine_;            // the last fine sweep (the ring's feature, fineFeature)
    int lastFineRing_ = -1;
    struct PassStart {  // the swept ring's and the ring before it's drive as its step began
        // neighbourDrive: where the ring before is tuned with the swept ring at
        // ringDrive (its fitted feature between codes when measured)
        double ringDrive = 0, neighbourDrive = 0, neighbourTopDrive = 1;
    } passStart_;
    // Each ring's half-width at half drop as its last drop fit measured it
    // (0: not yet); the joint and centring stages scale their probes by it.
    std::vector<double> halfWidthRad_;
    std::vector<double> designHalfWidthRad_;  // the design's at alignment (with a design)
    std::map<std::vector<double>, Reading> readings_;  // every reading since the attempt began, by its settings
    // With a design: the curvature H of the log drop at alignment, per rad^2
    // (alignedLogDropCurvature). An end ring's best phase moves by
    // -H(end, i) / H(end, end) per phase of ring i: its pull (endFollows).
    Eigen::MatrixXd designLogCurvature_;
    std::vector<double> designPassWidthRad_;  // the through feature's half-width in the pass (with a design)
    // Heater slopes fitted to coarse sweeps that showed one feature
    // (noteSweptSlope): they set later sweeps' density, nothing else.
    std::vector<double> sweptSlopesRad_;
    double homeSetting_ = 0;        // the through pass prefers settings near this
    std::vector<double> codes_;     // applied settings
    Reading current_;
    bool haveCurrent_ = false;
    bool currentPredicted_ = false;  // current_ is a fit's prediction, not a reading
    bool branchLocked_ = false;      // settings stay in the period they are in
    std::vector<double> attemptBestCodes_;  // since the current attempt's start
    Reading attemptBestReading_;
    long readsAfterPass_ = 0;
    // The joint model's curvature, kept for chord steps until the attempt ends.
    Eigen::MatrixXd jointHessian_;
    bool haveJointHessian_ = false;
    // The joint model found the common mode flat: the centring stage is needed.
    bool flatPassband_ = false;
    std::string stagePrefix_;
    // model stage: the design's model and every reading of the attempt
    std::optional<FilterModel> model_;
    std::vector<ModelObservation> observations_;
    double modelPeakDrop_ = 0;  // the fitted chip's aligned drop, in reading units
    bool slopesSwept_ = false;  // every ring's slope fitted from its own sweep
};

// The `count` integer points nearest `centre` in the metric (positive
// definite), nearest first; none when the metric is not.
std::vector<std::vector<double>> nearestGridPoints(const Eigen::MatrixXd& metric, const Eigen::VectorXd& centre,
                                                   int count);

// The middle value (the upper of the two middle ones for an even count).
double upperMedian(std::vector<double> values);
// +1 when the through's narrow feature along a sweep is a dip, -1 when it is a
// bump: with the rings before it on resonance, a ring's resonance can raise
// the through (the chain before it then reflects). A ratio of sinusoids spends
// less than half its period on the side of its mid-level where its narrow
// extremum lies. `drive` increasing.
double throughFeatureSign(const std::vector<double>& drive, const std::vector<double>& thru);
// The drive of a through feature (a dip for sign +1, a bump for -1) in a
// sweep along one ring, by the exact ratio-of-sinusoids fit in phase
// slopeRad * drive: between the sweep's settings. NaN when the fit fails, does
// not follow the readings, or puts the feature outside the sweep's inner settings.
// `drive` increasing.
// halfWidthRad (optional): the fitted feature's half-width at half depth.
double throughFeatureDrive(const std::vector<double>& drive, const std::vector<double>& thru, double slopeRad,
                           double sign, double* halfWidthRad = nullptr);
// The vertex of the parabola through three points, within their span (x1 if not convex).
double parabolaVertex(double x0, double x1, double x2, double y0, double y1, double y2);

// The setting whose predicted value is highest: the fitted optimum's phase
// in every period that the range holds (rounded both ways on integer
// codes) and the two range ends; ties go to the setting nearest the current.
template <typename Predict>
double FastRun::chooseSetting(int ring, double bestPhaseRad, double nearSetting, Predict predict) const {
    const double slope = slopeRad_[ring];
    const double period = kTwoPi / slope;
    std::vector<double> candidates = {0.0, codeMax_};
    double s = bestPhaseRad / slope;
    s -= std::floor(s / period) * period;  // smallest non-negative drive at that phase
    for (; s <= 1.0; s += period) {
        const double c = codeForDrive(s);
        if (integer_) {
            candidates.push_back(std::floor(c));
            candidates.push_back(std::min(codeMax_, std::ceil(c)));
        } else {
            candidates.push_back(c);
        }
    }
    double best = nearSetting, bestValue = -std::numeric_limits<double>::infinity();
    for (double c : candidates) {
        // a branch being tried stays within half a period of where it is
        if (branchLocked_ && std::fabs(drive(c) - drive(nearSetting)) > 0.5 * period) continue;
        const double v = predict(slope * drive(c));
        const double tolerance = 1e-9 * std::fabs(v);
        if (v > bestValue + tolerance ||
            (v >= bestValue - tolerance && std::fabs(c - nearSetting) < std::fabs(best - nearSetting))) {
            best = c;
            bestValue = std::max(v, bestValue);
        }
    }
    return best;
}

}  // namespace ringalign::fast_detail
