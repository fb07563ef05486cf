// The hold against drift on simulated chips (simulated time, reads paced at
// 300 us, at most 1,000 reads per second): the fraction of the time the true
// drop stays within 0.2 / 0.5 dB of the perfectly aligned filter's, relocks,
// reads per second, and the reads a 1 K step takes to recover. Goals: ramp
// 1 K/s 30 s >= 99 % within 0.5 dB and >= 95 % within 0.2 dB; sine +-5 K,
// 10 s period, 60 s >= 99 % within 0.2 dB; a 1 K step back within 10 N reads.
//   bench_hold                  demo dies A-D and random chips (seeds 101-104)
//   bench_hold trace DRIFT SECONDS [die|seed|seed@design] [bound] [noise=N]   one hold, a line every 100 reads, then its
//       relocks, the locked time beyond 0.2 dB by what the reads probed; with bound, the best codes near the
//       lock's (slow); noise=N another detector noise stream (the bench's is 7)
//   bench_hold designs          ramp 1 K/s and sine on chips (seeds 21-23) of seven designs `ringalign design`
//       makes (maximally flat and Chebyshev, 3-6 rings), and the mean within 0.2 dB
#include <cmath>
#include <map>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "chip_station.hpp"
#include "filter_synthesis.hpp"
#include "hold_run.hpp"

using namespace ringalign;

namespace {

struct Chip {
    std::string name;
    ChipSpec spec;
    double targetNm;
};

std::vector<Chip> chips() {
    std::vector<Chip> out;
    const double targets[] = {1547.6, 1548.8, 1550.6, 1552.0};  // the paper's Table I targets per die
    const char* dies[] = {"A", "B", "C", "D"};
    for (int k = 0; k < 4; ++k) out.push_back({std::string("die ") + dies[k], demoDie(dies[k]), targets[k]});
    const FilterDesign paper5 = loadDesign("paper5");
    for (std::uint64_t seed : {101, 102, 103, 104})
        out.push_back({"seed " + std::to_string(seed), randomChip(seed, paper5), 1550.0});
    return out;
}

struct Outcome {
    HoldRun run;
    long stepRecoveryReads = -1;  // reads from the step until the drop is back within 0.2 dB
    std::map<std::string, long> readsBeyond02Db;  // trace: by stage
    // trace: the locked time beyond 0.2 dB, in reads (by stage and by what the
    // read moved from the lock point: "lock", "ring K", "pair", "common") and between reads
    std::map<std::string, double> secondsBeyond02Db;
    // trace with the grid bound: samples of the locked idle time (every 10 ms) where
    // even the best codes within +-2 of each lock code fall short by more than 0.2 dB
    long boundSamples = 0, boundBeyond02Db = 0;
    // ... and where the lock's codes were beyond 0.2 dB though those were not, and one code on one ring would do
    long boundLockMissed = 0, boundOneCodeAway = 0;
};

// The least shortfall (dB) of any codes within +-reach of `codes` on every ring, at the chip's state now.
double bestGridShortfallDb(const SimulatedChip& chip, double wavelengthNm, const std::vector<double>& codes,
                           int reach) {
    const int n = static_cast<int>(codes.size()), side = 2 * reach + 1;
    long combos = 1;
    for (int i = 0; i < n; ++i) combos *= side;
    double best = 1e9;
    std::vector<double> c(n);
    for (long k = 0; k < combos; ++k) {
        long r = k;
        for (int i = 0; i < n; ++i, r /= side) c[i] = chip.clampCode(i, codes[i] + static_cast<double>(r % side - reach));
        best = std::min(best, chip.dropShortfallDb(wavelengthNm, c));
    }
    return best;
}

// Whether one code up or down on one ring brings the shortfall within limitDb.
bool oneCodeFixes(const SimulatedChip& chip, double wavelengthNm, const std::vector<double>& codes, double limitDb) {
    for (size_t i = 0; i < codes.size(); ++i)
        for (double d : {-1.0, 1.0}) {
            std::vector<double> c = codes;
            c[i] = chip.clampCode(static_cast<int>(i), c[i] + d);
            if (chip.dropShortfallDb(wavelengthNm, c) <= limitDb) return true;
        }
    return false;
}

// What a read moved away from the lock point (the codes the heaters sat on before it).
std::string probeKind(const std::vector<double>& lock, const std::vector<double>& codes) {
    std::vector<int> moved;
    for (size_t i = 0; i < codes.size() && i < lock.size(); ++i)
        if (codes[i] != lock[i]) moved.push_back(static_cast<int>(i));
    if (moved.empty()) return "lock";
    if (moved.size() == 1) return "ring " + std::to_string(moved[0] + 1);
    if (moved.size() == 2 && moved[1] == moved[0] + 1) return "pair";
    return moved.size() == codes.size() ? "common" : "other";
}

Outcome holdOnce(const Chip& chip, const std::string& drift, double seconds, bool trace = false,
                 double stepAtS = -1, bool bound = false, std::uint64_t noiseSeed = 7) {
    ChipStation station(chip.spec, chip.targetNm, noiseSeed);
    station.setDrift(parseDriftProfile(drift), 11);
    HoldRunOptions o;
    o.targetNm = chip.targetNm;
    o.seconds = seconds;
    o.alignment.fast.model.design = chip.spec.design;  // as `ringalign hold --sim` knows it
    Outcome out;
    long reads = 0, readsAtStep = -1;
    // trace: each step of simulated time is held until the next; a read claims the last one
    struct Step {
        double seconds = 0, shortfallDb = 0;
        std::vector<double> codes;
    } pending;
    bool hooked = false;
    std::vector<double> lock;
    std::string lastStage, lastKind;
    auto settle = [&](const std::string& what) {
        const bool locked = lastStage == "hold" || lastStage == "relock";
        if (locked && pending.seconds > 0 && pending.shortfallDb > 0.2) out.secondsBeyond02Db[what] += pending.seconds;
        pending.seconds = 0;
    };
    o.progress = [&](const std::string& stage, const std::vector<double>& codes, const Reading& r, double t) {
        ++reads;
        if (trace && !hooked) {  // after runHold's own scoring observer, chained to it
            hooked = true;
            auto scoring = station.timeObserver();
            station.setTimeObserver([&, scoring](double dt) {
                if (scoring) scoring(dt);
                const bool locked = lastStage == "hold" || lastStage == "relock";
                if (pending.seconds > 0) {  // a step no read claimed: the heaters idled on the lock point
                    lock = pending.codes;
                    // sampled every 10 ms of idling (the chip now is one step on: at most a read's drift)
                    if (bound && locked && std::floor(station.timeS() / 0.01) != std::floor((station.timeS() - dt) / 0.01)) {
                        const SimulatedChip& sc = *station.simulatedChip();
                        const double nm = station.emittedWavelengthNm();
                        ++out.boundSamples;
                        if (bestGridShortfallDb(sc, nm, lock, 2) > 0.2)
                            ++out.boundBeyond02Db;
                        else if (sc.dropShortfallDb(nm, lock) > 0.2) {
                            ++out.boundLockMissed;
                            if (oneCodeFixes(sc, nm, lock, 0.2)) ++out.boundOneCodeAway;
                        }
                    }
                }
                settle("between reads after " + lastKind);
                pending = {dt, station.dropShortfallDb(), station.codes()};
            });
        } else if (trace && (stage == "hold" || stage == "relock")) {
            lastKind = probeKind(lock, codes);
            settle(stage + " " + lastKind);
        }
        lastStage = stage;
        const double shortfall = station.dropShortfallDb();
        if (stepAtS >= 0 && readsAtStep < 0 && station.timeS() >= stepAtS) readsAtStep = reads;
        if (readsAtStep >= 0 && out.stepRecoveryReads < 0 && shortfall <= 0.2) out.stepRecoveryReads = reads - readsAtStep;
        if (trace && shortfall > 0.2) ++out.readsBeyond02Db[stage];
        if (trace && reads % 100 == 0) {
            std::printf("%8.3f s  T %+7.3f K  shortfall %7.3f dB  drop %.4f  %-16s codes", t,
                        station.temperatureChangeK(), shortfall, r.drop, stage.c_str());
            for (double c : codes) std::printf(" %3.0f", c);
            std::printf("\n");
        }
    };
    out.run = runHold(station, o);
    return out;
}

void printRow(const Chip& chip, const char* what, const Outcome& o) {
    const HoldRun& r = o.run;
    std::printf("%-9s %-14s %6.1f s %7.0f /s %3zu relocks  0.2 dB %7.3f %%  0.5 dB %7.3f %%  worst %6.2f dB  T %+6.1f K",
                chip.name.c_str(), what, r.hold.seconds, r.hold.lockReads / std::max(r.hold.seconds, 1e-9),
                r.hold.relocks.size(), 100 * r.fractionWithin02Db, 100 * r.fractionWithin05Db, r.worstShortfallDb,
                r.temperatureChangeK);
    if (o.stepRecoveryReads >= 0 || std::string(what).rfind("step", 0) == 0)
        std::printf("  step back in %ld reads", o.stepRecoveryReads);
    std::printf("%s\n", r.held() ? "" : "  LOST");
}

}  // namespace

int main(int argc, char** argv) {
    if (argc > 1 && std::string(argv[1]) == "designs") {
        struct Spec {
            int rings;
            ResponseShape shape;
            double bandwidthNm, fsrNm;
        };
        const Spec specs[] = {{3, ResponseShape::Butterworth, 0.4, 8},  {4, ResponseShape::Butterworth, 0.4, 8},
                              {5, ResponseShape::Butterworth, 0.4, 8},  {6, ResponseShape::Butterworth, 0.5, 10},
                              {3, ResponseShape::Chebyshev, 0.4, 8},    {4, ResponseShape::Chebyshev, 0.3, 6},
                              {5, ResponseShape::Chebyshev, 0.4, 8}};
        double sum = 0;
        int count = 0;
        for (const Spec& spec : specs) {
            DesignSpec d;
            d.rings = spec.rings;
            d.response = spec.shape;
            d.rippleDb = 0.1;
            d.bandwidth3dbNm = spec.bandwidthNm;
            d.fsrNm = spec.fsrNm;
            const FilterDesign design = synthesizeDesign(d).design;
            for (std::uint64_t seed : {21, 22, 23}) {
                const Chip chip{std::to_string(spec.rings) + (spec.shape == ResponseShape::Butterworth ? " bw " : " ch ") +
                                    std::to_string(seed),
                                randomChip(seed, design), 1550.0};
                for (const char* drift : {"ramp:1", "sine:5:10"}) {
                    const Outcome o = holdOnce(chip, drift, std::string(drift) == "ramp:1" ? 30 : 60);
                    printRow(chip, drift, o);
                    sum += o.run.fractionWithin02Db;
                    ++count;
                }
            }
        }
        std::printf("mean within 0.2 dB over %d holds: %.2f %%\n", count, 100 * sum / count);
        return 0;
    }
    if (argc > 1 && std::string(argv[1]) == "trace") {
        const std::string drift = argc > 2 ? argv[2] : "ramp:1";
        const double seconds = argc > 3 ? std::atof(argv[3]) : 10;
        const std::string which = argc > 4 ? argv[4] : "C";
        Chip chip{which, {}, 1550.6};
        if (which.size() == 1) {
            for (const Chip& c : chips())
                if (c.name == "die " + which) chip = c;  // its target as in the table
        } else {  // SEED, or SEED@DESIGN (a design's name or file; paper5 by default)
            const size_t at = which.find('@');
            const std::string design = at == std::string::npos ? "paper5" : which.substr(at + 1);
            chip = {which, randomChip(std::strtoull(which.c_str(), nullptr, 10), loadDesign(design)), 1550.0};
        }
        bool bound = false;
        std::uint64_t noiseSeed = 7;  // the detector noise's stream (the full bench's)
        for (int k = 5; k < argc; ++k) {
            const std::string a = argv[k];
            if (a == "bound")
                bound = true;
            else if (a.rfind("noise=", 0) == 0)
                noiseSeed = std::strtoull(a.c_str() + 6, nullptr, 10);
        }
        // a step profile: the reads it takes to come back, counted from the step's time (default 1 s)
        double stepAtS = -1;
        if (drift.rfind("step:", 0) == 0) {
            const size_t colon = drift.find(':', 5);
            stepAtS = colon == std::string::npos ? 1.0 : std::atof(drift.c_str() + colon + 1);
        }
        const Outcome o = holdOnce(chip, drift, seconds, true, stepAtS, bound, noiseSeed);
        for (const RelockEvent& e : o.run.hold.relocks)
            std::printf("relock ring %d at %.3f s %s, %ld reads\n", e.ring + 1, e.timeS, e.upward ? "up" : "down",
                        e.reads);
        std::printf("reads beyond 0.2 dB:");
        for (const auto& [stage, count] : o.readsBeyond02Db) std::printf(" %s %ld", stage.c_str(), count);
        std::printf("\n");
        std::printf("locked time beyond 0.2 dB (ms):");
        for (const auto& [what, seconds] : o.secondsBeyond02Db)
            if (seconds >= 0.5e-3) std::printf("  %s %.0f", what.c_str(), 1e3 * seconds);
        std::printf("\n");
        if (bound)
            std::printf("grid bound: %.2f %% of %ld samples (idling, every 10 ms) beyond 0.2 dB at the best codes within +-2 of the "
                        "lock's; the lock beyond 0.2 dB though they were not: %.2f %%, of which one code on one ring "
                        "from within: %.2f %%\n",
                        100.0 * o.boundBeyond02Db / std::max(o.boundSamples, 1L), o.boundSamples,
                        100.0 * o.boundLockMissed / std::max(o.boundSamples, 1L),
                        100.0 * o.boundOneCodeAway / std::max(o.boundSamples, 1L));
        printRow(chip, drift.c_str(), o);
        return 0;
    }
    std::printf("hold on simulated chips, 300 us reads, at most 1000 reads/s\n");
    for (const Chip& chip : chips()) {
        printRow(chip, "ramp:1 30 s", holdOnce(chip, "ramp:1", 30));
        printRow(chip, "sine:5:10 60 s", holdOnce(chip, "sine:5:10", 60));
        printRow(chip, "ramp:3 30 s", holdOnce(chip, "ramp:3", 30));
        printRow(chip, "step:1 at 2 s", holdOnce(chip, "step:1:2", 4, false, 2.0));
    }
    return 0;
}
