#pragma once
// The paper's robustness study, for either method: many alignments from
// random starts, with their success rate and read counts.
// Ideal mode: the paper's simulation (uniform starting phases in [-pi, pi]^N
// on a design, continuous settings, no noise), success ||phi|| <= 0.02 rad.
// Hardware mode: one random chip per trial (V^2 heaters, crosstalk, 8-bit
// DAC, detector noise), success when the drop at the target is within 0.2 dB
// of the perfectly aligned filter's.
// Designs: one design (name or file) for every trial, or a random design per
// trial (random_design.hpp) drawn from the trial's own seed, with a random
// chip of it in hardware mode. Figures come per order and flat vs rippled too.
// Deterministic for a seed whatever the thread count: trial i draws from its own seed.
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "alignment.hpp"
#include "random_design.hpp"

namespace ringalign {

enum class StudyMode { Ideal, Hardware };
StudyMode studyModeFromName(const std::string& name);  // "ideal" | "hardware"; throws InputError
std::string studyModeName(StudyMode mode);

// The paper's simulation settings: 10 coordinate-descent cycles, up to 400 Nelder-Mead iterations.
PaperOptions idealPaperOptions();

// Nearest-neighbour thermal crosstalk of a hardware study's chips
// (setNearestNeighbourCrosstalk): each trial draws its fraction uniformly in
// [low, high], so low == high fixes it.
struct CrosstalkRange {
    double low = 0, high = 0;
    void validate() const;  // InputError unless 0 <= low <= high < 1
};

struct StudyOptions {
    int trials = 100;
    std::uint64_t seed = 1;
    AlignmentMethod method = AlignmentMethod::Paper;
    StudyMode mode = StudyMode::Ideal;
    int threads = 1;
    std::string design = "paper5";   // name or file (loadDesign)
    bool randomDesigns = false;       // instead: a random design per trial,
    RandomDesignRanges designRanges;  // from these ranges (minRings, maxRings, ...)
    double targetNm = 1550.0;         // hardware mode's reference wavelength
    // Hardware mode: the chips' nearest-neighbour crosstalk; unset, the generator's own (2-5 %).
    std::optional<CrosstalkRange> crosstalk;
    double successPhaseRad = 0.02;    // ideal mode
    double successToleranceDb = 0.2;  // hardware mode
    // Method options; the paper's defaults follow the mode unless set here.
    bool paperOptionsGiven = false;
    PaperOptions paper;
    FastOptions fast;
};

struct StudyTrial {
    int rings = 0;
    std::string response;        // "butterworth" | "chebyshev" for random designs, "design" for a given one
    bool flat = true;            // random: RandomDesign::flat; given: its spectrum's ripple <= 0.05 dB
    bool success = false;
    long reads = 0;
    double phaseErrorRad = 0;
    double dropShortfallDb = 0;  // hardware mode; 0 in ideal mode
    double crosstalk = 0;        // hardware mode with StudyOptions::crosstalk: the trial's fraction
    std::vector<StageSummary> stages;  // as the method reported them
};

// The figures of a group of trials.
struct StudyFigures {
    int trials = 0;
    double successRate = 0;
    double readsMedian = 0, readsP95 = 0;
    long readsMax = 0;
    double phaseErrorMedian = 0, phaseErrorMax = 0;
    double readsMedianPerRing = 0;  // median of reads / rings over the trials
};

struct StudyResult {
    int trials = 0;
    double successRate = 0;
    double readsMedian = 0, readsP95 = 0;
    long readsMax = 0;
    double phaseErrorMedian = 0, phaseErrorMax = 0;
    double seconds = 0;
    std::vector<StudyTrial> perTrial;
    std::vector<std::pair<int, StudyFigures>> byRings;             // ascending order, only orders drawn
    std::vector<std::pair<std::string, StudyFigures>> byResponse;  // "flat", "rippled": only those drawn

    std::optional<CrosstalkRange> crosstalk;  // as the options gave it

    // trials, success_rate, reads_median, reads_p95, reads_max,
    // phase_error_median, phase_error_max, seconds, and
    // by_rings: [{rings, trials, success_rate, reads_median, reads_p95, reads_max,
    //             phase_error_median, phase_error_max, reads_median_per_ring}],
    // by_response: [{response: "flat" | "rippled", the same but rings}],
    // and with a crosstalk range, crosstalk: {low, high}
    nlohmann::json toJson() const;
};

// The seed of trial i of a study (a SplitMix64 step): independent streams.
std::uint64_t trialSeed(std::uint64_t studySeed, int trial);

// The seed of trial i's random design (independent of its start and chip seeds).
std::uint64_t trialDesignSeed(std::uint64_t studySeed, int trial);

// The figures of any set of trials (nearest-rank percentiles).
StudyFigures studyFigures(const std::vector<const StudyTrial*>& trials);

// One trial, as the study runs it.
StudyTrial runStudyTrial(const StudyOptions& options, int trial);
StudyResult runStudy(const StudyOptions& options);

}  // namespace ringalign
