// The `fast` method on random designs (random_design.hpp) of every order, in
// ideal mode: per order, the share of starts aligned within 0.02 rad and the
// reads (median, p95, median per ring against the goal of 25 N), then the
// stage log of the first failures, so a stall can be traced to its stage.
// Run by hand:
//   build/tests/bench/bench_fast_designs [designs per order=20] [starts per design=10] [seed=1] [all|flat|rippled]
//                                        [model|blind] [min rings=2] [max rings=12]
// model: the method is given the design (FastOptions::Model), as a study gives it.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <random>
#include <string>
#include <vector>

#include "alignment.hpp"
#include "ideal_objective.hpp"
#include "random_design.hpp"
#include "study.hpp"

using namespace ringalign;

int main(int argc, char** argv) {
    const int designs = argc > 1 ? std::atoi(argv[1]) : 20;
    const int starts = argc > 2 ? std::atoi(argv[2]) : 10;
    const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
    const std::string shape = argc > 4 ? argv[4] : "all";
    const bool withModel = argc > 5 && std::string(argv[5]) == "model";
    const int minRings = argc > 6 ? std::atoi(argv[6]) : 2, maxRings = argc > 7 ? std::atoi(argv[7]) : 12;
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
                IdealObjective objective(response, start);
                FastOptions options;
                if (withModel) options.model.design = rd.design;
                const AlignmentResult r = alignFast(objective, options);
                reads.push_back(r.reads);
                const double error = objective.phaseErrorRad();
                if (error <= 0.02) {
                    ++aligned;
                    continue;
                }
                if (++shown > 12) continue;
                std::printf("  failed: %s (%s), start %d: reads %ld, phase error %.3g rad\n", rd.design.name.c_str(),
                            rd.flat ? "flat" : "rippled", s, r.reads, error);
                for (const StageSummary& st : r.stages)
                    std::printf("      %-20s reads %5ld drop %.6g of %.6g\n", st.stage.c_str(), st.readsAtEnd,
                                st.readingAtEnd.drop, objective.alignedDropPower());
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
