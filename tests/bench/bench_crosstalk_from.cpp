// fast on chips whose rings heat their neighbours strongly, alone and started
// from the crosstalk measured on another die of the same layout (what
// `align --crosstalk-from` gives it): per design and crosstalk, the first
// die before the others that fast aligns is calibrated (measureCalibration,
// as `calibrate --session`; its seed and the median crosstalk onto the ring
// before are printed), then the other dies are aligned both ways, and a
// third from the layout's own crosstalk (`--crosstalk-guess` with it). Prints success
// (drop within 0.2 dB of the aligned filter's), median and p95 reads. Run by hand:
//   build/tests/bench/bench_crosstalk_from [dies=20] [first seed=301]
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "alignment.hpp"
#include "calibration.hpp"
#include "chip_station.hpp"
#include "random_design.hpp"
#include "../unit/calibration_test_support.hpp"

using namespace ringalign;
using namespace ringalign::test;

namespace {

struct Figures {
    int aligned = 0, tried = 0;
    std::vector<long> reads;
    void print() {
        std::sort(reads.begin(), reads.end());
        const auto at = [&](double q) { return reads.empty() ? 0L : reads[std::min(reads.size() - 1, size_t(q * reads.size()))]; };
        std::printf(" | %3d/%-3d %7ld %7ld", aligned, tried, at(0.5), at(0.95));
    }
};

}  // namespace

int main(int argc, char** argv) {
    const int dies = argc > 1 ? std::atoi(argv[1]) : 20;
    const std::uint64_t firstSeed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 301;
    struct Case { FilterDesign design; double nn; };
    std::vector<Case> cases;
    for (double nn : {0.1, 0.3, 0.5}) cases.push_back({loadDesign("paper5"), nn});
    cases.push_back({loadDesign("tworing"), 0.5});
    for (std::uint64_t s : {8ull, 9ull}) cases.push_back({randomDesign(s, 2, 6).design, 0.3});
    std::printf("%-12s %4s %5s %5s %8s | %-23s | %-23s | %-23s\n", "design", "N", "xt", "die", "measured",
                "fast alone: ok, median, p95", "from the measured", "from the layout's own");
    for (const Case& c : cases) {
        const FilterDesign& design = c.design;
        // the calibrated die: the first before the others that fast aligns
        // (calibrate says when it did not; the engineer takes another die)
        double measured = std::nan("");
        int calibratedDie = -1;
        for (int back = 1; back <= 10 && calibratedDie < 0; ++back) {
            const std::uint64_t seed = firstSeed - back;
            ChipStation die(crosstalkChip(seed, design, c.nn), design.lambda0Nm, seed * 3 + 1);
            FastOptions fast;
            fast.model.design = design;
            const AlignmentResult aligned = alignFast(die, fast);
            if (!die.alignedWithin(0.2)) continue;
            CalibrationOptions measure;
            measure.design = design;
            measure.fullScaleV = die.voltageForCode(die.codeMax());
            measure.fullScalePhaseGuessRad = aligned.fullScalePhaseRad;
            measured = measureCalibration(die, measure).medianCrosstalkOntoRingBefore();
            calibratedDie = static_cast<int>(seed);
        }
        FastOptions fast;
        fast.model.design = design;
        std::printf("%-12s %4d %5.2f %5d %8.3f", design.name.c_str(), design.ringCount(), c.nn, calibratedDie, measured);
        Figures figures[3];
        for (int k = 0; k < 3; ++k) {
            FastOptions o = fast;
            if (k == 1 && !(measured >= 0 && measured < 1)) {
                std::printf(" | %-23s", "-");
                continue;
            }
            if (k == 1) o.through.neighbourCrosstalkGuess = measured;
            if (k == 2) o.through.neighbourCrosstalkGuess = c.nn;  // the layout's own, as --crosstalk-guess
            for (int d = 0; d < dies; ++d) {
                const std::uint64_t seed = firstSeed + d;
                ChipStation station(crosstalkChip(seed, design, c.nn), design.lambda0Nm, seed * 3 + 1);
                const AlignmentResult r = alignFast(station, o);
                ++figures[k].tried;
                figures[k].aligned += station.alignedWithin(0.2);
                figures[k].reads.push_back(r.reads);
            }
            figures[k].print();
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    return 0;
}
