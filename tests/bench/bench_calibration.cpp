// measureCalibration against the truth on simulated chips: per design and
// crosstalk, over several seeds, the worst v2pi error (percent) and crosstalk
// entry error, with the uncertainties the calibration gave and how many
// entries lie beyond 3 sigma. Run by hand:
//   build/tests/bench/bench_calibration [seeds=4] [first seed=101] [start: fast|truth|retarget]
// truth: the heaters start exactly aligned (from the chip's own numbers), so
// the figures are the calibration's alone (a chip no heater setting within
// its limits aligns is skipped); fast: aligned by `fast` first.
// Then re-targeting (core/retarget.hpp) on random chips and designs: aligned
// by fast, moved by a third of the FSR with fast's calibration: success
// (drop within 0.2 dB of the aligned filter's), reads (median and worst) and
// the passband centre's distance from the new target (median, of the runs
// that aligned), without and with the common-mode centring; and at strong
// crosstalk, with fast's calibration against the measured one. `retarget`
// runs only these parts.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Dense>

#include "alignment.hpp"
#include "calibration.hpp"
#include "chip_station.hpp"
#include "metrics.hpp"
#include "random_design.hpp"
#include "retarget.hpp"
#include "../unit/calibration_test_support.hpp"

using namespace ringalign;
using namespace ringalign::test;

namespace {

// A chip aligned by fast at the design's centre and the re-targeting that
// moves it by a third of the FSR (calibration left to the caller); nothing
// when fast did not align it.
struct Move {
    AlignmentResult aligned;
    RetargetOptions retarget;
};
std::optional<Move> alignForMove(ChipStation& station, const FilterDesign& design) {
    FastOptions fast;
    fast.model.design = design;
    Move m;
    m.aligned = alignFast(station, fast);
    if (!station.alignedWithin(0.2) || m.aligned.fullScalePhaseRad.empty()) return std::nullopt;
    m.retarget.startCodes = m.aligned.codes;
    m.retarget.fullScaleV = station.voltageForCode(station.codeMax());
    m.retarget.fromTargetNm = design.lambda0Nm;
    m.retarget.toTargetNm = design.lambda0Nm + design.fsrEstimateNm() / 3;
    m.retarget.design = design;
    return m;
}

// The chip put back where fast aligned it, then re-targeted.
AlignmentResult runMove(ChipStation& station, const Move& m) {
    station.setWavelengthNm(m.retarget.fromTargetNm);
    station.setCodes(m.aligned.codes);
    station.setWavelengthNm(m.retarget.toTargetNm);
    return retarget(station, m.retarget);
}

// Chips with strong nearest-neighbour crosstalk, aligned by fast, then moved
// by a third of the FSR (with the centring) from fast's calibration (no
// crosstalk) and from the one measured (measureCalibration, as `calibrate
// --session` keeps it for `align --start-session`): aligned and median reads.
void retargetAtStrongCrosstalk(int seeds, std::uint64_t firstSeed) {
    std::printf("\nre-targeting by FSR/3 at strong crosstalk: with fast's calibration | with the measured one "
                "(aligned, median and worst reads)\n%-14s %4s %5s | %8s %7s %7s | %8s %7s %7s\n",
                "design", "N", "xt", "aligned", "median", "max", "aligned", "median", "max");
    struct Case { FilterDesign design; double nn; };
    std::vector<Case> cases;
    for (double nn : {0.1, 0.2, 0.3}) cases.push_back({loadDesign("paper5"), nn});
    cases.push_back({loadDesign("tworing"), 0.5});
    for (std::uint64_t s : {8ull, 9ull}) cases.push_back({randomDesign(s, 2, 6).design, 0.2});
    for (const Case& c : cases) {
        const FilterDesign& design = c.design;
        int tried = 0, ok[2] = {0, 0};
        std::vector<long> stepReads[2];
        for (int s = 0; s < seeds; ++s) {
            const std::uint64_t seed = firstSeed + s;
            ChipStation station(crosstalkChip(seed, design, c.nn), design.lambda0Nm, seed * 3 + 1);
            std::optional<Move> move = alignForMove(station, design);
            if (!move) continue;  // nothing to move
            ++tried;
            CalibrationOptions measure;
            measure.design = design;
            measure.fullScaleV = move->retarget.fullScaleV;
            measure.fullScalePhaseGuessRad = move->aligned.fullScalePhaseRad;
            const Calibration calibrations[2] = {
                Calibration::fromFullScalePhase(move->aligned.fullScalePhaseRad, measure.fullScaleV),
                measureCalibration(station, measure)};
            for (int k = 0; k < 2; ++k) {
                move->retarget.calibration = calibrations[k];
                stepReads[k].push_back(runMove(station, *move).reads);
                if (station.alignedWithin(0.2)) ++ok[k];
            }
        }
        std::printf("%-14s %4d %5.2f", design.name.c_str(), design.ringCount(), c.nn);
        for (int k = 0; k < 2; ++k) {
            std::vector<long>& v = stepReads[k];
            std::sort(v.begin(), v.end());
            std::printf(" | %4d/%-3d %7ld %7ld", ok[k], tried, v.empty() ? 0 : v[v.size() / 2], v.empty() ? 0 : v.back());
        }
        std::printf("\n");
        std::fflush(stdout);
    }
}

}  // namespace

int main(int argc, char** argv) {
    const int seeds = argc > 1 ? std::atoi(argv[1]) : 4;
    const std::uint64_t firstSeed = argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 101;
    const std::string startMode = argc > 3 ? argv[3] : "fast";
    struct Case { std::string label; FilterDesign design; double nn; };
    std::vector<Case> cases;
    for (double nn : {-1.0, 0.0, 0.2, 0.5}) cases.push_back({"paper5", loadDesign("paper5"), nn});
    cases.push_back({"tworing", loadDesign("tworing"), 0.3});
    for (std::uint64_t s : {7ull, 8ull}) {
        const RandomDesign d = randomDesign(s, 2, 6);
        cases.push_back({d.design.name, d.design, -1.0});
        cases.push_back({d.design.name, d.design, 0.3});
    }
    std::printf("%-12s %5s %4s | %9s %9s | %9s %9s | %6s %6s | %s\n", "design", "xt", "N", "v2pi err%", "max 1s %",
                "xt err", "max 1s", ">3s", "reads", "aligned");
    if (startMode == "retarget") cases.clear();
    for (const Case& c : cases) {
        double worstV = 0, worstX = 0, sigV = 0, sigX = 0;
        int beyond = 0, entries = 0, alignedCount = 0, measured = 0;
        long reads = 0;
        int n = c.design.ringCount();
        for (int s = 0; s < seeds; ++s) {
            const std::uint64_t seed = firstSeed + s;
            const ChipSpec chip = crosstalkChip(seed, c.design, c.nn);
            const double lambda = c.design.lambda0Nm;
            ChipStation station(chip, lambda, seed * 7 + 1);
            CalibrationOptions o;
            o.design = c.design;
            o.fullScaleV = station.voltageForCode(station.codeMax());
            if (startMode == "truth") {
                const std::vector<double> aligned = trulyAlignedCodes(chip, lambda);
                if (aligned.empty()) continue;  // out of the heaters' reach
                station.setCodes(aligned);
            } else {
                FastOptions fast;
                fast.model.design = c.design;
                const AlignmentResult r = alignFast(station, fast);
                o.fullScalePhaseGuessRad = r.fullScalePhaseRad;  // as `ringalign calibrate` does
            }
            if (station.alignedWithin(0.5)) ++alignedCount;
            ++measured;
            const long before = station.readCount();
            const Calibration cal = measureCalibration(station, o);
            reads = std::max(reads, station.readCount() - before);
            for (int i = 0; i < n; ++i) {
                const double e = std::fabs(cal.v2piV[i] / chip.v2piV[i] - 1) * 100;
                worstV = std::max(worstV, e);
                sigV = std::max(sigV, cal.v2piUncertaintyV[i] / chip.v2piV[i] * 100);
                ++entries;
                if (std::fabs(cal.v2piV[i] - chip.v2piV[i]) > 3 * cal.v2piUncertaintyV[i]) ++beyond;
                for (int j = 0; j < n; ++j) {
                    if (i == j) continue;
                    const double ex = std::fabs(cal.crosstalk(i, j) - chip.crosstalk(i, j));
                    worstX = std::max(worstX, ex);
                    sigX = std::max(sigX, cal.crosstalkUncertainty(i, j));
                    ++entries;
                    if (ex > 3 * cal.crosstalkUncertainty(i, j)) ++beyond;
                }
            }
        }
        std::printf("%-12s %5.2f %4d | %9.2f %9.2f | %9.4f %9.4f | %3d/%-3d %5ld | %d/%d\n", c.label.c_str(), c.nn, n,
                    worstV, sigV, worstX, sigX, beyond, entries, reads, alignedCount, measured);
        std::fflush(stdout);
    }
    std::printf("\nre-targeting by FSR/3 with fast's calibration: aligned, median and worst reads, median centre error;\n"
                "without the common-mode centring | with it (the default)\n%-14s %4s | %8s %7s %7s %8s | %8s %7s %7s %8s "
                "%8s\n",
                "design", "N", "aligned", "median", "max", "centre", "aligned", "median", "max", "centre", "max / N");
    std::vector<FilterDesign> designs = {loadDesign("paper5"), loadDesign("tworing")};
    for (std::uint64_t s : {7ull, 8ull, 9ull}) designs.push_back(randomDesign(s, 2, 6).design);
    for (std::uint64_t s : {10ull, 11ull, 12ull}) designs.push_back(randomDesign(s, 7, 12).design);
    for (const FilterDesign& design : designs) {
        int tried = 0;
        int ok[2] = {0, 0};
        std::vector<long> stepReads[2];
        std::vector<double> centreErrorPm[2];
        for (int s = 0; s < seeds; ++s) {
            const std::uint64_t seed = firstSeed + s;
            ChipStation station(randomChip(seed, design), design.lambda0Nm, seed * 3 + 1);
            std::optional<Move> move = alignForMove(station, design);
            if (!move) continue;  // nothing to move
            ++tried;
            RetargetOptions& r = move->retarget;
            const double to = r.toTargetNm;
            r.calibration = Calibration::fromFullScalePhase(move->aligned.fullScalePhaseRad, r.fullScaleV);
            for (int centred = 0; centred < 2; ++centred) {
                r.centreRounds = centred ? RetargetOptions{}.centreRounds : 0;
                stepReads[centred].push_back(runMove(station, *move).reads);
                if (!station.alignedWithin(0.2)) continue;
                ++ok[centred];
                const double halfFsr = design.fsrEstimateNm() / 2;
                const PassbandMetrics m = measurePassband(station.measureSpectrum(to - halfFsr, to + halfFsr, 4001), to);
                centreErrorPm[centred].push_back(std::fabs(m.centerNm - to) * 1e3);
            }
        }
        std::printf("%-14s %4d", design.name.c_str(), design.ringCount());
        for (int centred = 0; centred < 2; ++centred) {
            std::vector<long>& v = stepReads[centred];
            std::sort(v.begin(), v.end());
            const long median = v.empty() ? 0 : v[v.size() / 2], worst = v.empty() ? 0 : v.back();
            std::vector<double>& e = centreErrorPm[centred];
            std::sort(e.begin(), e.end());
            const double centre = e.empty() ? std::nan("") : e[e.size() / 2];
            std::printf(" | %4d/%-3d %7ld %7ld %5.1f pm", ok[centred], tried, median, worst, centre);
            if (centred) std::printf(" %8.1f", static_cast<double>(worst) / design.ringCount());
        }
        std::printf("\n");
        std::fflush(stdout);
    }
    retargetAtStrongCrosstalk(seeds, firstSeed);
    return 0;
}
