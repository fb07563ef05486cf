// The hold: keeps a simulated chip aligned through drift, relocks rings at
// both ends of their heater range, never drives a heater past its limit, stops on abort.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "chip.hpp"
#include "chip_station.hpp"
#include "drift.hpp"
#include "error.hpp"
#include "filter_design.hpp"
#include "hold_loop.hpp"
#include "hold_run.hpp"

using namespace ringalign;

namespace {

struct Held {
    HoldRun run;
    double highestCode = 0;
    long reads = 0;
};

Held holdDie(const std::string& die, const std::string& drift, double seconds, double voltageLimitV = -1,
             long abortAfterReads = -1) {
    ChipStation station(demoDie(die), 1550.6, 3);
    if (voltageLimitV >= 0) station.setVoltageLimitV(voltageLimitV);
    station.setDrift(parseDriftProfile(drift), 5);
    HoldRunOptions o;
    o.targetNm = 1550.6;
    o.seconds = seconds;
    Held h;
    o.progress = [&](const std::string&, const std::vector<double>& codes, const Reading&, double) {
        for (double c : codes) h.highestCode = std::max(h.highestCode, c);
        if (++h.reads == abortAfterReads) station.requestAbort();
    };
    h.run = runHold(station, o);
    return h;
}

// A die at its Table I target through a drift, as `ringalign hold --sim`
// runs it (the alignment and the lock given the die's design); `adjust` sets
// further options with the station at hand.
HoldRun holdAtTarget(const std::string& die, double targetNm, const std::string& drift, double seconds,
                     const std::function<void(HoldRunOptions&, ChipStation&)>& adjust = {}) {
    ChipStation station(demoDie(die), targetNm, 7);
    station.setDrift(parseDriftProfile(drift), 11);
    HoldRunOptions o;
    o.targetNm = targetNm;
    o.seconds = seconds;
    o.alignment.fast.model.design = station.simulatedChip()->spec().design;
    if (adjust) adjust(o, station);
    return runHold(station, o);
}

}  // namespace

TEST(Hold, KeepsAStillChipAligned) {
    const Held h = holdDie("C", "none", 2.0);
    EXPECT_TRUE(h.run.held());
    EXPECT_EQ(h.run.hold.relocks.size(), 0u);
    EXPECT_GE(h.run.fractionWithin02Db, 0.99);
    EXPECT_NEAR(h.run.hold.seconds, 2.0, 0.05);
    EXPECT_LE(h.run.hold.lockReads / h.run.hold.seconds, 1000.0 * 1.001) << "the read budget";
}

TEST(Hold, RelocksAtTheLowEndWhenTheChipWarms) {
    // warming adds phase: the heaters back off until one reaches 0 and jumps a period up
    const Held h = holdDie("C", "ramp:2", 8.0);
    ASSERT_GE(h.run.hold.relocks.size(), 1u);
    for (const RelockEvent& e : h.run.hold.relocks) EXPECT_TRUE(e.upward) << "ring " << e.ring;
    EXPECT_TRUE(h.run.held());
    EXPECT_GE(h.run.fractionWithin05Db, 0.9);
    EXPECT_NEAR(h.run.temperatureChangeK, 16.0, 0.5);
}

TEST(Hold, RelocksAtTheHighEndWhenTheChipCools) {
    const Held h = holdDie("C", "ramp:-2", 14.0);
    ASSERT_GE(h.run.hold.relocks.size(), 1u);
    for (const RelockEvent& e : h.run.hold.relocks) EXPECT_FALSE(e.upward) << "ring " << e.ring;
    EXPECT_TRUE(h.run.held());
    EXPECT_GE(h.run.fractionWithin05Db, 0.9);
}

TEST(Hold, NeverDrivesAHeaterPastItsLimit) {
    ChipStation probe(demoDie("B"));
    probe.setVoltageLimitV(2.7);
    const double limitCode = probe.simulatedChip()->codeLimit();
    const Held h = holdDie("B", "ramp:-2", 6.0, 2.7);
    EXPECT_LE(h.highestCode, limitCode);
    EXPECT_GT(h.highestCode, limitCode - 40) << "the ramp pushed the heaters up to their limit";
}

TEST(Hold, StopsAtTheNextReadOnAbort) {
    const Held h = holdDie("C", "ramp:1", 30.0, -1, 3000);
    EXPECT_TRUE(h.run.hold.aborted);
    EXPECT_FALSE(h.run.held());
    EXPECT_EQ(h.reads, 3000) << "no read after the abort";
}

TEST(Hold, TakesNoSideLobeOfTheCalibrationSweepForAnAlias) {
    // Random chip 102: ring 5's sweep has a local maximum at its end, a third
    // of the way to where its alias is; taken for the alias, every relock of
    // that ring bounced between branches (97 relocks in 16 s).
    ChipStation station(randomChip(102, loadDesign("paper5")), 1550.0, 7);
    station.setDrift(parseDriftProfile("ramp:1"), 11);
    HoldRunOptions o;
    o.targetNm = 1550.0;
    o.seconds = 16;
    const HoldRun run = runHold(station, o);
    EXPECT_TRUE(run.held());
    std::vector<int> perRing(5, 0);
    for (const RelockEvent& e : run.hold.relocks) ++perRing[e.ring];
    for (int i = 0; i < 5; ++i) EXPECT_LE(perRing[i], 1) << "ring " << i + 1 << ": 16 K is less than a period";
    EXPECT_GE(run.fractionWithin05Db, 0.98);
}

TEST(Hold, WaitsBetweenReadsOnTheLockPointAsItStandsNow) {
    // Every probe costs drop, and so does waiting on a stale point: after a
    // fit or a common move the heaters go to the new lock point before the
    // wait for the next read, not with that read. Die D's sine moves the lock
    // point every cycle (one code there is most of a dither).
    ChipStation station(demoDie("D"), 1552.0, 7);
    station.setDrift(parseDriftProfile("sine:5:10"), 11);
    HoldOptions o;
    o.codeLimit = station.simulatedChip()->codeLimit();
    const hold_detail::HoldLoop* loop = nullptr;
    long waits = 0, stale = 0, moves = 0;
    std::vector<double> lastWait;
    struct WatchingClock : HoldClock {
        ChipStation& station;
        std::function<void()> onWait;
        explicit WatchingClock(ChipStation& s) : station(s) {}
        double nowS() override { return station.timeS(); }
        void waitUntilS(double tS) override {
            onWait();
            if (tS > station.timeS()) station.idleS(tS - station.timeS());
        }
    } clock(station);
    clock.onWait = [&] {
        ++waits;
        if (station.codes() != loop->lockCodes()) ++stale;
        if (!lastWait.empty() && station.codes() != lastWait) ++moves;
        lastWait = station.codes();
    };
    const double startS = station.timeS();
    o.keepGoing = [&] { return station.timeS() - startS < 3.0; };
    station.setWavelengthNm(1552.0);
    AlignmentOptions a;
    a.method = AlignmentMethod::Fast;
    ASSERT_FALSE(align(station, a).aborted);
    ASSERT_TRUE(station.alignedWithin(0.5));
    hold_detail::HoldLoop holding(station, clock, o);
    loop = &holding;
    const HoldResult r = holding.run();
    EXPECT_FALSE(r.lost);
    EXPECT_GT(waits, 1000);
    EXPECT_GT(moves, 50) << "the lock point moved while the sine drifted";
    EXPECT_EQ(stale, 0) << "waits on a point the loop had left";
}

TEST(Hold, HoldsNarrowRingsCloserWithTheDesignsCurvature) {
    // Die D's narrow inner rings: one code of them costs 0.15-0.6 dB. With
    // the design's curvature they are fitted with the neighbours they move
    // most cheaply with, and the cycle's fits choose the lock point together.
    auto sine = [](bool design) {
        return holdAtTarget("D", 1552.0, "sine:5:10", 20, [&](HoldRunOptions& o, ChipStation&) {
            if (!design) o.alignment.fast.model.design.reset();
        });
    };
    const HoldRun apart = sine(false), joint = sine(true);
    ASSERT_TRUE(apart.held());
    ASSERT_TRUE(joint.held());
    EXPECT_GT(joint.fractionWithin02Db, apart.fractionWithin02Db + 0.005)
        << "with the design " << joint.fractionWithin02Db << ", without " << apart.fractionWithin02Db;
    EXPECT_GE(joint.fractionWithin02Db, 0.99);
}

TEST(Hold, PutsTheLockPointWhereTheRingFitsJointlyPeak) {
    // Random chip 103, three detector-noise streams: each ring's nearest code
    // with the others held is often not the grid's best; the joint descent finds it.
    auto sine = [](int jointSteps, std::uint64_t noiseSeed) {
        ChipStation station(randomChip(103, loadDesign("paper5")), 1550.0, noiseSeed);
        station.setDrift(parseDriftProfile("sine:5:10"), 11);
        HoldRunOptions o;
        o.targetNm = 1550.0;
        o.seconds = 60;
        o.alignment.fast.model.design = station.simulatedChip()->spec().design;
        o.hold.jointSteps = jointSteps;
        const HoldRun run = runHold(station, o);
        EXPECT_TRUE(run.held());
        return run.fractionWithin02Db;
    };
    double apart = 0, joint = 0;
    for (std::uint64_t noise : {7, 8, 9}) {
        apart += sine(0, noise) / 3;
        joint += sine(3, noise) / 3;
    }
    EXPECT_GT(joint, apart + 0.001) << "joint " << joint << ", each ring apart " << apart;
}

TEST(Hold, RefusesADesignCurvatureOfTheWrongSize) {
    ChipStation station(demoDie("C"), 1550.6, 3);
    HoldOptions o;
    o.designLogCurvature = Eigen::MatrixXd::Identity(4, 4) * -1.0;
    SteadyHoldClock clock;
    EXPECT_THROW(holdAlignment(station, clock, o), InputError);
}

TEST(Hold, BalancesThePassbandsEdgesWhenDue) {
    // The edge balance costs two reads an edge probe's loss down. With the
    // design's coupling the ring fits and the joint lock point follow even a
    // 3 K/s ramp, and the edges are balanced only when the lock reads low or
    // the measured drift calls for it; without it, every cycle.
    const HoldRun still = holdAtTarget("C", 1550.6, "none", 20.0);
    const HoldRun ramp = holdAtTarget("C", 1550.6, "ramp:3", 3.0);
    ASSERT_GT(still.hold.cycles, 100);
    ASSERT_GT(ramp.hold.cycles, 100);
    EXPECT_LT(still.hold.commonBalances, still.hold.cycles / 5) << still.hold.commonBalances << " of " << still.hold.cycles;
    EXPECT_LT(ramp.hold.commonBalances, ramp.hold.cycles / 5) << ramp.hold.commonBalances << " of " << ramp.hold.cycles;
    EXPECT_GE(ramp.fractionWithin05Db, 0.99);
    const Held plain = holdDie("C", "none", 5.0);
    EXPECT_EQ(plain.run.hold.commonBalances, plain.run.hold.cycles);
}

TEST(Hold, ComesBackFromAOneKelvinStepWithinTenNReads) {
    // A 1 K step moves every ring alike, which the ring fits do not see; the
    // lock point's reading falls as far as an edge probe's, and the next cycle
    // balances the edges however slow the drift was before.
    long reads = 0, readsAtStep = -1, backAfter = -1;
    const HoldRun run = holdAtTarget("C", 1550.6, "step:1:2", 3, [&](HoldRunOptions& o, ChipStation& station) {
        o.progress = [&](const std::string&, const std::vector<double>&, const Reading&, double) {
            ++reads;
            if (readsAtStep < 0 && station.timeS() >= 2.0) readsAtStep = reads;
            if (readsAtStep >= 0 && backAfter < 0 && station.dropShortfallDb() <= 0.2) backAfter = reads - readsAtStep;
        };
    });
    EXPECT_TRUE(run.held());
    ASSERT_GE(readsAtStep, 0);
    EXPECT_GE(backAfter, 0);
    EXPECT_LE(backAfter, 10 * 5) << "the goal: back within 10 N reads";
}

TEST(Hold, RelocksARingWhoseAliasReadsLowUntilItsNeighboursAreFitted) {
    // Die A at its Table I target, warming: a ring's first relock sweeps for
    // its alias, and the sweep's heat detunes its neighbours (their crosstalk
    // is not known yet), so the alias reads at a tenth of the reference.
    // Refused, the ring stayed at its end, swept again and again, and the
    // filter was lost (under 93 % of the time within 0.5 dB).
    const HoldRun run = holdAtTarget("A", 1547.6, "ramp:1", 30);
    EXPECT_TRUE(run.held());
    EXPECT_EQ(run.hold.realignments, 0);
    EXPECT_GE(run.hold.relocks.size(), 4u);
    EXPECT_GE(run.fractionWithin05Db, 0.99);
}

TEST(Hold, ReadingNoiseIsNotTheDriftWhileReading) {
    // Eight readings of the aligned point through slow hardware reads while
    // the chip warms: the drop falls by 6 % across them, the noise is 0.1 %.
    std::vector<double> readings;
    const double noise[] = {0.8, -1.1, 0.3, 1.4, -0.6, -1.2, 0.9, -0.5};
    for (int r = 0; r < 8; ++r) readings.push_back(1.0 - 0.0085 * r + 1e-3 * noise[r]);
    const double truth = 1e-3 * std::sqrt([&] {
        double m = 0, v = 0;
        for (double n : noise) m += n / 8;
        for (double n : noise) v += (n - m) * (n - m) / 7;
        return v;
    }());
    EXPECT_NEAR(hold_detail::readingNoise(readings), truth, 0.3 * truth);
    std::vector<double> still = {2.0, 2.001, 1.999, 2.0005};
    EXPECT_GT(hold_detail::readingNoise(still), 0);
    EXPECT_EQ(hold_detail::readingNoise({2.0}), 0);
}
