// What holds `fast`'s through pass back on random hardware chips: the same
// random designs and chips (a study's trials) with one thing changed at a
// time: the chips' thermal crosstalk, the pass's crosstalk guess, the heater
// DACs' resolution, the coarse sweep's density. Per case: how often the pass
// alone leaves the drop within 3 dB of the aligned filter's (it found every
// ring), how often the first attempt ends aligned, and how often the whole
// method does (0.2 dB, the study's rule). docs/fast-method.md#where-the-pass-fails.
// Run by hand:
//   build/tests/bench/bench_through_pass [trials=100] [seed=9] [min rings=6] [max rings=12] [case filter]
// (the filter: only the cases whose name contains it)
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>
#include <vector>

#include "alignment.hpp"
#include "chip_station.hpp"
#include "random_design.hpp"
#include "study.hpp"

using namespace ringalign;

namespace {

struct Case {
    std::string name;
    std::function<void(ChipSpec&)> chip;
    std::function<void(FastOptions&)> method;
};

struct Outcome {
    int passFound = 0, firstAligned = 0, aligned = 0;
    std::vector<long> reads;
    // |measured - true| of each neighbour pair's crosstalk the pass measured
    // (heater k onto ring k-1, in ring k-1's drive per heater k's drive)
    std::vector<double> crosstalkError;
    int pairs = 0;  // pairs the pass could have measured
};

// The chip's crosstalk of heater k onto ring k-1 in the pass's units: ring
// k-1's drive that gives the same phase as a unit of heater k's drive (phase
// grows as 2 pi (V / V2pi)^2, so the heaters' V2pi convert).
double trueBackwardCrosstalk(const ChipSpec& s, int k) {
    const double ratio = s.v2piV[k - 1] / s.v2piV[k];
    return s.crosstalk(k - 1, k) * ratio * ratio;
}

// Nearest-neighbour crosstalk in one direction only: each heater warms the
// ring before it (backward) or the ring after it.
void oneWayCrosstalk(ChipSpec& s, double fraction, bool backward) {
    setNearestNeighbourCrosstalk(s, fraction);
    for (int i = 0; i < s.crosstalk.rows(); ++i)
        for (int j = 0; j < s.crosstalk.cols(); ++j)
            if (i != j && j != (backward ? i + 1 : i - 1)) s.crosstalk(i, j) = 0;
}

bool isRetryStage(const StageSummary& s) { return s.stage.rfind("retry", 0) == 0; }

Outcome runCase(const Case& c, int trials, std::uint64_t seed, const RandomDesignRanges& ranges) {
    Outcome out;
    for (int i = 0; i < trials; ++i) {
        const RandomDesign d = randomDesign(trialDesignSeed(seed, i), ranges);
        const std::uint64_t s = trialSeed(seed, i);
        ChipSpec spec = randomChip(s, d.design);
        c.chip(spec);
        ChipStation station(spec, 1550.0, s ^ 0x5EEDULL);
        FastOptions options;
        options.model.design = d.design;
        c.method(options);
        const AlignmentResult r = alignFast(station, options);
        const SimulatedChip& chip = *station.simulatedChip();
        const double peak = chip.alignedDropReadingV();
        if (!r.stages.empty() && r.stages.front().readingAtEnd.drop >= 0.5 * peak) ++out.passFound;
        double firstDrop = 0;
        for (const StageSummary& st : r.stages)
            if (!isRetryStage(st)) firstDrop = st.readingAtEnd.drop;
        // the first attempt within 0.2 dB of the aligned drop (readings carry noise)
        if (firstDrop >= 0.955 * peak) ++out.firstAligned;
        if (chip.dropShortfallDb(1550.0, r.codes) <= 0.2) ++out.aligned;
        out.reads.push_back(r.reads);
        out.pairs += chip.spec().ringCount() - 1;
        for (size_t k = 1; k < r.neighbourCrosstalk.size(); ++k)
            if (!std::isnan(r.neighbourCrosstalk[k]))
                out.crosstalkError.push_back(
                    std::fabs(r.neighbourCrosstalk[k] - trueBackwardCrosstalk(chip.spec(), static_cast<int>(k))));
    }
    return out;
}

}  // namespace

int main(int argc, char** argv) {
    const int trials = argc > 1 ? std::atoi(argv[1]) : 100;
    const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 9;
    RandomDesignRanges ranges;
    ranges.minRings = argc > 3 ? std::atoi(argv[3]) : 6;
    ranges.maxRings = argc > 4 ? std::atoi(argv[4]) : 12;
    if (trials < 1 || ranges.minRings < 2 || ranges.maxRings < ranges.minRings) {
        std::fprintf(stderr, "usage: bench_through_pass [trials>=1] [seed] [min rings>=2] [max rings>=min]\n");
        return 2;
    }
    auto asDrawn = [](ChipSpec&) {};
    auto defaults = [](FastOptions&) {};
    auto noCrosstalk = [](ChipSpec& s) { setNearestNeighbourCrosstalk(s, 0.0); };
    auto nearestOnly = [](ChipSpec& s) {  // the second neighbour's (and further) crosstalk removed
        for (int i = 0; i < s.crosstalk.rows(); ++i)
            for (int j = 0; j < s.crosstalk.cols(); ++j)
                if (std::abs(i - j) >= 2) s.crosstalk(i, j) = 0;
    };
    const std::vector<Case> cases = {
        {"as drawn (crosstalk 2-5 %, 8-bit heaters)", asDrawn, defaults},
        {"as drawn, the guess (no measurement)", asDrawn, [](FastOptions& o) { o.through.measureNeighbourCrosstalk = false; }},
        {"as drawn, the ring before interpolated too", asDrawn, [](FastOptions& o) { o.through.interpolateNeighbour = true; }},
        {"as drawn, the guess, interpolated", asDrawn,
         [](FastOptions& o) {
             o.through.measureNeighbourCrosstalk = false;
             o.through.interpolateNeighbour = true;
         }},
        {"no second-neighbour crosstalk", nearestOnly, defaults},
        {"no crosstalk, the pass's guess 0.03", noCrosstalk, defaults},
        {"no crosstalk, guess 0", noCrosstalk, [](FastOptions& o) { o.through.neighbourCrosstalkGuess = 0; }},
        {"uniform 1 % crosstalk, guess 0.01", [](ChipSpec& s) { setNearestNeighbourCrosstalk(s, 0.01); },
         [](FastOptions& o) { o.through.neighbourCrosstalkGuess = 0.01; }},
        {"uniform 1 %, guess 0.01, 12-bit heaters",
         [](ChipSpec& s) {
             setNearestNeighbourCrosstalk(s, 0.01);
             s.dacBits = 12;
         },
         [](FastOptions& o) { o.through.neighbourCrosstalkGuess = 0.01; }},
        // which direction hurts: a heater on the ring before it (which the
        // pass compensates) or on the ring after it (not yet tuned)
        {"1 %, heater on the ring before only, guess 0.01", [](ChipSpec& s) { oneWayCrosstalk(s, 0.01, true); },
         [](FastOptions& o) { o.through.neighbourCrosstalkGuess = 0.01; }},
        {"1 %, heater on the ring after only, guess 0", [](ChipSpec& s) { oneWayCrosstalk(s, 0.01, false); },
         [](FastOptions& o) { o.through.neighbourCrosstalkGuess = 0; }},
        {"12-bit heaters", [](ChipSpec& s) { s.dacBits = 12; }, defaults},
        {"coarse sweep of 64", asDrawn, [](FastOptions& o) { o.through.coarseSamples = 64; }},
    };
    std::printf("%d random designs of %d-%d rings and their chips, study seed %llu\n", trials, ranges.minRings,
                ranges.maxRings, static_cast<unsigned long long>(seed));
    std::printf("%-48s %10s %14s %9s %13s %28s\n", "case", "pass found", "first aligned", "aligned", "median reads",
                "crosstalk |error| med / p90");
    const std::string filter = argc > 5 ? argv[5] : "";
    for (const Case& c : cases) {
        if (c.name.find(filter) == std::string::npos) continue;
        Outcome o = runCase(c, trials, seed, ranges);
        std::sort(o.reads.begin(), o.reads.end());
        std::printf("%-48s %9.1f%% %13.1f%% %8.1f%% %13ld", c.name.c_str(), 100.0 * o.passFound / trials,
                    100.0 * o.firstAligned / trials, 100.0 * o.aligned / trials, o.reads[o.reads.size() / 2]);
        if (!o.crosstalkError.empty()) {
            std::sort(o.crosstalkError.begin(), o.crosstalkError.end());
            const size_t n = o.crosstalkError.size();
            std::printf("   %.4f / %.4f (%zu of %d pairs)", o.crosstalkError[n / 2], o.crosstalkError[(9 * n) / 10], n,
                        o.pairs);
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
