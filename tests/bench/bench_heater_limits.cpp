// Why an alignment fails under a heater voltage limit (core/heater_limits.hpp),
// against the chip's truth: random chips of a design aligned by fast at a
// target under a limit; of the runs that failed, how many name a ring, how
// many of the named rings truly cannot reach resonance within the limit (the
// others held where the run left them), how many failures had such a ring
// and named none, and how far the FSR fraction named lies from the truth.
// Run by hand:
//   build/tests/bench/bench_heater_limits [seeds=30] [design=paper5] [target nm=1550.6]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"

using namespace ringalign;

namespace {

// Whether ring i can reach resonance within the limit, the others held at `codes`.
bool reachable(const SimulatedChip& chip, double targetNm, std::vector<double> codes, int i) {
    for (int c = 0; c <= chip.codeLimit(); ++c) {
        codes[i] = c;
        if (std::fabs(std::remainder(chip.ringPhasesRad(targetNm, codes)[i], 2 * M_PI)) < 0.05) return true;
    }
    return false;
}

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 30;
    const FilterDesign design = loadDesign(argc > 2 ? argv[2] : "paper5");
    const double targetNm = argc > 3 ? std::atof(argv[3]) : 1550.6;
    std::printf("%s, target %.3f nm, seeds 1..%d, fast\n", design.name.c_str(), targetNm, seeds);
    std::printf("%7s | %7s %6s %9s | %5s %10s | %12s | %s\n", "limit V", "aligned", "failed", "w/ reason", "named",
                "truly out", "out, unnamed", "|fraction - truth| median, max");
    for (double limitV : {2.0, 2.4, 2.7}) {
        int aligned = 0, failed = 0, withReason = 0, named = 0, trulyOut = 0, missed = 0;
        std::vector<double> fractionError;
        for (int s = 1; s <= seeds; ++s) {
            const ChipSpec spec = randomChip(static_cast<std::uint64_t>(s), design);
            ChipStation station(spec, targetNm, 1);
            station.setVoltageLimitV(limitV);
            AlignmentRunOptions o;
            o.targetNm = targetNm;
            o.alignment.method = AlignmentMethod::Fast;
            o.spectrumBefore = o.spectrumAfter = false;
            const AlignmentRun run = runAlignment(station, o);
            if (run.success) {
                ++aligned;
                continue;
            }
            ++failed;
            withReason += !run.limits.empty();
            const SimulatedChip& chip = *station.simulatedChip();
            std::vector<bool> isNamed(spec.ringCount(), false);
            for (const HeaterLimit& l : run.limits) {
                isNamed[l.ring] = true;
                ++named;
                trulyOut += !reachable(chip, targetNm, run.result.codes, l.ring);
                fractionError.push_back(std::fabs(l.fsrFractionLeft - std::pow(limitV / spec.v2piV[l.ring], 2)));
            }
            bool unnamedOut = false;
            for (int i = 0; i < spec.ringCount(); ++i)
                if (!isNamed[i] && !reachable(chip, targetNm, run.result.codes, i)) unnamedOut = true;
            missed += unnamedOut && run.limits.empty();
        }
        std::sort(fractionError.begin(), fractionError.end());
        const double median = fractionError.empty() ? NAN : fractionError[fractionError.size() / 2];
        const double worst = fractionError.empty() ? NAN : fractionError.back();
        std::printf("%7.2f | %7d %6d %9d | %5d %10d | %12d | %.2f, %.2f\n", limitV, aligned, failed, withReason, named,
                    trulyOut, missed, median, worst);
    }
    return 0;
}
