#pragma once
// The alignment methods. Each sees only an Objective (objective.hpp).
#include <optional>
#include <string>
#include <vector>

#include "calibration.hpp"
#include "filter_design.hpp"
#include "objective.hpp"

namespace ringalign {

enum class AlignmentMethod { Paper, Fast };
AlignmentMethod methodFromName(const std::string& name);  // "paper" | "fast"; throws InputError
std::string methodName(AlignmentMethod method);

struct PaperOptions {
    int coordinateDescentCycles = 8;   // paper's experiment: 5-10; its simulation: 10
    int nelderMeadIterations = 40;     // paper's experiment: 30-50; its simulation: up to 400
    double nelderMeadInitialStepFraction = 0.1;  // of the code range
};

// The `fast` method: core/align_fast.cpp runs the stages, each in its own
// file (core/fast_*.cpp); docs/fast-method.md explains them. Options are
// grouped per stage; alignFast() validates them (InputError).
struct FastOptions {
    // How a setting moves its ring's phase. Automatic: the heater power law
    // (phase grows with code^2, slope unknown per ring and estimated from the
    // readings) when the objective has integer codes, as hardware does; else
    // linear over exactly one period, as the Objective promises for ideal mode.
    enum class HeaterLaw { Automatic, Linear, Power };
    struct Heater {
        HeaterLaw law = HeaterLaw::Automatic;
        // Where to look for the phase a heater adds at full scale (the slope):
        // the chips are specified to reach one FSR plus crosstalk, with some spare.
        double minFullScalePhaseRad = 1.0 * 6.283185307179586;
        double maxFullScalePhaseRad = 3.0 * 6.283185307179586;
    } heater;

    // Stage 1, the through-port pass (core/fast_through_pass.cpp): each ring
    // in turn from the input side to a through extremum.
    enum class ThroughTarget { Alternating, Minima };
    struct ThroughPass {
        // Off: start the drop cycles at once (re-aligning a filter that is
        // already close); only honoured with a known slope (linear law), since
        // on hardware the pass also estimates it.
        bool enabled = true;
        // Alternating: ring 1 to a minimum, ring 2 to a maximum, ... (Dishal).
        // Minima: every ring to a minimum, which survives thermal crosstalk.
        ThroughTarget target = ThroughTarget::Minima;
        // Power law: the heaters start at this fraction of full power and each
        // ring takes the code nearest it for its through target.
        double homeDriveFraction = 0.45;
        // Readings per ring when the slope is known: five fix the ratio of sinusoids exactly.
        int samplesKnownSlope = 5;
        // Readings per ring, evenly in heater power, when the slope is unknown
        // and settings are continuous (the fit needs the slope too).
        int samplesUnknownSlope = 20;
        // Integer codes: a coarse sweep of this many readings over the whole
        // range, evenly in heater power (so evenly in phase: a resonance is as
        // likely anywhere in the period), then a fine one of fineSamples
        // readings over one coarse spacing either side of the feature nearest home.
        int coarseSamples = 32;
        int fineSamples = 9;
        // With the design known (Model::design) the coarse sweep's spacing
        // is instead this many half-widths of the ring's through feature as
        // the pass meets it (FilterResponse::passFeatureHalfWidthRad): 1 puts
        // two readings inside its full width at half depth, wherever it lies.
        // At least minCoarseSamples readings; at most one per code at the
        // top of the range (finer would read the same codes again).
        double coarseSpacingHalfWidths = 1.0;
        int minCoarseSamples = 16;
        // Thermal crosstalk between neighbouring heaters: moving a ring's
        // heater shifts the ring before it by about this times the same
        // drive, so the pass's sweeps take that ring's heater back as much.
        double neighbourCrosstalkGuess = 0.03;
        // Integer codes: before each ring's coarse sweep, the crosstalk of its
        // heater onto the ring before is measured (that ring's through dip
        // located by the exact ratio fit with this ring's heater at two
        // drives a period apart) and compensated instead of the guess.
        bool measureNeighbourCrosstalk = true;
        // Integer codes: a ring whose coarse feature is less than twice as
        // deep as the through step one code of the ring before makes is
        // swept again with each segment read at the ring before's whole
        // codes either side of its compensation, interpolated between them
        // (a narrow chain's through moves more for a code of the ring before
        // than for the swept ring's own resonance). Off: with the crosstalk
        // measured it gains 2 points of success on random chips but costs
        // paper5 12 % more reads (docs/fast-method.md#where-the-pass-fails-on-hardware).
        bool interpolateNeighbour = false;
        // Coarse minima at least this fraction as deep as the deepest are the
        // same resonance one period apart (their spacing gives the slope).
        double aliasDepthFraction = 0.9;
        // Ring 1: a second dip this deep that is no alias is the ring 1 / ring 2
        // supermode split; ring 2 then moves by splitDetuneDrive and ring 1 is swept again.
        double splitDepthFraction = 0.3;
        double splitDetuneDrive = 0.35;
        // The drop near a through minimum this many times above the sweep's
        // median and the deepest minimum's drop marks that minimum as the resonance.
        double dropInformsRatio = 3.0;
        // After the pass: a setting read during it with a drop this many times
        // stronger than the pass's end is where the drop cycles start.
        double restartFromBestDropRatio = 10.0;
    } through;

    // Stage 2, drop cycles (core/fast_drop_cycles.cpp): a sinusoid fit of
    // 1/drop along each ring in turn.
    struct DropCycles {
        int maxCycles = 12;
        // Readings per ring in the first (wide) cycle: over the whole range
        // evenly in power (unknown slope), or over one period (known slope).
        int firstCycleSamples = 8;
        int firstCycleSamplesKnownSlope = 3;
        // Power law: the whole-range line moves the ring's neighbours' heaters
        // back by their estimated crosstalk, so they stay where they are and
        // the fitted slope is the ring's own (their drift biased it low).
        bool compensateWideLine = true;
        // Phase offsets of the two probes either side in later cycles: wide
        // where the fit is exact, narrow where crosstalk bends the line.
        double probeOffsetKnownSlopeRad = 2.0943951023931957;  // 2 pi / 3
        double probeOffsetUnknownSlopeRad = 0.5;
        // Converged once no ring moved more than this: phase (continuous) or codes (integer).
        double convergedPhaseRad = 2e-4;
        double convergedCodes = 1.0;
        // Continuous settings: the fit's prediction stands for the reading at the new setting.
        bool predictSettledDrop = true;
    } cycles;

    // Stage 3, joint Newton (core/fast_joint_step.cpp): a quadratic model of
    // 1/drop in all rings at once near the optimum.
    struct JointStep {
        int cyclesBeforeKnownSlope = 4;    // drop cycles before it (ideal mode)
        int cyclesBeforeUnknownSlope = 2;  // the same on hardware
        int maxSteps = 3;                  // 0: no joint stage
        // When the model shows no maximum: more cycles and another try, this many times.
        int retries = 2;
        // Probe offset per ring, in phase: small where readings are exact,
        // larger where noise would swamp them.
        double probeKnownSlopeRad = 0.03;
        double probeUnknownSlopeRad = 0.15;
        // Exact readings: at most this fraction of each ring's half-width at
        // half drop (as its drop fit measured it), so narrow designs get narrow probes.
        double probeFractionOfHalfWidth = 0.02;
        // Noisy readings: at most this fraction, so that a narrow ring's
        // probes stay on its peak, where the quadratic model holds.
        double noisyProbeFractionOfHalfWidth = 0.5;
        double maxStepRad = 0.6;  // largest Newton move of any ring, in phase
    } joint;

    // Continuous settings, after the joint step (core/fast_centre.cpp): every
    // ring moved by one phase until the drop reads the same on both band
    // edges: the centre of a passband whose top is too flat to show it.
    struct Centre {
        bool enabled = true;
        // Only on a flat passband: where the joint model's curvature along the
        // common mode (per ring) is below this fraction of the rings' own.
        double flatCommonCurvature = 0.05;
        // The edge probes go where the drop is this fraction of the centre's
        // (between low and high), starting a ring's half-width out and
        // widened or narrowed by widthFactor, at most maxWidthSteps times.
        double edgeDropLow = 0.2, edgeDropHigh = 0.8;
        double widthFactor = 1.6;
        int maxWidthSteps = 8;
        double fallbackWidthRad = 0.3;  // when no drop fit measured a half-width
        double firstShiftFraction = 0.05;  // of the width: the secant's first step
        int maxSecantSteps = 6;
        // The centred setting stands unless it reads this much lower
        // (relative): off the ridge, the differential optimum lies a little
        // elsewhere, and the joint step that follows finds it.
        double flatTopTolerance = 0.01;
        // Rounds of centring and a joint step, until the centre moves less
        // than cycles.convergedPhaseRad.
        int rounds = 4;
    } centre;

    // Stage 4 (integer codes, core/fast_polish.cpp): single-code hill-climb
    // from the best reading; stops after a pass without improvement.
    struct Polish {
        int maxPasses = 8;
        // Hardware with the design known (Model::design), 3 rings or more,
        // once at the end of the run: each inner ring's single-code steps
        // with the end rings re-tuned (a drop fit each) before the step is
        // judged, where the design's pull moves an end ring's best setting by
        // more than a code per code of that ring (FastRun::relaxedPolish).
        bool relaxEndRings = true;
        // Hardware with the design known, once at the end of the run after
        // the relaxed polish (FastRun::curvaturePolish): the drop's slope and
        // curvature along each ring (a code either way), the design's
        // curvature for how the rings pull on each other, and the grid points
        // nearest the peak they predict read in turn, this many per pass,
        // with every ring within curvatureRadiusCodes of where the pass began.
        bool curvatureSteps = true;
        int curvatureCandidates = 3;
        double curvatureRadiusCodes = 2.0;
    } polish;

    // Rings at an end of their range (power law, core/fast_edges.cpp).
    struct Edges {
        // Before the joint stage and the polish: a ring within this phase of
        // an end moves to its alias one period away.
        double recentreMarginRad = 0.4;
        // Integer codes, after the polish: a ring within this phase of an end
        // has its alias branch tried with the others re-tuned; the stronger drop wins.
        double escapeMarginRad = 0.15;
    } edges;

    // The whole method again from other home powers (integer codes,
    // core/align_fast.cpp) when the stages after the pass needed more than
    // afterReadsPerRing reads per ring (a hard path); the best is kept. 0: never.
    // With the design known (Model::design), an attempt first checks whether
    // it has aligned: one more drop cycle measures every ring's drop
    // half-width, and when each is within widthRatio of the design's at
    // alignment (FilterResponse::alignedHalfWidthRad) the attempt stands.
    // A false optimum leaves some ring's line several times wider or
    // narrower; the chip's own differences from its design, tens of percent.
    // Attempts from different home powers fail together often but not
    // always (random chips, 1,000 trials, traced with a scratch program:
    // 3 attempts 91.5 %, 6 94.1 %, 11 95.1 %; docs/fast-method.md#retry): six, the
    // extra ones only on chips where every earlier one failed the check.
    struct Retry {
        int afterReadsPerRing = 40;
        std::vector<double> homeDriveFractions = {0.2, 0.7, 0.35, 0.85, 0.1};
        double widthRatio = 2.0;  // 0: no check, every hard path retries
    } retry;

    // The model stage (core/fast_model_stage.cpp), right after the through
    // pass: with the filter's design known, a fit of every ring's offset (and
    // on hardware its heater slope, the detector gains and a few global chip
    // parameters) to all readings so far, then a jump to the resonances it
    // predicts, checked by one reading. Readings the design cannot explain
    // (a wrong design) leave the other stages to do the work.
    struct Model {
        // The filter as designed, with as many rings as the objective; none: no model stage.
        std::optional<FilterDesign> design;
        // Fits from redrawn offsets when the first guess leaves readings
        // unexplained, this many per ring: each ring adds valleys to the cost
        // (a ring on a wrong feature), so a fixed count that suffices at 5
        // rings leaves about one 11-12 ring run in 300 unexplained.
        int randomStartsPerRing = 5;
        // Jumps whose reading disagrees with the prediction: each is added to
        // the readings and fitted again, this many times in all.
        int rounds = 6;
        // Exact readings: a run that ends with a drop other than the design's
        // aligned drop (below it, or above it on a rippled design) did not
        // align, whatever the stages after an unexplained model stage
        // reached; the model stage then runs once more on every reading taken
        // (those near where the stages ended constrain the fit afresh), and
        // moves the rings only if the readings are explained.
        bool refitWhenOffDesign = true;
        // Exact readings (ideal mode) are explained when the fit's RMS
        // residual (log drop, through in transmission) is below this.
        double exactRms = 1e-5;
        // Hardware (power law): also fit heater slopes, detector gains, the
        // inner-coupling scale, the loss and a common neighbour crosstalk.
        // Off by default: on random chips the fit is still too slow (seconds
        // per run) and lands off the peak often enough that the other stages
        // redo the work (docs/fast-method.md#model-stage).
        bool onHardware = false;
        // Hardware: the drop's floor in its log residual, as a fraction of
        // the fitted aligned drop (about one reading's detector noise).
        double noiseFloorFraction = 1e-2;
        // Hardware: a jump stands when it reads at least this fraction of
        // the drop the model predicts there (the polish finishes it).
        double hardwareAgreeFraction = 0.5;
        // Hardware: random starts per round after the first (which fits from the pass alone).
        int hardwareRandomStarts = 6;
        int hardwareIterations = 60;  // Levenberg-Marquardt iterations per fit
    } model;
};

struct AlignmentOptions {
    AlignmentMethod method = AlignmentMethod::Fast;
    PaperOptions paper;
    FastOptions fast;
    std::vector<double> startCodes;    // empty: start from all zeros (heaters off)
};

struct StageSummary {
    std::string stage;
    long readsAtEnd = 0;
    std::vector<double> codesAtEnd;
    Reading readingAtEnd;
};

struct AlignmentResult {
    std::vector<double> codes;         // final settings, applied on return
    Reading finalReading;
    long reads = 0;
    double seconds = 0;
    bool aborted = false;
    std::vector<StageSummary> stages;
    // The phase each heater adds to its own ring at the top code, as the method
    // estimated it on the way in (fast under the heater power law); empty: none.
    std::vector<double> fullScalePhaseRad;
    // How each was known; empty with fullScalePhaseRad.
    std::vector<V2piBasis> fullScalePhaseBasis;
    // fast on integer codes, per ring k >= 1: the crosstalk of heater k onto
    // ring k-1 the through pass measured, as ring k-1's drive per heater k's
    // drive (FastOptions::ThroughPass::measureNeighbourCrosstalk); NaN: not
    // measured. Empty: none measured.
    std::vector<double> neighbourCrosstalk;
};

// Runs the chosen method. Throws DeviceError on a fault; on abort returns with
// aborted = true and the best settings found so far applied if possible.
AlignmentResult align(Objective& objective, const AlignmentOptions& options);
AlignmentResult alignPaper(Objective& objective, const PaperOptions& options,
                           const std::vector<double>& startCodes = {});
AlignmentResult alignFast(Objective& objective, const FastOptions& options,
                          const std::vector<double>& startCodes = {});

}  // namespace ringalign
