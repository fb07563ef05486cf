#pragma once
// What the fast-method tests share: random starting phases, and one stage of
// FastRun run on its own around an objective.
#include <cmath>
#include <random>
#include <vector>

#include "alignment.hpp"
#include "fast_run.hpp"
#include "run_scaffold.hpp"

namespace ringalign::test {

inline std::vector<double> randomPhases(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    std::vector<double> p(n);
    for (double& x : p) x = u(rng);
    return p;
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
