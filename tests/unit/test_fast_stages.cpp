// Each stage of the `fast` method alone (core/fast_run.hpp), on readings
// whose answer is known: the exact filter in ideal mode, or a synthetic
// drop peak on the integer grid. Whole runs: test_align_fast.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <random>

#include "chip_station.hpp"
#include "error.hpp"
#include "fast_run.hpp"
#include "ideal_objective.hpp"
#include "random_design.hpp"

#include "fast_test_support.hpp"

using namespace ringalign;
using namespace ringalign::fast_detail;
using ringalign::test::randomPhases;
using ringalign::test::StageBench;

namespace {


// Settings that put every ring of an ideal objective at the given phase.
std::vector<double> settingsForPhases(const IdealObjective& objective, const std::vector<double>& start,
                                      const std::vector<double>& phases) {
    std::vector<double> s(start.size());
    for (size_t i = 0; i < s.size(); ++i) {
        double x = (phases[i] - start[i]) / (2 * M_PI);
        s[i] = objective.codeMax() * (x - std::floor(x));
    }
    return s;
}

// Integer codes with one smooth drop peak at a known code per ring.
class GridPeak : public Objective {
public:
    explicit GridPeak(std::vector<double> peak) : peak_(std::move(peak)), codes_(peak_.size(), 0.0) {}
    int ringCount() const override { return static_cast<int>(peak_.size()); }
    double codeMax() const override { return 255; }
    bool integerCodes() const override { return true; }
    void setCodes(const std::vector<double>& c) override {
        for (size_t i = 0; i < c.size(); ++i) codes_[i] = std::clamp(std::round(c[i]), 0.0, 255.0);
    }
    std::vector<double> codes() const override { return codes_; }
    Reading read() override {
        checkAbort();
        double e = 0;
        for (size_t i = 0; i < peak_.size(); ++i) e += std::pow((codes_[i] - peak_[i]) / 20.0, 2);
        const Reading r{std::exp(-e), 1.0 - std::exp(-e)};
        recordRead(codes_, r);
        return r;
    }

private:
    std::vector<double> peak_, codes_;
};

// Integer codes under the power law: each ring a periodic resonance in heater
// drive (code / 255)^2, period `periodDrive`, at `resonanceDrive` (aliases a
// period apart, some beyond the range).
class PeriodicRings : public Objective {
public:
    PeriodicRings(std::vector<double> resonanceDrive, double periodDrive, double halfWidthRad)
        : resonance_(std::move(resonanceDrive)), period_(periodDrive), width_(halfWidthRad),
          codes_(resonance_.size(), 0.0) {}
    int ringCount() const override { return static_cast<int>(resonance_.size()); }
    double codeMax() const override { return 255; }
    bool integerCodes() const override { return true; }
    void setCodes(const std::vector<double>& c) override {
        for (size_t i = 0; i < c.size(); ++i) codes_[i] = std::clamp(std::round(c[i]), 0.0, 255.0);
    }
    std::vector<double> codes() const override { return codes_; }
    double slopeRad() const { return 2 * M_PI / period_; }
    double phaseRad(size_t ring) const {
        const double drive = std::pow(codes_[ring] / 255.0, 2);
        return wrapPhase(slopeRad() * (drive - resonance_[ring]));
    }
    Reading read() override {
        checkAbort();
        double drop = 1;
        for (size_t i = 0; i < resonance_.size(); ++i) drop *= lineFraction(phaseRad(i), width_);
        return recorded(drop);
    }

protected:
    // One ring's line: the fraction of the peak drop it passes at this phase.
    static double lineFraction(double phaseRad, double halfWidthRad) {
        return 1 / (1 + std::pow(std::sin(phaseRad / 2) / std::sin(halfWidthRad / 2), 2));
    }
    Reading recorded(double drop) {
        const Reading r{drop, 1.0 - drop};
        recordRead(codes_, r);
        return r;
    }

private:
    std::vector<double> resonance_;
    double period_, width_;
    std::vector<double> codes_;
};

// Heater drives (code / 255)^2 of the given codes.
std::vector<double> drivesOfCodes(std::vector<double> codes) {
    for (double& c : codes) c = std::pow(c / 255.0, 2);
    return codes;
}

// Three PeriodicRings (a period in 0.6 of full drive) whose end rings are
// pulled by the inner one, as a series-coupled filter's bus-loaded end rings
// are by their neighbours: each end ring's best phase moves by `pull` times
// the inner ring's detuning. Resonances at the given codes; the inner line is
// narrow (one code costs more than half the drop), the end lines wide.
class PulledEndRings : public PeriodicRings {
public:
    PulledEndRings(const std::vector<double>& resonanceCode, double pull)
        : PeriodicRings(drivesOfCodes(resonanceCode), 0.6, kInnerHalfWidthRad), pull_(pull) {}
    Reading read() override {
        checkAbort();
        const double inner = phaseRad(1);
        return recorded(lineFraction(phaseRad(0) - pull_ * inner, kEndHalfWidthRad) *
                        lineFraction(inner, kInnerHalfWidthRad) *
                        lineFraction(phaseRad(2) - pull_ * inner, kEndHalfWidthRad));
    }

private:
    static constexpr double kInnerHalfWidthRad = 0.04, kEndHalfWidthRad = 0.5;
    double pull_;
};

// PeriodicRings (a period in 0.6 of full drive) whose log drop is the
// quadratic 1/2 e^T H e of the rings' phase errors e, as a filter's drop is
// near its aligned peak; `dropAt` gives it without a reading.
class QuadraticRings : public PeriodicRings {
public:
    QuadraticRings(const std::vector<double>& resonanceCode, Eigen::MatrixXd logCurvature)
        : PeriodicRings(drivesOfCodes(resonanceCode), 0.6, 0.1), curvature_(std::move(logCurvature)) {}
    Reading read() override {
        checkAbort();
        return recorded(dropHere());
    }
    double dropAt(const std::vector<double>& codes) {
        const std::vector<double> before = this->codes();
        setCodes(codes);
        const double drop = dropHere();
        setCodes(before);
        return drop;
    }

private:
    double dropHere() const {
        Eigen::VectorXd e(ringCount());
        for (int i = 0; i < ringCount(); ++i) e[i] = phaseRad(i);
        return std::exp(0.5 * e.dot(curvature_ * e));
    }
    Eigen::MatrixXd curvature_;
};

// The aligned drop's log curvature of a random flat design of `rings` rings
// (its end rings loaded by the bus, pulled by their neighbours).
Eigen::MatrixXd designLogCurvature(int rings, std::uint64_t seed) {
    RandomDesignRanges ranges;
    ranges.minRings = ranges.maxRings = rings;
    ranges.chebyshevFraction = 0;
    return alignedLogDropCurvature(FilterResponse(randomDesign(seed, ranges).design));
}

// A stage bench on PulledEndRings: power law, the slopes known, and a
// design curvature whose end rings are pulled through ring 1 as given,
// -H(end, 1) / H(end, end) = pull (none: no design).
void knowPulledRings(StageBench& bench, const PulledEndRings& objective, std::optional<double> pull) {
    bench.run.setSlopesRad(std::vector<double>(3, objective.slopeRad()));
    if (!pull) return;
    Eigen::Matrix3d h;
    h << -1, *pull, 0, *pull, -100, *pull, 0, *pull, -1;
    bench.run.setDesignCurvature(h);
}

FastOptions powerLawOptions() {
    FastOptions options;
    options.heater.law = FastOptions::HeaterLaw::Power;
    return options;
}

}  // namespace

TEST(FastStages, EdgeEscapeTakesARingPastTheTopOntoItsAlias) {
    // ring 2's resonance lies beyond the top of its range (drive 1.05); its
    // alias a period below (0.45) is in range
    PeriodicRings objective({0.3, 1.05, 0.5}, 0.6, 0.3);
    FastOptions options;
    options.heater.law = FastOptions::HeaterLaw::Power;
    StageBench bench(objective, options);
    bench.run.setSlopesRad(std::vector<double>(3, objective.slopeRad()));
    bench.run.applyCodes({std::round(255 * std::sqrt(0.3)), 255, std::round(255 * std::sqrt(0.5))});
    const double stuckDrop = bench.run.currentReading(true).drop;
    ASSERT_LT(stuckDrop, 0.8) << "the ring at the top is off its resonance";
    bench.run.escapeEdges();
    EXPECT_NEAR(bench.run.codes()[1], 255 * std::sqrt(0.45), 3) << "on the alias";
    for (size_t ring = 0; ring < 3; ++ring) EXPECT_LT(std::fabs(objective.phaseRad(ring)), 0.05) << ring;
    EXPECT_GT(bench.run.currentReading(true).drop, 0.99);
}

TEST(FastStages, EdgeEscapeLeavesRingsInsideTheirRangeAlone) {
    PeriodicRings objective({0.3, 0.6, 0.5}, 0.6, 0.3);
    FastOptions options;
    options.heater.law = FastOptions::HeaterLaw::Power;
    StageBench bench(objective, options);
    bench.run.setSlopesRad(std::vector<double>(3, objective.slopeRad()));
    const std::vector<double> tuned{std::round(255 * std::sqrt(0.3)), std::round(255 * std::sqrt(0.6)),
                                    std::round(255 * std::sqrt(0.5))};
    bench.run.applyCodes(tuned);
    bench.run.currentReading(true);
    const long reads = objective.readCount();
    bench.run.escapeEdges();
    EXPECT_EQ(objective.readCount(), reads) << "no ring near an end: no escape tried";
    EXPECT_EQ(bench.run.codes(), tuned);
}

TEST(FastStages, ThroughPassLiftsTheDropOutOfTheNoise) {
    const FilterResponse response(loadDesign("paper5"));
    std::mt19937_64 rng(3);
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    int lifted = 0;
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<double> start(5);
        for (double& p : start) p = u(rng);
        IdealObjective objective(response, start);
        StageBench bench(objective, FastOptions{});
        bench.run.throughPass();
        // five readings per ring fix its through ratio exactly (plus the one it starts from)
        EXPECT_LE(objective.readCount(), 6 * 5);
        if (bench.run.currentReading(true).drop > 0.01 * objective.alignedDropPower()) ++lifted;
    }
    EXPECT_GE(lifted, 16);
}

TEST(FastStages, DropCyclesConvergeFromNearTheOptimum) {
    const FilterResponse response(loadDesign("paper5"));
    const std::vector<double> start = {0.4, -1.0, 2.0, 0.1, -2.5};
    IdealObjective objective(response, start);
    objective.setCodes(settingsForPhases(objective, start, {0.3, -0.2, 0.25, -0.3, 0.2}));
    StageBench bench(objective, FastOptions{});
    bench.run.applyCodes(objective.codes());
    const double before = objective.phaseErrorRad();
    bench.run.dropCycles(12, false);
    EXPECT_LT(objective.phaseErrorRad(), 0.1 * before);
}

TEST(FastStages, JointStepTakesOutTheLastErrorInAFewReads) {
    const FilterResponse response(loadDesign("paper5"));
    const std::vector<double> start = {0.4, -1.0, 2.0, 0.1, -2.5};
    IdealObjective objective(response, start);
    objective.setCodes(settingsForPhases(objective, start, {0.03, -0.02, 0.025, -0.03, 0.02}));
    StageBench bench(objective, FastOptions{});
    bench.run.applyCodes(objective.codes());
    const double before = objective.phaseErrorRad();
    ASSERT_TRUE(bench.run.jointStage());
    EXPECT_LT(objective.phaseErrorRad(), 0.15 * before);
    // one full model (1 + 2N + N(N-1)/2 readings with exact ones) and two chord steps
    EXPECT_LE(objective.readCount(), 1 + 10 + 10 + 3 * 3 + 2 * 10);
}

TEST(FastStages, CentringFindsACommonPhaseError) {
    // every ring off by the same phase: the passband moved off the target
    const FilterResponse response(loadDesign("paper5"));
    const std::vector<double> start = {0.4, -1.0, 2.0, 0.1, -2.5};
    IdealObjective objective(response, start);
    objective.setCodes(settingsForPhases(objective, start, std::vector<double>(5, 0.05)));
    StageBench bench(objective, FastOptions{});
    bench.run.applyCodes(objective.codes());
    const double shift = bench.run.centrePassband();
    EXPECT_NEAR(shift, -0.05, 2e-3);
    EXPECT_LT(objective.phaseErrorRad(), 5e-3);
}

TEST(FastStages, PolishClimbsToTheGridPeak) {
    GridPeak objective({100, 37, 201});
    objective.setCodes({96, 41, 198});
    FastOptions options;
    options.heater.law = FastOptions::HeaterLaw::Linear;
    StageBench bench(objective, options);
    bench.run.applyCodes(objective.codes());
    bench.run.currentReading(true);
    bench.run.polish();
    EXPECT_EQ(bench.run.codes(), (std::vector<double>{100, 37, 201}));
    EXPECT_EQ(objective.codes(), bench.run.codes());
}

TEST(FastStages, RelaxedPolishStepsTheInnerRingWithTheEndRingsRetuned) {
    // The inner ring a code off, each end ring at its best for that: every
    // single-code step and the common step read lower, so the grid polish
    // stays there; stepping the inner ring with the end rings re-tuned does not.
    PulledEndRings objective({120, 150, 180}, 10.0);
    StageBench bench(objective, powerLawOptions());
    knowPulledRings(bench, objective, 10.0);  // as a design with this pull gives them
    // ring 1 at 151; the end rings where their phase cancels its pull
    std::vector<double> stuck{0, 151, 0};
    objective.setCodes(stuck);
    const double pulled = 10.0 * objective.phaseRad(1);
    for (int end : {0, 2}) {
        const double resonance = std::pow((end == 0 ? 120 : 180) / 255.0, 2);
        stuck[end] = std::round(255 * std::sqrt(resonance + pulled / objective.slopeRad()));
    }
    bench.run.applyCodes(stuck);
    const double stuckDrop = bench.run.currentReading(true).drop;
    ASSERT_LT(stuckDrop, 0.5) << "one code of the inner ring costs over half the drop";
    bench.run.polish();
    ASSERT_LT(bench.run.currentReading(true).drop, 0.5) << "single-code steps cannot leave it";
    bench.run.relaxedPolish();
    EXPECT_EQ(bench.run.codes()[1], 150);
    EXPECT_NEAR(bench.run.codes()[0], 120, 1);
    EXPECT_NEAR(bench.run.codes()[2], 180, 1);
    EXPECT_GT(bench.run.currentReading(true).drop, 0.95);
    EXPECT_EQ(objective.codes(), bench.run.codes());
}

TEST(FastStages, RelaxedPolishLeavesTheGridPeakWhereItIs) {
    PulledEndRings objective({120, 150, 180}, 10.0);
    StageBench bench(objective, powerLawOptions());
    knowPulledRings(bench, objective, 10.0);
    bench.run.applyCodes({120, 150, 180});
    const double peak = bench.run.currentReading(true).drop;
    const long reads = objective.readCount();
    bench.run.relaxedPolish();
    EXPECT_EQ(bench.run.codes(), (std::vector<double>{120, 150, 180}));
    EXPECT_DOUBLE_EQ(bench.run.currentReading(true).drop, peak);
    // both ways for the one inner ring, each a step and two end-ring fits
    EXPECT_LE(objective.readCount() - reads, 2 * (1 + 2 * 3));
}

TEST(FastStages, RelaxedPolishSkipsRingsThatHardlyPullTheEndRings) {
    // stuck as above, but the design says a code of ring 1 moves neither end
    // ring's best setting by a code (or no design is known): nothing to try
    PulledEndRings objective({120, 150, 180}, 10.0);
    for (const bool designKnown : {true, false}) {
        StageBench bench(objective, powerLawOptions());
        knowPulledRings(bench, objective, designKnown ? std::optional<double>(0.5) : std::nullopt);
        bench.run.applyCodes({126, 151, 186});
        bench.run.currentReading(true);
        const long reads = objective.readCount();
        bench.run.relaxedPolish();
        EXPECT_EQ(objective.readCount(), reads) << (designKnown ? "weak pull" : "no design");
        EXPECT_EQ(bench.run.codes(), (std::vector<double>{126, 151, 186}));
    }
}

TEST(FastStages, NearestGridPointsAreTheNearestInTheMetric) {
    std::mt19937 rng(7);
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    for (int n = 1; n <= 4; ++n)
        for (int round = 0; round < 20; ++round) {
            Eigen::MatrixXd a(n, n);
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < n; ++j) a(i, j) = u(rng);
            // positive definite, some nearly singular along one direction
            const Eigen::MatrixXd metric = a * a.transpose() + 1e-2 * Eigen::MatrixXd::Identity(n, n);
            Eigen::VectorXd centre(n);
            for (int i = 0; i < n; ++i) centre[i] = 3 * u(rng);
            auto cost = [&](const std::vector<double>& p) {
                Eigen::VectorXd d(n);
                for (int i = 0; i < n; ++i) d[i] = p[i] - centre[i];
                return d.dot(metric * d);
            };
            // every integer point of a box wide enough to hold the five nearest
            std::vector<double> all;
            const int half = 12;
            long total = 1;
            for (int i = 0; i < n; ++i) total *= 2 * half + 1;
            for (long m = 0; m < total; ++m) {
                std::vector<double> p(n);
                long q = m;
                for (int i = 0; i < n; ++i, q /= 2 * half + 1) p[i] = std::round(centre[i]) + q % (2 * half + 1) - half;
                all.push_back(cost(p));
            }
            std::sort(all.begin(), all.end());
            const std::vector<std::vector<double>> nearest = nearestGridPoints(metric, centre, 5);
            ASSERT_EQ(nearest.size(), 5u);
            for (size_t k = 0; k < nearest.size(); ++k) EXPECT_NEAR(cost(nearest[k]), all[k], 1e-9 * (1 + all[k]));
        }
    EXPECT_TRUE(nearestGridPoints(-Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Zero(2), 3).empty())
        << "no nearest points in a metric that is not one";
    EXPECT_TRUE(nearestGridPoints(Eigen::MatrixXd::Identity(2, 2), Eigen::Vector2d(0.5, NAN), 3).empty())
        << "nor around a centre that is not a point";
}

// A seven-ring wide-band design's curvature, the run's heater slopes 25 %
// off the chip's (as a borrowed slope can be): from grid states where every
// single-code step reads lower, the curvature polish reaches the best grid
// point around them.
TEST(FastStages, CurvaturePolishLeavesGridStatesThatSingleCodeStepsAreStuckIn) {
    const Eigen::MatrixXd h = designLogCurvature(7, 11);
    const std::vector<double> resonance{150, 170, 190, 160, 180, 200, 175};
    QuadraticRings objective(resonance, h);
    std::mt19937 rng(3);
    std::uniform_int_distribution<int> offset(-3, 3);
    int stuck = 0, freed = 0;
    for (int start = 0; start < 30; ++start) {
        StageBench bench(objective, powerLawOptions());
        bench.run.setSlopesRad(std::vector<double>(7, 1.25 * objective.slopeRad()));
        bench.run.setDesignCurvature(h);
        std::vector<double> codes = resonance;
        for (double& c : codes) c += offset(rng);
        bench.run.applyCodes(codes);
        bench.run.currentReading(true);
        bench.run.polish();
        const std::vector<double> polished = bench.run.codes();
        const double polishedDrop = objective.dropAt(polished);
        // the best grid point within two codes of every ring
        double best = 0;
        for (long m = 0; m < 78125; ++m) {
            std::vector<double> c = polished;
            long q = m;
            for (int i = 0; i < 7; ++i, q /= 5) c[i] += q % 5 - 2;
            best = std::max(best, objective.dropAt(c));
        }
        if (polishedDrop > (1 - 1e-3) * best) continue;
        ++stuck;
        bench.run.curvaturePolish();
        const double drop = objective.dropAt(bench.run.codes());
        EXPECT_GE(drop, polishedDrop);
        if (drop >= (1 - 1e-3) * best) ++freed;
        EXPECT_EQ(objective.codes(), bench.run.codes());
    }
    ASSERT_GE(stuck, 5) << "the grid polish should stall short of the grid's best from some of these starts";
    EXPECT_GE(freed, stuck - 1) << freed << " of " << stuck << " stuck states freed";
}

TEST(FastStages, CurvaturePolishReadsLittleAtTheGridPeak) {
    const Eigen::MatrixXd h = designLogCurvature(4, 5);
    const std::vector<double> resonance{120, 200, 140, 180};
    QuadraticRings objective(resonance, h);
    StageBench bench(objective, powerLawOptions());
    bench.run.setSlopesRad(std::vector<double>(4, objective.slopeRad()));
    bench.run.setDesignCurvature(h);
    bench.run.applyCodes(resonance);
    const double peak = bench.run.currentReading(true).drop;
    const long reads = objective.readCount();
    bench.run.curvaturePolish();
    EXPECT_EQ(bench.run.codes(), resonance);
    EXPECT_DOUBLE_EQ(bench.run.currentReading(true).drop, peak);
    // a code either way per ring, then the candidates
    EXPECT_LE(objective.readCount() - reads, 2 * 4 + FastOptions{}.polish.curvatureCandidates);

    StageBench noDesign(objective, powerLawOptions());
    noDesign.run.setSlopesRad(std::vector<double>(4, objective.slopeRad()));
    noDesign.run.applyCodes({121, 199, 140, 181});
    noDesign.run.currentReading(true);
    const long before = objective.readCount();
    noDesign.run.curvaturePolish();
    EXPECT_EQ(objective.readCount(), before) << "without the design's curvature there is nothing to predict with";
}

TEST(FastStages, RecentringWaitsForAMeasuredSlope) {
    // power law before any pass: a ring at the top code has no known alias
    GridPeak objective({100, 100});
    FastOptions options;
    options.heater.law = FastOptions::HeaterLaw::Power;
    StageBench bench(objective, options);
    objective.setCodes({128, 255});
    bench.run.applyCodes(objective.codes());
    EXPECT_FALSE(bench.run.recentreEdges()) << "no slope measured yet: no alias known";
}

TEST(FastStages, OptionsOutOfRangeAreRejected) {
    const FilterResponse response(loadDesign("paper5"));
    IdealObjective objective(response, std::vector<double>(5, 0.0));
    auto rejects = [&](auto change) {
        FastOptions o;
        change(o);
        EXPECT_THROW(alignFast(objective, o), InputError);
    };
    rejects([](FastOptions& o) { o.through.homeDriveFraction = 1.5; });
    rejects([](FastOptions& o) { o.through.samplesKnownSlope = 4; });
    rejects([](FastOptions& o) { o.cycles.maxCycles = 0; });
    rejects([](FastOptions& o) { o.cycles.probeOffsetKnownSlopeRad = 4.0; });
    rejects([](FastOptions& o) { o.joint.probeUnknownSlopeRad = 0; });
    rejects([](FastOptions& o) { o.retry.homeDriveFractions = {0.5, 1.2}; });
    rejects([](FastOptions& o) { o.polish.curvatureCandidates = 0; });
    rejects([](FastOptions& o) { o.polish.curvatureRadiusCodes = 0.5; });
    rejects([](FastOptions& o) { o.heater.maxFullScalePhaseRad = 1.0; });
    rejects([](FastOptions& o) { o.through.minCoarseSamples = 4; });
    rejects([](FastOptions& o) { o.through.coarseSpacingHalfWidths = 0; });
    EXPECT_THROW(alignFast(objective, FastOptions{}, {1.0, 2.0}), InputError);
    EXPECT_EQ(objective.readCount(), 0);
}

namespace {

// A ratio-of-sinusoids through along one ring: a Lorentzian feature of half
// width `halfWidthRad` at phase `centreRad`, `depth` deep (negative: a bump).
std::vector<double> lorentzianThrough(const std::vector<double>& phase, double centreRad, double halfWidthRad,
                                      double depth) {
    std::vector<double> t;
    for (double p : phase) {
        const double s = std::sin(0.5 * (p - centreRad));
        t.push_back(0.8 - depth * halfWidthRad * halfWidthRad / (halfWidthRad * halfWidthRad + 4 * s * s));
    }
    return t;
}

}  // namespace

TEST(FastStages, ThroughFeatureSignTellsDipsFromBumps) {
    // 32 readings evenly in drive over 1.3 periods, as the pass's coarse sweep
    std::vector<double> drive, phase;
    for (int k = 0; k < 32; ++k) {
        drive.push_back(k / 31.0);
        phase.push_back(1.3 * 2 * M_PI * drive.back());
    }
    for (double centre : {0.5, 2.0, 5.5}) {
        EXPECT_EQ(throughFeatureSign(drive, lorentzianThrough(phase, centre, 0.15, 0.3)), 1.0) << centre;
        EXPECT_EQ(throughFeatureSign(drive, lorentzianThrough(phase, centre, 0.15, -0.3)), -1.0) << centre;
        // a wide dip (a strongly coupled first ring) is still a dip
        EXPECT_EQ(throughFeatureSign(drive, lorentzianThrough(phase, centre, 0.9, 0.3)), 1.0) << centre;
    }
    // a sinusoid says nothing: taken as a dip
    std::vector<double> sinusoid;
    for (double p : phase) sinusoid.push_back(0.5 + 0.1 * std::cos(p));
    EXPECT_EQ(throughFeatureSign(drive, sinusoid), 1.0);
}

namespace {

// Flat 8-ring designs whose band is 3-5 % of the FSR: the rings' through
// features are about 0.12 rad wide, narrower than the coarse sweep's default step.
RandomDesign narrowBandEightRings(std::uint64_t seed) {
    RandomDesignRanges ranges;
    ranges.minRings = ranges.maxRings = 8;
    ranges.chebyshevFraction = 0;
    ranges.minBandwidthFraction = 0.03;
    ranges.maxBandwidthFraction = 0.05;
    return randomDesign(seed, ranges);
}

}  // namespace

TEST(FastStages, HardwareThroughPassKeepsTheTunedRingsTunedDespiteCrosstalk) {
    // Narrow-band 8-ring designs (3-5 % of the FSR): the rings' through
    // features are about 0.12 rad wide, and each sweep's heater warms the
    // ring before it by several times that unless the sweep takes it back.
    int tunedRings = 0, compared = 0;
    for (std::uint64_t seed = 1; compared < 6; ++seed) {
        const RandomDesign design = narrowBandEightRings(seed);
        ChipStation station(randomChip(seed, design.design), 1550.0, seed);
        StageBench bench(station, FastOptions{});
        bench.run.throughPass();
        const std::vector<double> phases = station.simulatedChip()->ringPhasesRad(1550.0, station.codes());
        for (int ring = 0; ring < 4; ++ring) tunedRings += std::fabs(wrapPhase(phases[ring])) < 0.15;
        ++compared;
    }
    // the first four rings of each chip, where the through still has contrast
    // (19 of 24 measured; without the compensation 10)
    EXPECT_GE(tunedRings, 17) << "of 24";
}

TEST(FastStages, HardwareThroughPassSamplesEachRingByItsDesignedFeatureWidth) {
    // Given the design, the coarse sweep's spacing follows each ring's
    // through feature (a half-width apart) instead of a fixed 32 readings:
    // narrow-band 8-ring chips get denser sweeps, and more of their rings tuned.
    int tunedWith = 0, tunedWithout = 0;
    long readsWith = 0, readsWithout = 0;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        const RandomDesign design = narrowBandEightRings(seed);
        for (bool given : {false, true}) {
            ChipStation station(randomChip(seed, design.design), 1550.0, seed);
            FastOptions options;
            if (given) options.model.design = design.design;
            StageBench bench(station, options);
            bench.run.throughPass();
            const std::vector<double> phases = station.simulatedChip()->ringPhasesRad(1550.0, station.codes());
            int tuned = 0;
            for (double p : phases) tuned += std::fabs(wrapPhase(p)) < 0.15;
            (given ? tunedWith : tunedWithout) += tuned;
            (given ? readsWith : readsWithout) += station.readCount();
        }
    }
    EXPECT_GT(readsWith, readsWithout);
    EXPECT_GT(tunedWith, tunedWithout) << "of 48 rings";
    std::printf("pass alone: %d of 48 rings tuned with the design, %d without; reads %ld against %ld\n", tunedWith,
                tunedWithout, readsWith, readsWithout);
}

TEST(FastStages, HardwareThroughPassNeverSweepsFewerThanTheMinimum) {
    // A feature as wide as the period asks for a handful of readings; the
    // sweep still takes minCoarseSamples (its alias and sign tests need them).
    const RandomDesign design = [] {
        RandomDesignRanges ranges;
        ranges.minRings = ranges.maxRings = 2;
        return randomDesign(3, ranges);
    }();
    long reads[2];
    for (int wide = 0; wide < 2; ++wide) {
        ChipStation station(randomChip(3, design.design), 1550.0, 3);
        FastOptions options;
        options.model.design = design.design;
        options.through.measureNeighbourCrosstalk = false;
        if (wide) options.through.coarseSpacingHalfWidths = 1e6;  // any feature "wide"
        StageBench bench(station, options);
        bench.run.throughPass();
        reads[wide] = station.readCount();
    }
    // two rings, each a coarse sweep of at least 16 and a fine one
    EXPECT_LT(reads[1], reads[0]);
    EXPECT_GE(reads[1], 2 * 16);
}

TEST(FastStages, ThroughFeatureDriveLocatesANarrowFeatureBetweenSettings) {
    // A dip 0.03 rad wide (a narrow chain's ring before the swept one) read
    // every 0.064 rad, as the pass's fine sweep does: the exact fit puts it
    // within a small fraction of a step, dip or bump, wherever it falls.
    const double slope = 8.0;
    for (double sign : {1.0, -1.0})
        for (double offset : {0.0, 0.25, 0.5, 0.8}) {
            std::vector<double> drive, phase;
            for (int k = 0; k < 13; ++k) {
                drive.push_back(0.40 + 0.008 * k);
                phase.push_back(slope * drive.back());
            }
            const double centreDrive = 0.40 + 0.008 * (6 + offset);
            const std::vector<double> thru = lorentzianThrough(phase, slope * centreDrive, 0.015, 0.3 * sign);
            const double found = throughFeatureDrive(drive, thru, slope, sign);
            EXPECT_NEAR(found, centreDrive, 1e-6) << sign << " " << offset;
        }
}

TEST(FastStages, TwoFeaturesAPeriodApartGiveTheCrosstalkBetweenCodes) {
    // The ring before's dip read at two drives of the swept heater 0.78
    // apart, moved by a crosstalk of 0.037 (ring-before drive per swept
    // drive) plus the same pull: the two fitted positions give it back to
    // well under the 0.001 the pass needs, although each readings' grid is
    // a step of 0.008 in drive (the shift, 0.029, is not a whole number of steps).
    const double slope = 8.0, crosstalk = 0.037, moved = 0.78, tuned = 0.452, pull = 0.0013;
    auto featureAt = [&](double sweptDrive) {
        const double centre = tuned + pull - crosstalk * sweptDrive;
        std::vector<double> drive, phase;
        const double start = 0.008 * std::floor(centre / 0.008) - 0.048;  // the grid does not follow the dip
        for (int k = 0; k < 13; ++k) {
            drive.push_back(start + 0.008 * k);
            phase.push_back(slope * drive.back());
        }
        std::vector<double> thru = lorentzianThrough(phase, slope * centre, 0.015, 0.3);
        // readings noisy at a few 1e-4 of the level (the stations' detector noise)
        std::mt19937_64 rng(static_cast<std::uint64_t>(1e6 * sweptDrive) + 7);
        std::normal_distribution<double> noise(0.0, 2e-4);
        for (double& t : thru) t += noise(rng);
        return throughFeatureDrive(drive, thru, slope, 1.0);
    };
    const double low = featureAt(0.05), high = featureAt(0.05 + moved);
    ASSERT_FALSE(std::isnan(low));
    ASSERT_FALSE(std::isnan(high));
    EXPECT_NEAR((low - high) / moved, crosstalk, 1e-3);
}

TEST(FastStages, HardwareThroughPassMeasuresTheCrosstalkOfEachHeaterOnTheRingBefore) {
    // Chips with a known nearest-neighbour crosstalk (3 %, rings two apart
    // 0.09 %): the pass measures each pair's from the ring before's dip
    // fitted a period apart, in that ring's drive per the heater's drive.
    std::vector<double> errors;
    for (std::uint64_t seed = 1; seed <= 6; ++seed) {
        RandomDesignRanges ranges;
        ranges.minRings = ranges.maxRings = 6;
        const RandomDesign design = randomDesign(seed, ranges);
        ChipSpec spec = randomChip(seed, design.design);
        setNearestNeighbourCrosstalk(spec, 0.03);
        ChipStation station(spec, 1550.0, seed);
        StageBench bench(station, FastOptions{});
        bench.run.throughPass();
        const std::vector<double>& measured = bench.result.neighbourCrosstalk;
        for (size_t k = 1; k < measured.size(); ++k) {
            if (std::isnan(measured[k])) continue;
            const double ratio = spec.v2piV[k - 1] / spec.v2piV[k];
            errors.push_back(std::fabs(measured[k] - spec.crosstalk(k - 1, k) * ratio * ratio));
        }
    }
    ASSERT_GE(errors.size(), 15u) << "of 30 pairs measured";
    std::sort(errors.begin(), errors.end());
    // the guess the pass had before, 0.03, is off by up to 0.01 on these chips (their V2pi differ)
    EXPECT_LT(errors[errors.size() / 2], 0.004);
}
