// Why the `paper` method leaves some hardware chips unaligned: the same random
// paper5 chips (study seed, hardware mode) aligned with the paper's method
// under controlled changes, one at a time, each printed with its success rate
// (drop within 0.2 dB of the aligned filter's) and the drop shortfall after
// each stage (median, p90, max), so a reader sees which change matters:
//   as run        the defaults (8 cycles, 40 Nelder-Mead iterations)
//   crosstalk 0   the same chips without thermal crosstalk
//   crosstalk X   the same chips with nearest-neighbour crosstalk X
//   cycles C      C coordinate-descent cycles
//   iterations I  I Nelder-Mead iterations
//   step F        the Nelder-Mead initial step F of the range
// Run by hand:
//   build/tests/bench/bench_paper_method [trials=200] [seed=7] [threads=1]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "chip.hpp"
#include "study.hpp"

using namespace ringalign;

namespace {

struct Variant {
    std::string name;
    PaperOptions paper;
    std::optional<CrosstalkRange> crosstalk;
};

double at(std::vector<double> v, double fraction) {
    if (v.empty()) return 0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<size_t>(fraction * v.size()))];
}

// The trap the failures share: the ring furthest from resonance sits red of
// it by more than its own heater gives it, so only a whole period more (which
// heats its neighbours) brings it back; no single-ring sweep takes that.
void wrapTraps(const StudyOptions& o, const StudyResult& r) {
    int failed = 0, trapped = 0;
    for (int i = 0; i < r.trials; ++i) {
        const StudyTrial& t = r.perTrial[i];
        if (t.success || t.stages.empty()) continue;
        ++failed;
        const SimulatedChip chip(randomChip(trialSeed(o.seed, i), loadDesign(o.design)));
        const std::vector<double>& codes = t.stages.back().codesAtEnd;
        const std::vector<double> phases = chip.ringPhasesRad(o.targetNm, codes);
        int worst = 0;
        double worstRad = 0;
        for (int k = 0; k < chip.spec().ringCount(); ++k) {
            const double wrapped = std::remainder(phases[k], 2 * M_PI);
            if (std::fabs(wrapped) > std::fabs(worstRad)) worst = k, worstRad = wrapped;
        }
        const double own = 2 * M_PI * std::pow(chip.voltageForCode(codes[worst]) / chip.spec().v2piV[worst], 2);
        trapped += worstRad > 0 && own < worstRad;
    }
    std::printf("  of the %d not aligned, %d have their worst ring red of resonance by more than its own heater's "
                "phase (a whole period away)\n", failed, trapped);
}

}  // namespace

int main(int argc, char** argv) {
    const int trials = argc > 1 ? std::atoi(argv[1]) : 200;
    const std::uint64_t seed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 7;
    const int threads = argc > 3 ? std::atoi(argv[3]) : 1;
    if (trials < 1 || threads < 1) {
        std::fprintf(stderr, "usage: bench_paper_method [trials>=1] [seed] [threads>=1]\n");
        return 2;
    }
    const PaperOptions base;
    std::vector<Variant> variants{{"as run (8 cycles, 40 iterations)", base, std::nullopt},
                                  {"crosstalk 0", base, CrosstalkRange{0, 0}},
                                  {"crosstalk 0.1", base, CrosstalkRange{0.1, 0.1}}};
    for (int cycles : {2, 4, 16}) {
        PaperOptions p = base;
        p.coordinateDescentCycles = cycles;
        variants.push_back({"cycles " + std::to_string(cycles), p, std::nullopt});
    }
    for (int iterations : {0, 100, 400}) {
        PaperOptions p = base;
        p.nelderMeadIterations = iterations;
        variants.push_back({"iterations " + std::to_string(iterations), p, std::nullopt});
    }
    for (double step : {0.02, 0.3}) {
        PaperOptions p = base;
        p.nelderMeadInitialStepFraction = step;
        char name[64];
        std::snprintf(name, sizeof name, "step %.2f", step);
        variants.push_back({name, p, std::nullopt});
    }
    std::printf("paper method, hardware mode, paper5, %d chips (seed %llu); shortfall in dB: median / p90 / max\n",
                trials, static_cast<unsigned long long>(seed));
    for (const Variant& v : variants) {
        StudyOptions o;
        o.trials = trials;
        o.seed = seed;
        o.threads = threads;
        o.method = AlignmentMethod::Paper;
        o.mode = StudyMode::Hardware;
        o.paperOptionsGiven = true;
        o.paper = v.paper;
        o.crosstalk = v.crosstalk;
        const StudyResult r = runStudy(o);
        std::vector<double> shortfall;
        std::vector<long> reads;
        for (const StudyTrial& t : r.perTrial) {
            shortfall.push_back(t.dropShortfallDb);
            reads.push_back(t.reads);
        }
        std::sort(reads.begin(), reads.end());
        if (v.name.rfind("as run", 0) == 0) wrapTraps(o, r);
        std::printf("%-36s success %6.2f %%  shortfall %.2f / %.2f / %.2f  reads median %ld  (%.0f s)\n",
                    v.name.c_str(), 100.0 * r.successRate, at(shortfall, 0.5), at(shortfall, 0.9),
                    at(shortfall, 1.0), reads[reads.size() / 2], r.seconds);
    }
    return 0;
}
