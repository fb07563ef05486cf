// The model stage of `fast` (core/fast_model*.{hpp,cpp}): the fit recovers
// known offsets from an ideal objective's readings, the stage aligns random
// designs in a few reads per ring, and a wrong design is caught and left to
// the other stages; a run that ends off the design's drop fits again.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "chip.hpp"
#include "error.hpp"
#include "fast_run.hpp"
#include "ideal_objective.hpp"
#include "filter_synthesis.hpp"
#include "random_design.hpp"

#include "fast_test_support.hpp"

using namespace ringalign;
using namespace ringalign::fast_detail;
using ringalign::test::randomPhases;
using ringalign::test::fastRandomDesignStudy;
using ringalign::test::StageBench;

namespace {


FilterDesign designOf(int rings, std::uint64_t seed) {
    RandomDesignRanges r;
    r.minRings = r.maxRings = rings;
    return randomDesign(seed, r).design;
}


// The through pass's readings of an ideal objective, as the model sees them.
std::vector<ModelObservation> passReadings(IdealObjective& objective) {
    std::vector<ModelObservation> obs;
    objective.setReadObserver([&](const std::string&, const std::vector<double>& codes, const Reading& r) {
        ModelObservation o;
        for (double c : codes) o.drive.push_back(c / objective.codeMax());
        o.reading = r;
        obs.push_back(o);
    });
    StageBench bench(objective, FastOptions{});
    bench.run.throughPass();
    objective.setReadObserver(nullptr);
    return obs;
}

}  // namespace

class FastModelFit : public ::testing::TestWithParam<int> {};

TEST_P(FastModelFit, RecoversKnownOffsetsFromTheThroughPassReadings) {
    const int n = GetParam();
    const FilterDesign design = designOf(n, 11 + n);
    const FilterResponse response(design);
    std::mt19937_64 rng(5 + n);
    const std::vector<double> truth = randomPhases(rng, n);
    IdealObjective objective(response, truth);
    const std::vector<ModelObservation> obs = passReadings(objective);
    ASSERT_GE(static_cast<int>(obs.size()), n + 1);

    const FilterModel model(design);
    ModelParameters start;
    start.offsetRad = randomPhases(rng, n);  // nowhere near the answer
    start.slopeRad.assign(n, 2 * M_PI);
    ModelFitConfig config;
    config.dropFloor = 1e-6 * response.alignedDropPower();
    config.targetRms = 1e-7;
    const ModelFit fit = fitFromStarts(model, obs, start, config, 24, 99);
    EXPECT_LT(fit.rms, 1e-6);
    for (int i = 0; i < n; ++i) EXPECT_NEAR(wrapPhase(fit.parameters.offsetRad[i] - truth[i]), 0.0, 1e-5) << i;
}

INSTANTIATE_TEST_SUITE_P(Rings, FastModelFit, ::testing::Values(3, 6, 12));

TEST(FastModel, StageAlignsRandomDesignsInAFewReadsPerRing) {
    for (int n : {4, 9}) {
        const FilterDesign design = designOf(n, 300 + n);
        const FilterResponse response(design);
        std::mt19937_64 rng(n);
        for (int trial = 0; trial < 3; ++trial) {
            IdealObjective objective(response, randomPhases(rng, n));
            FastOptions options;
            options.model.design = design;
            const AlignmentResult r = alignFast(objective, options);
            EXPECT_LT(objective.phaseErrorRad(), 1e-4) << n << " rings, trial " << trial;
            EXPECT_LE(r.reads, 25 * n);
            const bool modelled = std::any_of(r.stages.begin(), r.stages.end(),
                                              [](const StageSummary& s) { return s.stage == "model"; });
            EXPECT_TRUE(modelled);
        }
    }
}

TEST(FastModel, ARunThatEndsOffTheDesignsDropFitsAgainOnAllItsReadings) {
    // A model stage without random starts and with one round leaves these
    // designs' readings unexplained (seed 3 of a 4-6-ring random-design
    // study), and the stages after it end off resonance: trial 8 (flat) with
    // the drop below the design's aligned drop, trial 18 (rippled) above it.
    // The same fit on every reading the run took finds the offsets.
    StudyOptions options = fastRandomDesignStudy(StudyMode::Ideal, 4, 6, 3);
    options.fast.model.randomStartsPerRing = 0;
    options.fast.model.rounds = 1;
    for (const auto& [trial, endsAbove] : {std::pair{8, false}, std::pair{18, true}}) {
        options.fast.model.refitWhenOffDesign = false;
        const StudyTrial without = runStudyTrial(options, trial);
        ASSERT_FALSE(without.success) << "trial " << trial << ": the crippled stage aligns it now, pick another";
        const FilterDesign design = randomDesign(trialDesignSeed(options.seed, trial), options.designRanges).design;
        const double endedOverAligned = without.stages.back().readingAtEnd.drop / FilterResponse(design).alignedDropPower();
        EXPECT_EQ(endedOverAligned > 1, endsAbove) << "trial " << trial << ": " << endedOverAligned;

        options.fast.model.refitWhenOffDesign = true;
        const StudyTrial with = runStudyTrial(options, trial);
        EXPECT_TRUE(with.success) << "trial " << trial;
        EXPECT_LT(with.phaseErrorRad, 1e-4) << "trial " << trial;
        ASSERT_FALSE(with.stages.empty());
        EXPECT_EQ(with.stages.back().stage, "refit model") << "trial " << trial;
        EXPECT_LE(with.reads, without.reads + 1) << "trial " << trial << ": explained at once, one jump, one read";
    }
}

TEST(FastModel, EvenOrderChebyshevAlignsAtZeroPhaseNotAtItsDropMaximum) {
    DesignSpec spec;
    spec.rings = 4;
    spec.response = ResponseShape::Chebyshev;
    spec.rippleDb = 0.3;
    spec.bandwidth3dbNm = 0.8;
    spec.fsrNm = 8.0;
    const SynthesisResult s = synthesizeDesign(spec);
    ASSERT_TRUE(s.met) << s.reason;
    const FilterResponse response(s.design);
    std::mt19937_64 rng(4);
    IdealObjective objective(response, randomPhases(rng, 4));
    FastOptions options;
    options.model.design = s.design;
    alignFast(objective, options);
    EXPECT_LT(objective.phaseErrorRad(), 1e-4);
}

TEST(FastModel, AWrongDesignIsCaughtAndTheOtherStagesAlign) {
    const FilterDesign truth = loadDesign("paper5");
    FilterDesign wrong = truth;
    for (size_t k = 1; k + 1 < wrong.kappa.size(); ++k) wrong.kappa[k] *= 0.6;  // not this filter
    const FilterResponse response(truth);
    std::mt19937_64 rng(8);
    IdealObjective objective(response, randomPhases(rng, 5));
    FastOptions options;
    options.model.design = wrong;
    options.model.rounds = 2;
    StageBench bench(objective, options);
    bench.run.throughPass();
    const std::vector<double> passCodes = bench.run.codes();
    EXPECT_FALSE(bench.run.modelStage());

    IdealObjective again(response, randomPhases(rng, 5));
    const AlignmentResult r = alignFast(again, options);
    EXPECT_LT(again.phaseErrorRad(), 0.02) << "the stages after the model stage still align";
    const bool cycled = std::any_of(r.stages.begin(), r.stages.end(),
                                    [](const StageSummary& s) { return s.stage == "joint-newton"; });
    EXPECT_TRUE(cycled);
}

TEST(FastModel, ADesignWithAnotherRingCountIsRejected) {
    const FilterResponse response(loadDesign("paper5"));
    IdealObjective objective(response, std::vector<double>(5, 0.0));
    FastOptions options;
    options.model.design = loadDesign("tworing");
    EXPECT_THROW(alignFast(objective, options), InputError);
    EXPECT_EQ(objective.readCount(), 0);
}

TEST(FastModel, HardwareModelPredictsASimulatedChipOfKnownParameters) {
    // a chip that differs from its design only as the model can say:
    // inner couplings scaled alike, loss scaled, equal neighbour crosstalk
    const FilterDesign design = loadDesign("paper5");
    const int n = design.ringCount();
    ChipSpec chip = randomChip(21, design);
    chip.design = design;
    for (int k = 1; k < n; ++k) chip.design.kappa[k] = design.kappa[k] * 0.85;
    chip.design.lossDbPerCm = design.lossDbPerCm * 0.6;
    chip.crosstalk = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i + 1 < n; ++i) chip.crosstalk(i, i + 1) = chip.crosstalk(i + 1, i) = 0.03;
    const SimulatedChip sim(chip);

    ModelParameters p;
    const std::vector<double> base = sim.ringPhasesRad(1550.0, std::vector<double>(n, 0.0));
    for (int i = 0; i < n; ++i) {
        p.offsetRad.push_back(base[i]);
        const double r = chip.vMax / chip.v2piV[i];
        p.slopeRad.push_back(2 * M_PI * r * r);  // phase per unit drive (code / codeMax)^2
    }
    p.innerKappaScale = 0.85;
    p.lossScale = 0.6;
    p.neighbourCrosstalk = 0.03;
    p.dropGain = chip.detector.dropVoltsPerTransmission();
    p.thruGain = chip.detector.thruVoltsPerTransmission();
    const FilterModel model(design);
    std::mt19937_64 rng(2);
    std::uniform_int_distribution<int> code(0, chip.codeMax());
    for (int trial = 0; trial < 20; ++trial) {
        std::vector<double> codes(n), drive(n);
        for (int i = 0; i < n; ++i) {
            codes[i] = code(rng);
            drive[i] = std::pow(codes[i] / chip.codeMax(), 2);
        }
        const Reading expected = sim.idealReading(1550.0, codes);
        const Reading predicted = model.predict(p, drive);
        EXPECT_NEAR(predicted.drop, expected.drop, 1e-9 * sim.alignedDropReadingV());
        EXPECT_NEAR(predicted.thru, expected.thru, 1e-9 * expected.thru + 1e-12);
    }
}
