#pragma once
// What the fast-method tests share: random starting phases, one stage of
// FastRun run on its own around an objective, and a random-design study of
// `fast` whose single trials a test picks.
#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

#include "alignment.hpp"
#include "fast_run.hpp"
#include "run_scaffold.hpp"
#include "study.hpp"

namespace ringalign::test {

inline std::vector<double> randomPhases(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    std::vector<double> p(n);
    for (double& x : p) x = u(rng);
    return p;
}

inline StudyOptions fastRandomDesignStudy(StudyMode mode, int minRings, int maxRings, std::uint64_t seed) {
    StudyOptions options;
    options.method = AlignmentMethod::Fast;
    options.mode = mode;
    options.randomDesigns = true;
    options.designRanges.minRings = minRings;
    options.designRanges.maxRings = maxRings;
    options.seed = seed;
    return options;
}

struct StageBench {
    FastOptions options;  // a copy: FastRun keeps a reference, and callers pass temporaries
    AlignmentResult result;
    RunScaffold scaffold;
    fast_detail::FastRun run;
    StageBench(Objective& objective, const FastOptions& givenOptions)
        : options(givenOptions), scaffold(objective, result), run(objective, options, result, scaffold) {}
};

}  // namespace ringalign::test
