// The `fast` method: its fits on known answers, convergence in ideal mode,
// alignment of simulated chips (known offsets, random chips), the code range
// and abort. Full 10,000-trial figures: tests/bench/bench_fast.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "align_fast_detail.hpp"
#include "alignment.hpp"
#include "fast_test_support.hpp"
#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "ideal_objective.hpp"
#include "study.hpp"

using namespace ringalign;
using namespace ringalign::fast_detail;
using ringalign::test::randomPhases;
using ringalign::test::fastRandomDesignStudy;
using ringalign::test::StageBench;

namespace {


// Forwards to a station and records every setting a method asks for, before
// the station clamps it.
class RecordingObjective : public Objective {
public:
    explicit RecordingObjective(Objective& inner) : inner_(inner) {}
    int ringCount() const override { return inner_.ringCount(); }
    double codeMax() const override { return inner_.codeMax(); }
    bool integerCodes() const override { return inner_.integerCodes(); }
    void setCodes(const std::vector<double>& codes) override {
        for (double c : codes) {
            lowest = std::min(lowest, c);
            highest = std::max(highest, c);
        }
        inner_.setCodes(codes);
    }
    std::vector<double> codes() const override { return inner_.codes(); }
    Reading read() override {
        checkAbort();
        const Reading r = inner_.read();
        recordRead(inner_.codes(), r);
        return r;
    }
    double lowest = 1e300, highest = -1e300;

private:
    Objective& inner_;
};

}  // namespace

TEST(FastFits, InverseSinusoidRecoversAKnownLine) {
    const double a = 5.0, b = -3.0, c = 2.5;  // peak where b cos + c sin is lowest
    std::vector<double> theta, drop;
    for (double t : {-2.0, -0.3, 0.9, 2.4}) {
        theta.push_back(t);
        drop.push_back(1.0 / (a + b * std::cos(t) + c * std::sin(t)));
    }
    const InverseSinusoid fit = fitInverseSinusoid(theta, drop);
    ASSERT_TRUE(fit.ok);
    EXPECT_NEAR(fit.a, a, 1e-9);
    EXPECT_NEAR(fit.b, b, 1e-9);
    EXPECT_NEAR(fit.c, c, 1e-9);
    EXPECT_NEAR(fit.bestPhaseRad(), wrapPhase(std::atan2(c, b) + M_PI), 1e-9);
}

TEST(FastFits, InverseSinusoidPeakSurvivesDetectorNoise) {
    // A drop line 14 dB deep, read with 0.1 % of its peak as noise per reading.
    std::mt19937_64 rng(5);
    std::normal_distribution<double> noise(0.0, 1e-3);
    const double a = 1.0, r = 0.92, peak = 1.7;  // 1/drop = a - r cos(theta - peak)
    std::vector<double> theta, drop;
    for (int k = 0; k < 8; ++k) {
        const double t = -M_PI + 2 * M_PI * k / 8;
        const double d = 1.0 / (a - r * std::cos(t - peak));
        theta.push_back(t);
        drop.push_back(d / (1.0 / (a - r)) + noise(rng));  // normalised to a peak of 1
    }
    const InverseSinusoid fit = fitInverseSinusoid(theta, drop);
    ASSERT_TRUE(fit.ok);
    EXPECT_NEAR(fit.bestPhaseRad(), peak, 0.01);
}

TEST(FastFits, ThroughRatioIsExactAlongOneRing) {
    const FilterResponse response(loadDesign("paper5"));
    std::mt19937_64 rng(11);
    for (int trial = 0; trial < 10; ++trial) {
        auto phases = randomPhases(rng, 5);
        const int ring = trial % 5;
        std::vector<double> theta, thru;
        for (int k = 0; k < 5; ++k) {
            phases[ring] = 2 * M_PI * k / 5 + 0.3;
            theta.push_back(phases[ring]);
            thru.push_back(response.thruPower(phases.data()));
        }
        const SinusoidRatio fit = fitSinusoidRatio(theta, thru);
        ASSERT_TRUE(fit.ok);
        double lowest = 1e9, lowestAt = 0;
        for (double t = -M_PI; t < M_PI; t += 0.05) {
            phases[ring] = t;
            const double actual = response.thruPower(phases.data());
            ASSERT_NEAR(fit.at(t), actual, 1e-9 + 1e-7 * actual) << "trial " << trial << " phase " << t;
            if (actual < lowest) {
                lowest = actual;
                lowestAt = t;
            }
        }
        EXPECT_NEAR(wrapPhase(fit.extremePhaseRad(false) - lowestAt), 0.0, 0.05);
    }
}

TEST(FastFits, SlopeOfAnUnknownHeaterIsMeasured) {
    // through along ring 1 driven by s in [0, 1] with phase 8.1 s + 0.4 (others held)
    const FilterResponse response(loadDesign("paper5"));
    std::vector<double> phases = {0.0, 2.0, -1.0, 0.5, 3.0};
    const double slope = 8.1;
    std::vector<double> drive, thru;
    for (int k = 0; k < 20; ++k) {
        const double s = k / 19.0;
        phases[0] = slope * s + 0.4;
        drive.push_back(s);
        thru.push_back(response.thruPower(phases.data()));
    }
    const SlopedSinusoidRatio fit = fitSinusoidRatioAndSlope(drive, thru, 2 * M_PI, 6 * M_PI);
    ASSERT_TRUE(fit.ratio.ok);
    EXPECT_NEAR(fit.slopeRad, slope, 1e-3);
}

TEST(FastIdeal, ConvergesFromRandomStarts) {
    const FilterResponse response(loadDesign("paper5"));
    std::mt19937_64 rng(2024);
    for (int trial = 0; trial < 200; ++trial) {
        IdealObjective objective(response, randomPhases(rng, 5));
        const AlignmentResult r = alignFast(objective, FastOptions{});
        ASSERT_FALSE(r.aborted);
        EXPECT_LE(objective.phaseErrorRad(), 0.02) << "trial " << trial;
        EXPECT_LE(r.reads, 250) << "trial " << trial;
        EXPECT_EQ(r.reads, objective.readCount());
        EXPECT_EQ(r.codes, objective.codes());
    }
}

TEST(FastIdeal, ConvergesFromTheAppendixStart) {
    // The paper's Appendix example start.
    const FilterResponse response(loadDesign("paper5"));
    IdealObjective objective(response, {-1.43, 1.56, -0.83, 0.34, 1.7});
    const AlignmentResult r = alignFast(objective, FastOptions{});
    EXPECT_LE(objective.phaseErrorRad(), 0.02);
    EXPECT_NEAR(r.finalReading.drop, objective.alignedDropPower(), 1e-4 * objective.alignedDropPower());
    ASSERT_GE(r.stages.size(), 3u);
    EXPECT_EQ(r.stages.front().stage, "through-pass");
}

TEST(FastHardware, KnownAnswerChipsEndOnResonance) {
    // No crosstalk, no noise: the offsets fix the answer, every ring must end on
    // resonance within what the 8-bit grid allows. The outer rings are coupled
    // hard to their buses, so their resonances are broad: 0.1 rad on ring 1
    // costs only ~0.02 dB of drop, which is all the polish can see.
    const FilterDesign design = loadDesign("paper5");
    for (std::uint64_t seed : {3u, 8u, 21u, 34u, 55u}) {
        ChipSpec spec = randomChip(seed, design);
        spec.crosstalk = Eigen::MatrixXd::Identity(5, 5);
        spec.detector.noiseFraction = 0;
        ChipStation station(spec, 1550.0, seed);
        const AlignmentResult r = alignFast(station, FastOptions{});
        const SimulatedChip& chip = *station.simulatedChip();
        const std::vector<double> phases = chip.ringPhasesRad(1550.0, r.codes);
        for (int i = 0; i < 5; ++i) {
            // inner rings: the grid's step plus what the pass's crosstalk
            // guess (ThroughPass::neighbourCrosstalkGuess) leaves on a chip
            // that has none, which the polish's single-code steps do not
            // fully take out
            const double limitRad = (i == 0 || i == 4) ? 0.15 : 0.12;
            EXPECT_LT(std::fabs(wrapPhase(phases[i])), limitRad) << "seed " << seed << " ring " << i;
        }
        EXPECT_LT(chip.dropShortfallDb(1550.0, r.codes), 0.1) << "seed " << seed;
    }
}

TEST(FastHardware, AlignsMostRandomChipsWithinTheirReadBudget) {
    // Noise, crosstalk, 8-bit codes: every chip within the study's 0.2 dB
    // (bench_fast and `ringalign study` give the rate on 10,000).
    StudyOptions options;
    options.method = AlignmentMethod::Fast;
    options.mode = StudyMode::Hardware;
    options.seed = 77;
    int aligned = 0;
    const int trials = 40;
    std::vector<long> reads;
    for (int trial = 0; trial < trials; ++trial) {
        const StudyTrial t = runStudyTrial(options, trial);
        if (t.success) ++aligned;
        reads.push_back(t.reads);
        // one run, or up to three when they take hard paths (FastOptions::Retry::afterReadsPerRing)
        EXPECT_LE(t.reads, 2500) << "trial " << trial;
    }
    EXPECT_EQ(aligned, trials);
    std::nth_element(reads.begin(), reads.begin() + trials / 2, reads.end());
    // 401 here since the wide line holds the neighbours (at most 400 before): the
    // slopes it measures are right, and the stages after it read a little
    // more (docs/fast-method.md#drop-cycles)
    EXPECT_LE(reads[trials / 2], 410);
}

TEST(FastHardware, HardPathRunsAgainFromTheSecondHomeAndKeepsTheBetter) {
    // Seed 2, trial 359 of the hardware study: the first attempt ends 6 dB
    // short of the aligned drop in a state its stages do not leave; from the
    // second home the pass takes another path. (Found by searching the
    // study's trials whenever the pass changes: any trapped trial will do.)
    const std::uint64_t seed = trialSeed(2, 359);
    const ChipSpec spec = randomChip(seed, loadDesign("paper5"));
    FastOptions once;
    once.retry.afterReadsPerRing = 0;
    ChipStation first(spec, 1550.0, seed ^ 0x5EEDULL);
    const AlignmentResult trapped = alignFast(first, once);
    EXPECT_GT(first.simulatedChip()->dropShortfallDb(1550.0, trapped.codes), 0.2) << "no longer a hard case: pick another";

    ChipStation station(spec, 1550.0, seed ^ 0x5EEDULL);
    const AlignmentResult r = alignFast(station, FastOptions{});
    EXPECT_LT(station.simulatedChip()->dropShortfallDb(1550.0, r.codes), 0.2);
    bool retried = false;
    for (const StageSummary& stage : r.stages) retried = retried || stage.stage == "retry through-pass";
    EXPECT_TRUE(retried);
    EXPECT_EQ(r.codes, station.codes());
    EXPECT_GE(r.finalReading.drop, trapped.finalReading.drop);
}

TEST(FastHardware, AnAttemptThatAlignedIsNotRetried) {
    // Seed 31, trial 10 of a 6-8 ring random-design study: the first attempt
    // needs more than Retry::afterReadsPerRing after the pass, yet ends
    // aligned. With the design known its line widths say so and it stands;
    // without the check the run pays for both retries. (Found by listing the
    // study's trials: any aligned first attempt over the budget will do.)
    StudyOptions options = fastRandomDesignStudy(StudyMode::Hardware, 6, 8, 31);
    const StudyTrial checked = runStudyTrial(options, 10);
    options.fast.retry.widthRatio = 0;
    const StudyTrial unchecked = runStudyTrial(options, 10);
    auto has = [](const StudyTrial& t, const std::string& prefix) {
        for (const StageSummary& s : t.stages)
            if (s.stage.rfind(prefix, 0) == 0) return true;
        return false;
    };
    ASSERT_TRUE(has(unchecked, "retry")) << "no longer over the retry budget: pick another trial";
    EXPECT_TRUE(unchecked.success);
    EXPECT_TRUE(has(checked, "aligned-check"));
    EXPECT_FALSE(has(checked, "retry"));
    EXPECT_TRUE(checked.success);
    EXPECT_LT(checked.reads, unchecked.reads / 2);
}

TEST(FastHardware, AnAttemptLeftOffTargetIsStillRetried) {
    // The trapped chip of HardPathRunsAgainFromTheSecondHomeAndKeepsTheBetter,
    // with its design given: the check must not take a trapped state for an aligned one.
    const std::uint64_t seed = trialSeed(2, 359);
    const FilterDesign design = loadDesign("paper5");
    FastOptions options;
    options.model.design = design;
    ChipStation station(randomChip(seed, design), 1550.0, seed ^ 0x5EEDULL);
    const AlignmentResult r = alignFast(station, options);
    bool retried = false;
    for (const StageSummary& stage : r.stages) retried = retried || stage.stage == "retry through-pass";
    EXPECT_TRUE(retried);
    EXPECT_LT(station.simulatedChip()->dropShortfallDb(1550.0, r.codes), 0.2);
}

TEST(FastHardware, CodesStayInRange) {
    const FilterDesign design = loadDesign("paper5");
    for (std::uint64_t seed : {1u, 2u, 3u, 4u}) {
        ChipStation station(randomChip(seed, design), 1550.0, seed);
        RecordingObjective recording(station);
        const AlignmentResult r = alignFast(recording, FastOptions{});
        EXPECT_GE(recording.lowest, 0.0);
        EXPECT_LE(recording.highest, station.codeMax());
        for (double c : r.codes) {
            EXPECT_GE(c, 0.0);
            EXPECT_LE(c, station.codeMax());
            EXPECT_EQ(c, std::round(c));
        }
    }
}

TEST(FastHardware, AbortStopsBetweenReadsWithTheBestSettings) {
    const FilterDesign design = loadDesign("paper5");
    ChipStation station(randomChip(9, design), 1550.0, 9);
    double bestDrop = -1;
    std::vector<double> bestCodes;
    station.setReadObserver([&](const std::string&, const std::vector<double>& codes, const Reading& r) {
        if (r.drop > bestDrop) {
            bestDrop = r.drop;
            bestCodes = codes;
        }
        if (station.readCount() == 150) station.requestAbort();
    });
    const AlignmentResult r = alignFast(station, FastOptions{});
    EXPECT_TRUE(r.aborted);
    EXPECT_EQ(r.reads, 150);
    EXPECT_EQ(station.readCount(), 150);
    EXPECT_EQ(r.codes, bestCodes);
    EXPECT_EQ(station.codes(), bestCodes);
    EXPECT_DOUBLE_EQ(r.finalReading.drop, bestDrop);
}

TEST(FastHardware, SessionParametersRecordTheFastSettings) {
    AlignmentOptions o;
    o.method = AlignmentMethod::Fast;
    o.fast.retry.afterReadsPerRing = 0;
    o.fast.retry.homeDriveFractions = {0.3};
    o.fast.through.homeDriveFraction = 0.5;
    const auto p = alignmentParametersJson(o);
    EXPECT_EQ(p["method"], "fast");
    EXPECT_FALSE(p.contains("paper"));
    EXPECT_EQ(p["fast"]["retry_after_reads_per_ring"], 0);
    ASSERT_EQ(p["fast"]["retry_home_drive_fractions"].size(), 1u);
    EXPECT_DOUBLE_EQ(p["fast"]["retry_home_drive_fractions"][0].get<double>(), 0.3);
    EXPECT_DOUBLE_EQ(p["fast"]["home_drive_fraction"].get<double>(), 0.5);
}

// The first (wide) drop cycle fits each heater's slope along its whole range.
// Without its neighbours taken back by their crosstalk they drift along that
// line and the fit comes out low (on paper5 chips with 5 % nearest-neighbour
// crosstalk 15 % at the median); with them held, 2.4 %.
TEST(FastHardware, WideLineMeasuresEachHeatersSlopeDespiteCrosstalk) {
    const FilterDesign design = loadDesign("paper5");
    std::vector<double> errors[2];
    for (int compensated = 0; compensated < 2; ++compensated)
        for (std::uint64_t seed = 1; seed <= 6; ++seed) {
            ChipSpec spec = randomChip(seed, design);
            setNearestNeighbourCrosstalk(spec, 0.05);
            ChipStation station(spec, 1550.0, seed);
            FastOptions options;
            options.model.design = design;
            options.cycles.compensateWideLine = compensated == 1;
            const AlignmentResult r = alignFast(station, options);
            ASSERT_EQ(r.fullScalePhaseRad.size(), 5u);
            for (int i = 0; i < 5; ++i) {
                const double truth = 2 * M_PI * std::pow(spec.vMax / spec.v2piV[i], 2);
                errors[compensated].push_back(std::fabs(r.fullScalePhaseRad[i] / truth - 1));
            }
        }
    for (std::vector<double>& e : errors) std::sort(e.begin(), e.end());
    const double without = errors[0][errors[0].size() / 2], with = errors[1][errors[1].size() / 2];
    std::printf("median slope error: %.1f %% with the neighbours drifting, %.1f %% held (worst %.1f %%)\n",
                100 * without, 100 * with, 100 * errors[1].back());
    EXPECT_LT(with, 0.03);
    EXPECT_GT(without, 2 * with);
}
