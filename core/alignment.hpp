#pragma once
// The alignment methods. Each sees only an Objective (objective.hpp).
#include <string>
#include <vector>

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

// The `fast` method (core/align_fast.cpp, whose header comment explains the stages).
struct FastOptions {
    // How a setting moves its ring's phase. Automatic: the heater power law
    // (phase grows with code^2, slope unknown per ring and estimated from the
    // readings) when the objective has integer codes, as hardware does; else
    // linear over exactly one period, as the Objective promises for ideal mode.
    enum class HeaterLaw { Automatic, Linear, Power };
    HeaterLaw heaterLaw = HeaterLaw::Automatic;

    // Stage 1, the through-port pass: each ring in turn from the input side to
    // a through extremum (throughTarget). Off: start the drop cycles at once
    // (re-aligning a filter that is already close); only honoured with a known
    // slope (linear law), since on hardware the pass also estimates it.
    bool throughPass = true;
    // Which through extremum each ring is sent to. Alternating: ring 1 to a
    // minimum, ring 2 to a maximum, ... (Dishal). Minima: every ring to a
    // minimum (with rings 1..i on resonance the through is at a minimum along
    // each of them), which survives thermal crosstalk far better.
    enum class ThroughTarget { Alternating, Minima };
    ThroughTarget throughTarget = ThroughTarget::Minima;
    // Power law: the heaters start at this fraction of full power and each ring
    // takes the code nearest it for its through target, so no ring moves by
    // more than about half a period and warms its tuned neighbours little.
    double homeDriveFraction = 0.45;
    // Readings per ring when the slope is known: five fix the ratio of
    // sinusoids exactly.
    int throughSamplesKnownSlope = 5;
    // Readings per ring, spread evenly in heater power over the whole range,
    // when the slope is unknown and settings are continuous: the fit needs the
    // slope too (its estimate is rough; the first drop cycle measures it again).
    int throughSamplesUnknownSlope = 20;
    // Integer codes (hardware): each ring's through dip is found by on-board
    // sweeps instead (one round trip each): a coarse one over the whole range
    // in steps of this many codes (8: about 0.5 rad apart at full power, finer
    // than a dip is wide) ...
    int throughCoarseStepCodes = 8;
    // ... then a fine one over one coarse step either side of the dip nearest
    // home, in steps of this many codes.
    int throughFineStepCodes = 2;
    // Local minima of the coarse sweep at least this fraction as deep as the
    // deepest are the same resonance one period apart (their spacing gives the
    // heater's slope); shallower ones are other rings' features.
    double throughAliasDepthFraction = 0.9;
    // Ring 1 is swept first, with no tuned ring before it, so alone it shows one
    // dip per period. A second dip at least this fraction as deep that is no
    // alias is the ring 1 / ring 2 supermode splitting: ring 2 sits near
    // resonance and neither dip is ring 1's. Ring 2 then moves by this much
    // drive (a third of a period or more) and ring 1 is swept again; if that
    // sweep shows a split too, ring 2 goes back and the first sweep stands.
    double throughSplitDepthFraction = 0.3;
    double throughSplitDetuneDrive = 0.35;
    // Once the drop near a through minimum stands this many times above the
    // sweep's median drop and above the drop at the deepest minimum, that
    // minimum is taken as the ring's resonance instead.
    double throughDropInformsRatio = 3.0;
    // After the pass: when a setting read during it gave a drop this many
    // times stronger than the pass's end, the drop cycles start from there.
    double restartFromBestDropRatio = 10.0;
    // Where to look for the phase a heater adds at full scale (the slope): the
    // chips are specified to reach one FSR plus crosstalk, with some spare.
    double minFullScalePhaseRad = 1.0 * 6.283185307179586;
    double maxFullScalePhaseRad = 3.0 * 6.283185307179586;

    // Stage 2, drop cycles: a sinusoid fit of 1/drop along each ring in turn.
    int maxCycles = 12;
    // Readings per ring in the first cycle, spread evenly in heater power over
    // the whole range (unknown slope: they measure it): right after the through
    // pass the drop can still be far below its aligned peak.
    int firstCycleSamples = 8;
    int firstCycleSamplesKnownSlope = 3;  // known slope: spread over one period
    // Phase offsets of the two probes either side of the current setting in
    // later cycles. Wide probes make a noise-free fit exact; on hardware they
    // must stay narrow because crosstalk bends the line a ring's heater moves
    // along (its neighbours' phases move with it).
    double probeOffsetKnownSlopeRad = 2.0943951023931957;  // 2 pi / 3
    double probeOffsetUnknownSlopeRad = 0.5;
    // Stop cycling when no ring moved more than this: phase (continuous
    // settings) or codes (integer settings).
    double convergedPhaseRad = 2e-4;
    double convergedCodes = 1.0;
    // Continuous settings: take the fit's prediction of the drop at the new
    // setting instead of reading it (exact in ideal mode; saves a read per ring).
    bool predictSettledDrop = true;

    // Stage 3, joint Newton: near the optimum a quadratic model of 1/drop in
    // all rings at once (1 + 2N + N(N-1) readings around the current setting
    // for the first step, 2N for each later one) takes out the coupling
    // between rings and the crosstalk that make ring-by-ring cycles crawl.
    int cyclesBeforeJointKnownSlope = 4;    // drop cycles before the joint stage (ideal mode)
    int cyclesBeforeJointUnknownSlope = 2;  // the same on hardware
    int maxJointSteps = 3;                  // 0: no joint stage
    // When the quadratic model shows no maximum: cycles (the first wide on
    // hardware) and another try, this many times.
    int jointRetries = 2;
    // Power law: before the joint stage and before the polish, a ring within
    // this phase of an end of its range moves to its alias one period away
    // (when that is in range), where it can follow its optimum.
    double edgeMarginRad = 0.4;
    // Integer codes, after the polish: a ring within this phase of an end of its
    // range may have its optimum beyond that end, where no local step reaches
    // (the jump to the alias warms its neighbours, so a reading there is worse
    // until they follow). Its alias branch is tried with the others re-tuned
    // around it, and the branch with the stronger drop is kept.
    double edgeEscapeMarginRad = 0.15;
    // Integer codes: when the stages after the through pass needed more than
    // this many reads per ring, the run took a hard path (a state the
    // single-ring and joint moves could hardly leave). On 10,000 random
    // 5-ring chips (bench_fast) runs that aligned needed a median of 138
    // reads there (p90 237), those that did not 240 or more. The
    // whole method runs again with the heaters homed at the next power, so
    // each ring takes another alias and the pass another path, as long as the
    // runs stay hard and homes are left; the best result is kept. 0: never.
    int retryAfterReadsPerRing = 40;
    std::vector<double> retryHomeDriveFractions = {0.2, 0.7};
    // Probe offset per ring, in phase: small where readings are exact (the
    // model's cubic terms are the error), larger where noise would swamp them.
    double jointProbeKnownSlopeRad = 0.03;
    double jointProbeUnknownSlopeRad = 0.15;
    double jointMaxStepRad = 0.6;           // largest Newton move of any ring, in phase

    // Stage 4 (integer codes): hill-climb over single-code steps of each ring
    // from the best reading; stops after a pass without improvement.
    int maxPolishPasses = 8;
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
};

// Runs the chosen method. Throws DeviceError on a fault; on abort returns with
// aborted = true and the best settings found so far applied if possible.
AlignmentResult align(Objective& objective, const AlignmentOptions& options);
AlignmentResult alignPaper(Objective& objective, const PaperOptions& options,
                           const std::vector<double>& startCodes = {});
AlignmentResult alignFast(Objective& objective, const FastOptions& options,
                          const std::vector<double>& startCodes = {});

}  // namespace ringalign
