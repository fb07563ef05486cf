// The `fast` method on random designs (random_design.hpp) of every order, in
// ideal mode: per order, the share of starts aligned within 0.02 rad and the
// reads (median, p95, median per ring against the goal of 25 N), then the
// stage log of the first failures, so a stall can be traced to its stage.
// Run by hand:
//   build/tests/bench/bench_fast_designs [designs per order=20] [starts per design=10] [seed=1] [all|flat|rippled]
//                                        [model|blind] [min rings=2] [max rings=12] [ideal|hardware]
// hardware: a random chip of each design (randomChip) per start, success within 0.2 dB of its aligned drop.
// model: the method is given the design (FastOptions::Model), as a study gives it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "alignment.hpp"
#include "chip_station.hpp"
#include "ideal_objective.hpp"
#include "random_design.hpp"
#include "study.hpp"

using namespace ringalign;

namespace {

struct Trial {
    AlignmentResult result;
    double error = 0;        // phase error (ideal) or drop shortfall in dB (hardware)
    double alignedDrop = 0;  // in the readings' units
};

Trial idealTrial(const FilterResponse& response, const std::vector<double>& start, const FastOptions& options) {
    IdealObjective objective(response, start);
    Trial t{alignFast(objective, options)};
    t.error = objective.phaseErrorRad();
    t.alignedDrop = objective.alignedDropPower();
    return t;
}

Trial chipTrial(const FilterDesign& design, const FastOptions& options, std::uint64_t seed) {
    ChipStation station(randomChip(seed, design), 1550.0, seed ^ 0x5EEDULL);
    Trial t{alignFast(station, options)};
    t.error = station.simulatedChip()->dropShortfallDb(1550.0, t.result.codes);
    t.alignedDrop = station.simulatedChip()->alignedDropReadingV();
    return t;
}

}  // namespace

int main(int argc, char** argv) {
    const int designs = argc > 1 ? std::atoi(argv[1]) : 20;
    const int starts = argc > 2 ? std::atoi(argv[2]) : 10;
    const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
    const std::string shape = argc > 4 ? argv[4] : "all";
    const bool withModel = argc > 5 && std::string(argv[5]) == "model";
    const int minRings = argc > 6 ? std::atoi(argv[6]) : 2, maxRings = argc > 7 ? std::atoi(argv[7]) : 12;
    const bool hardware = argc > 8 && std::string(argv[8]) == "hardware";
    if (designs < 1 || starts < 1 || minRings < 2 || maxRings > 16 || minRings > maxRings) {
        std::fprintf(stderr,
                     "usage: bench_fast_designs [designs>=1] [starts>=1] [seed] [all|flat|rippled] [model|blind] "
                     "[min rings] [max rings]\n");
        return 2;
    }
    int shown = 0;
    std::printf("rings  trials  success %%  reads median  p95  median/N\n");
    for (int n = minRings; n <= maxRings; ++n) {
        std::vector<long> reads;
        int aligned = 0;
        for (int k = 0, drawn = 0; k < designs; ++drawn) {
            RandomDesignRanges ranges;
            ranges.minRings = ranges.maxRings = n;
            const RandomDesign rd = randomDesign(trialSeed(seed + 1000 * n, drawn), ranges);
            if ((shape == "flat" && !rd.flat) || (shape == "rippled" && rd.flat)) continue;
            ++k;
            const FilterResponse response(rd.design);
            std::mt19937_64 rng(trialSeed(seed, 7919 * n + drawn));
            std::uniform_real_distribution<double> uniform(-M_PI, M_PI);
            for (int s = 0; s < starts; ++s) {
                std::vector<double> start(n);
                for (double& p : start) p = uniform(rng);
                FastOptions options;
                if (withModel) options.model.design = rd.design;
                options.model.onHardware = hardware && withModel;
                const Trial t = hardware ? chipTrial(rd.design, options, trialSeed(seed, 104729 * n + 31 * drawn + s))
                                         : idealTrial(response, start, options);
                const AlignmentResult& r = t.result;
                reads.push_back(r.reads);
                const double error = t.error;
                if (error <= (hardware ? 0.2 : 0.02)) {
                    ++aligned;
                    continue;
                }
                if (++shown > 12) continue;
                std::printf("  failed: %s (%s), start %d: reads %ld, %s %.3g\n", rd.design.name.c_str(),
                            rd.flat ? "flat" : "rippled", s, r.reads, hardware ? "shortfall dB" : "phase error rad",
                            error);
                std::printf("      band %.3g of the FSR %.3g nm, loss %.3g dB/cm, kappa", rd.spec.bandwidth3dbNm / rd.achieved.fsrNm,
                            rd.achieved.fsrNm, rd.design.lossDbPerCm);
                for (double k : rd.design.kappa) std::printf(" %.3g", k);
                std::printf("\n");
                for (const StageSummary& st : r.stages)
                    std::printf("      %-20s reads %5ld drop %.6g of %.6g\n", st.stage.c_str(), st.readsAtEnd,
                                st.readingAtEnd.drop, t.alignedDrop);
            }
        }
        std::sort(reads.begin(), reads.end());
        const double median = reads[reads.size() / 2];
        std::printf("%5d  %6zu  %8.2f  %12.0f  %4ld  %8.1f\n", n, reads.size(), 100.0 * aligned / reads.size(), median,
                    reads[std::min(reads.size() - 1, reads.size() * 95 / 100)], median / n);
        std::fflush(stdout);
    }
    return 0;
}
