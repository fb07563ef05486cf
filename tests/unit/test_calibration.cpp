// The calibration type (JSON, conversions) and measureCalibration against
// the truth of simulated chips with known crosstalk, none included, and its
// uncertainties. Two-ring chips keep the tests fast; bench_calibration runs
// the bigger designs.
#include <gtest/gtest.h>

#include <cmath>

#include "alignment_run.hpp"
#include "calibration.hpp"
#include "calibration_test_support.hpp"
#include "chip_station.hpp"
#include "error.hpp"
#include "paper_tables.hpp"
#include "random_design.hpp"
#include "retarget.hpp"

using namespace ringalign;
using namespace ringalign::test;

namespace {

struct Measured {
    ChipSpec chip;
    Calibration calibration;
};

Measured calibrate(std::uint64_t seed, double nearestCrosstalk, double noiseFraction = 0.001) {
    const FilterDesign design = loadDesign("tworing");
    ChipSpec chip = crosstalkChip(seed, design, nearestCrosstalk);
    chip.detector.noiseFraction = noiseFraction;
    ChipStation station(chip, design.lambda0Nm, seed + 17);
    station.setCodes(trulyAlignedCodes(chip, design.lambda0Nm));
    CalibrationOptions options;
    options.design = design;
    options.fullScaleV = station.voltageForCode(station.codeMax());
    return {chip, measureCalibration(station, options)};
}

}  // namespace

TEST(Calibration, JsonRoundTripAndUnknownCrosstalkIsNull) {
    Calibration c;
    c.v2piV = {2.1, 2.3};
    c.v2piUncertaintyV = {0.01, 0.02};
    c.crosstalk = Eigen::MatrixXd::Identity(2, 2);
    c.crosstalk(0, 1) = 0.3;
    c.crosstalkUncertainty = Eigen::MatrixXd::Constant(2, 2, 0.004);
    c.reads = 120;
    c.v2piBasis = {V2piBasis::Measured, V2piBasis::Borrowed};
    const Calibration back = calibrationFromJson(c.toJson(), "test");
    EXPECT_EQ(back.v2piV, c.v2piV);
    EXPECT_EQ(back.v2piBasis, c.v2piBasis);
    EXPECT_EQ(c.toJson()["v2pi_basis"][1], "borrowed");
    EXPECT_EQ(back.v2piUncertaintyV, c.v2piUncertaintyV);
    EXPECT_DOUBLE_EQ(back.crosstalk(0, 1), 0.3);
    EXPECT_EQ(back.reads, 120);
    EXPECT_TRUE(c.toJson()["reduced_chi_square"].is_null()) << "not from the fit";
    EXPECT_FALSE(c.fitRejected());
    c.reducedChiSquare = 4180.0;
    EXPECT_DOUBLE_EQ(calibrationFromJson(c.toJson(), "test").reducedChiSquare, 4180.0);
    EXPECT_TRUE(calibrationFromJson(c.toJson(), "test").fitRejected());
    nlohmann::json negative = c.toJson();
    negative["reduced_chi_square"] = -1;
    EXPECT_THROW(calibrationFromJson(negative, "test"), InputError);

    const Calibration slopesOnly = Calibration::fromFullScalePhase({4 * M_PI, 2 * M_PI}, 3.0);
    EXPECT_NEAR(slopesOnly.v2piV[0], 3.0 / std::sqrt(2.0), 1e-12);
    EXPECT_NEAR(slopesOnly.fullScalePhaseRad(3.0)[1], 2 * M_PI, 1e-12);
    const nlohmann::json j = slopesOnly.toJson();
    EXPECT_TRUE(j["crosstalk"].is_null());
    EXPECT_TRUE(j["v2pi_uncertainty_v"].is_null());
    EXPECT_TRUE(j["v2pi_basis"].is_null());  // not said: every one measured
    EXPECT_TRUE(calibrationFromJson(j, "test").v2piBasis.empty());
    EXPECT_FALSE(calibrationFromJson(j, "test").hasCrosstalk());
    // an older hold session's slopes, with the station's full-scale voltage
    const Calibration old = calibrationFromJson({{"full_scale_phase_rad", {4 * M_PI}}}, "old", 3.0);
    EXPECT_NEAR(old.v2piV[0], 3.0 / std::sqrt(2.0), 1e-12);
}

TEST(Calibration, BadJsonNamesTheField) {
    try {
        calibrationFromJson({{"v2pi_v", {2.0, -1.0}}}, "session.json");
        FAIL() << "accepted a negative v2pi";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("v2pi_v"), std::string::npos);
    }
    EXPECT_THROW(calibrationFromJson({{"v2pi_v", {2.0, 2.0}}, {"crosstalk", {{1.0, 0.2}}}}, "s"), InputError);
    try {
        calibrationFromJson({{"v2pi_v", {2.0, 2.0}}, {"v2pi_basis", {"measured", "guessed"}}}, "session.json");
        FAIL() << "accepted an unknown basis";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("v2pi_basis"), std::string::npos);
    }
    EXPECT_THROW(calibrationFromJson({{"v2pi_v", {2.0, 2.0}}, {"v2pi_basis", {"measured"}}}, "s"), InputError);
}

TEST(Calibration, ChipsWithoutCrosstalk) {
    for (std::uint64_t seed : {3u, 4u}) {
        const Measured m = calibrate(seed, 0.0);
        const int n = m.chip.ringCount();
        EXPECT_LE(m.calibration.reads, 80 * n);
        for (int i = 0; i < n; ++i) {
            EXPECT_NEAR(m.calibration.v2piV[i] / m.chip.v2piV[i], 1.0, 0.03) << "seed " << seed << " ring " << i;
            for (int j = 0; j < n; ++j)
                EXPECT_NEAR(m.calibration.crosstalk(i, j), m.chip.crosstalk(i, j), 0.01)
                    << "seed " << seed << " entry " << i << "," << j;
        }
    }
}

TEST(Calibration, ChipsWithStrongCrosstalk) {
    for (double nearest : {0.2, 0.5}) {
        const Measured m = calibrate(5, nearest);
        EXPECT_LE(m.calibration.reducedChiSquare, 3.0) << "the model explains the readings";
        EXPECT_FALSE(m.calibration.fitRejected());
        for (int i = 0; i < 2; ++i) {
            EXPECT_NEAR(m.calibration.v2piV[i] / m.chip.v2piV[i], 1.0, 0.03) << "crosstalk " << nearest;
            EXPECT_NEAR(m.calibration.crosstalk(i, 1 - i), nearest, 0.01) << "crosstalk " << nearest;
        }
    }
}

// paper5 with its crosstalk as drawn (2-5 % on the neighbours, under 1 %
// further), started from slopes 6 % off in alternate directions (fast's are
// within a few per cent at the median, 5-15 % on some rings): the joint fit
// alone holds a wrong slope with a crosstalk column and couplers that make up
// for it (here six crosstalk entries end more than 0.01 off); the per-heater
// slope search finds the chip (docs/calibration.md).
TEST(Calibration, FromSlopesAFewPerCentOffTheFitFindsTheChip) {
    const FilterDesign design = loadDesign("paper5");
    const std::uint64_t seed = 201;
    const ChipSpec chip = crosstalkChip(seed, design, -1);
    ChipStation station(chip, design.lambda0Nm, seed * 7 + 1);
    station.setCodes(trulyAlignedCodes(chip, design.lambda0Nm));
    CalibrationOptions options;
    options.design = design;
    options.fullScaleV = station.voltageForCode(station.codeMax());
    const int n = design.ringCount();
    for (int j = 0; j < n; ++j) {
        const double truth = 2 * M_PI * std::pow(options.fullScaleV / chip.v2piV[j], 2);
        options.fullScalePhaseGuessRad.push_back(truth * (j % 2 ? 0.94 : 1.06));
    }
    const Calibration c = measureCalibration(station, options);
    ASSERT_TRUE(c.hasCrosstalk());
    EXPECT_LE(c.reads, 80 * n);
    int beyondThreeSigma = 0;
    for (int i = 0; i < n; ++i) {
        EXPECT_NEAR(c.v2piV[i] / chip.v2piV[i], 1.0, 0.03) << "ring " << i;
        if (std::fabs(c.v2piV[i] - chip.v2piV[i]) > 3 * c.v2piUncertaintyV[i]) ++beyondThreeSigma;
        for (int j = 0; j < n; ++j) {
            if (i == j) continue;
            EXPECT_NEAR(c.crosstalk(i, j), chip.crosstalk(i, j), 0.01) << "entry " << i << "," << j;
            if (std::fabs(c.crosstalk(i, j) - chip.crosstalk(i, j)) > 3 * c.crosstalkUncertainty(i, j))
                ++beyondThreeSigma;
        }
    }
    EXPECT_LE(beyondThreeSigma, 2) << "of " << n * n << " estimates";  // ~1 in 370 by chance
}

// A five-ring random design at 0.3 crosstalk (seed 103 of bench_calibration):
// the fit once tried a loss at which a round trip passes nothing, and the
// filter model it built threw mid-fit. Such a step is outside the physical
// range like a coupler beyond 1, and is refused as one.
TEST(Calibration, TheFitNeverLeavesThePhysicalRange) {
    const RandomDesign d = randomDesign(7, 2, 6);
    const std::uint64_t seed = 103;
    const ChipSpec chip = crosstalkChip(seed, d.design, 0.3);
    ChipStation station(chip, d.design.lambda0Nm, seed * 7 + 1);
    CalibrationOptions o;
    o.design = d.design;
    o.fullScaleV = station.voltageForCode(station.codeMax());
    FastOptions fast;
    fast.model.design = d.design;
    o.fullScalePhaseGuessRad = alignFast(station, fast).fullScalePhaseRad;
    Calibration cal;
    ASSERT_NO_THROW(cal = measureCalibration(station, o));
    ASSERT_EQ(cal.ringCount(), d.design.ringCount());
    for (int i = 0; i < cal.ringCount(); ++i) {
        EXPECT_TRUE(std::isfinite(cal.v2piV[i]) && cal.v2piV[i] > 0) << "ring " << i;
        EXPECT_TRUE(std::isfinite(cal.v2piUncertaintyV[i])) << "ring " << i;
    }
    // the model never found this chip (fast does not align it first): its residuals say so
    EXPECT_TRUE(cal.fitRejected()) << "chi-square per degree of freedom " << cal.reducedChiSquare;
}

TEST(Calibration, TruthWithinThreeSigmaAndSigmaGrowsWithNoise) {
    double quietSigma = 0, noisySigma = 0;
    for (std::uint64_t seed : {11u, 12u, 13u}) {
        const Measured quiet = calibrate(seed, 0.1, 0.001);
        const Measured noisy = calibrate(seed, 0.1, 0.01);
        for (const Measured* m : {&quiet, &noisy})
            for (int i = 0; i < 2; ++i) {
                const double sigma = m->calibration.v2piUncertaintyV[i];
                EXPECT_GT(sigma, 0);
                EXPECT_LE(std::fabs(m->calibration.v2piV[i] - m->chip.v2piV[i]), 3 * sigma + 1e-4)
                    << "seed " << seed << " ring " << i;
                const double sx = m->calibration.crosstalkUncertainty(i, 1 - i);
                EXPECT_LE(std::fabs(m->calibration.crosstalk(i, 1 - i) - m->chip.crosstalk(i, 1 - i)), 3 * sx + 1e-4)
                    << "seed " << seed << " entry " << i;
            }
        for (int i = 0; i < 2; ++i) {
            quietSigma += quiet.calibration.v2piUncertaintyV[i];
            noisySigma += noisy.calibration.v2piUncertaintyV[i];
        }
    }
    EXPECT_GT(noisySigma, 3 * quietSigma);
}

TEST(Calibration, RefusesBadOptions) {
    const FilterDesign design = loadDesign("tworing");
    ChipStation station(randomChip(1, design), design.lambda0Nm);
    CalibrationOptions options;
    options.design = design;
    EXPECT_THROW(measureCalibration(station, options), InputError);  // no full-scale voltage
    options.fullScaleV = 3.0;
    options.design = loadDesign("paper5");
    EXPECT_THROW(measureCalibration(station, options), InputError);  // 5 rings for 2
}

// With the chip's own calibration, the predicted codes put the filter on the
// new target: the prediction is the physics, not the polish.
TEST(Retarget, PredictionThroughTheInverseCrosstalkLandsOnTheNewTarget) {
    const FilterDesign design = loadDesign("tworing");
    for (double nearest : {0.0, 0.4}) {
        const ChipSpec chip = crosstalkChip(41, design, nearest);
        const SimulatedChip sim(chip);
        RetargetOptions o;
        o.startCodes = trulyAlignedCodes(chip, 1550.0);
        ASSERT_FALSE(o.startCodes.empty());
        o.calibration.v2piV = chip.v2piV;
        o.calibration.crosstalk = chip.crosstalk;
        o.fromTargetNm = 1550.0;
        o.toTargetNm = 1550.5;
        o.design = design;
        o.fullScaleV = chip.vMax;
        const std::vector<double> codes = predictRetargetCodes(o, chip.codeMax(), chip.codeMax());
        EXPECT_LT(sim.dropShortfallDb(1550.5, codes), 0.5) << "crosstalk " << nearest;
        // without the crosstalk the prediction misses by what the neighbours add
        if (nearest > 0) {
            RetargetOptions blind = o;
            blind.calibration.crosstalk.resize(0, 0);
            const std::vector<double> off = predictRetargetCodes(blind, chip.codeMax(), chip.codeMax());
            EXPECT_GT(sim.dropShortfallDb(1550.5, off), sim.dropShortfallDb(1550.5, codes) + 0.5);
        }
    }
}

// Beyond 8 rings the periods are searched one ring at a time: a 10-ring
// filter moved across a third of its FSR still lands, and so does one not
// moved at all (its own codes back).
TEST(Retarget, PredictionLandsOnTenRings) {
    const FilterDesign design = randomDesign(5, 10, 10).design;
    ChipSpec chip = crosstalkChip(43, design, 0.0);  // no crosstalk: each ring's code alone
    chip.dacBits = 16;  // a narrow 10-ring line is finer than an 8-bit code
    const SimulatedChip sim(chip);
    const double fsrNm = design.lambda0Nm * design.lambda0Nm / (design.ng * design.ringLengthUm * 1e3);
    RetargetOptions o;
    o.fromTargetNm = design.lambda0Nm;
    const std::vector<double> offsets = sim.ringPhasesRad(o.fromTargetNm, std::vector<double>(10, 0.0));
    for (int i = 0; i < 10; ++i) {  // the least heat that puts ring i on resonance
        const double heatRad = std::fmod(std::fmod(-offsets[i], 2 * M_PI) + 2 * M_PI, 2 * M_PI);
        const double fullScaleRad = 2 * M_PI * std::pow(chip.vMax / chip.v2piV[i], 2);
        ASSERT_LT(heatRad, fullScaleRad) << "ring " << i << " out of range on this chip: pick another seed";
        o.startCodes.push_back(chip.codeMax() * std::sqrt(heatRad / fullScaleRad));
    }
    ASSERT_LT(sim.dropShortfallDb(o.fromTargetNm, o.startCodes), 0.5);
    o.calibration.v2piV = chip.v2piV;
    o.calibration.crosstalk = chip.crosstalk;
    o.design = design;
    o.fullScaleV = chip.vMax;
    o.toTargetNm = o.fromTargetNm;
    const std::vector<double> same = predictRetargetCodes(o, chip.codeMax(), chip.codeMax());
    for (size_t i = 0; i < same.size(); ++i) EXPECT_NEAR(same[i], o.startCodes[i], 1e-6) << "ring " << i;
    o.toTargetNm = o.fromTargetNm + fsrNm / 3;
    const std::vector<double> moved = predictRetargetCodes(o, chip.codeMax(), chip.codeMax());
    EXPECT_LT(sim.dropShortfallDb(o.toTargetNm, moved), 0.5);
}

// A limit that leaves the new target out of reach: the nearest setting,
// clamped into the range, not an error (the run falls short and says why).
TEST(Retarget, OutOfReachWithinTheLimitGivesTheNearestSettingInRange) {
    const FilterDesign design = loadDesign("tworing");
    const ChipSpec chip = crosstalkChip(41, design, 0.0);
    RetargetOptions o;
    o.startCodes = trulyAlignedCodes(chip, 1550.0);
    ASSERT_FALSE(o.startCodes.empty());
    o.calibration.v2piV = chip.v2piV;
    o.fromTargetNm = 1550.0;
    o.toTargetNm = 1550.5;
    o.design = design;
    o.fullScaleV = chip.vMax;
    const double limit = 0.2 * chip.codeMax();  // 20 % of full scale: 4 % of the heater's power
    const std::vector<double> codes = predictRetargetCodes(o, chip.codeMax(), limit);
    ASSERT_EQ(codes.size(), 2u);
    bool atAnEnd = false;
    for (double c : codes) {
        EXPECT_GE(c, 0.0);
        EXPECT_LE(c, limit + 1e-9);
        atAnEnd = atAnEnd || c <= 1e-9 || c >= limit - 1e-9;
    }
    EXPECT_TRUE(atAnEnd);
}

TEST(Retarget, TableThreeStepsReTargetWithinTenReadsPerRing) {
    PaperTablesOptions o;
    o.method = AlignmentMethod::Fast;
    o.repeatTrials = 1;
    o.spectrumPoints = 801;
    const PaperTables t = computePaperTables(o);
    ASSERT_EQ(t.table3.size(), 8u);
    EXPECT_TRUE(t.table3[0].success);
    // a step after an aligned one re-targets: within 10 N reads. Today 5 of the
    // 6 re-targeted steps align, each centred within 0.01 nm; the other ends
    // 0.24 dB low. (Before the common-mode centring 5 of 7, two of them
    // 0.04-0.05 nm off the target.)
    int retargeted = 0, aligned = 0;
    for (size_t k = 1; k < t.table3.size(); ++k) {
        if (!t.table3[k - 1].success) continue;
        ++retargeted;
        aligned += t.table3[k].success;
        EXPECT_LE(t.table3[k].reads, 10 * 5) << t.table3[k].label;
    }
    EXPECT_GE(retargeted, 4);
    EXPECT_GE(aligned, retargeted - 1);
    EXPECT_NE(t.toText().find("reads"), std::string::npos);
}

namespace {

// Counts what the calibration hands to whileNotReading, and any reading taken meanwhile.
class FitWatchingStation : public ChipStation {
public:
    using ChipStation::ChipStation;
    void whileNotReading(const std::function<void()>& work) override {
        ++handedOff;
        inside = true;
        work();
        inside = false;
    }
    Reading read() override {
        if (inside) ++readsInside;
        else ++readsOutside;
        return ChipStation::read();
    }
    int handedOff = 0;
    long readsInside = 0, readsOutside = 0;
    bool inside = false;
};

}  // namespace

// A station's watchdog must hear the host during the fit: the fit, and only the
// fit, runs as work that reads nothing (a board is pinged meanwhile).
TEST(Calibration, TheFitRunsAsWorkThatReadsNothing) {
    const FilterDesign design = loadDesign("tworing");
    const ChipSpec chip = crosstalkChip(41, design, 0.2);
    FitWatchingStation station(chip, design.lambda0Nm, 58);
    station.setCodes(trulyAlignedCodes(chip, design.lambda0Nm));
    CalibrationOptions options;
    options.design = design;
    options.fullScaleV = station.voltageForCode(station.codeMax());
    const Calibration c = measureCalibration(station, options);
    EXPECT_EQ(station.handedOff, 1);
    EXPECT_EQ(station.readsInside, 0);
    EXPECT_EQ(station.readsOutside, c.reads);  // every reading the calibration took came before the fit
    EXPECT_TRUE(c.hasCrosstalk());
}

// runAlignment with measureCalibration (what `calibrate` runs): aligned by
// fast, then measured, the heaters left at the aligned codes, and the run's
// calibration the measured one (crosstalk included) rather than fast's slopes.
TEST(Calibration, AnAlignmentRunMeasuresItAndLeavesTheFilterAligned) {
    const FilterDesign design = loadDesign("tworing");
    const ChipSpec chip = crosstalkChip(31, design, 0.3);
    ChipStation station(chip, design.lambda0Nm, 5);
    AlignmentRunOptions o;
    o.targetNm = design.lambda0Nm;
    o.alignment.fast.model.design = design;
    o.spectrumBefore = o.spectrumAfter = false;
    o.measureCalibration = CalibrationOptions{};
    o.measureCalibration->design = design;
    const AlignmentRun run = runAlignment(station, o);
    EXPECT_EQ(run.method, "calibrate");
    EXPECT_TRUE(run.success);
    ASSERT_TRUE(run.calibration.hasCrosstalk());
    EXPECT_NEAR(run.calibration.crosstalk(0, 1), chip.crosstalk(0, 1), 0.01);
    EXPECT_NEAR(run.calibration.v2piV[1] / chip.v2piV[1], 1.0, 0.03);
    EXPECT_EQ(station.readCount(), run.result.reads + run.calibration.reads);
    EXPECT_EQ(station.codes(), run.result.codes) << "left aligned";
    EXPECT_TRUE(station.alignedWithin(0.2));

    o.retarget = RetargetOptions{};
    EXPECT_THROW(runAlignment(station, o), InputError);
}

TEST(Calibration, MedianCrosstalkOntoTheRingBefore) {
    Calibration c;
    c.v2piV = {2.0, 2.0, 2.0, 2.0};
    EXPECT_TRUE(std::isnan(c.medianCrosstalkOntoRingBefore())) << "no crosstalk measured";
    c.crosstalk = Eigen::MatrixXd::Identity(4, 4);
    c.crosstalk(0, 1) = 0.3;  // heater 2 onto ring 1
    c.crosstalk(1, 2) = 0.5;
    c.crosstalk(2, 3) = 0.1;
    c.crosstalk(1, 0) = 0.9;  // onto the ring after: not what the pass compensates
    EXPECT_DOUBLE_EQ(c.medianCrosstalkOntoRingBefore(), 0.3);
    c.v2piV = {2.0};
    c.crosstalk = Eigen::MatrixXd::Identity(1, 1);
    EXPECT_TRUE(std::isnan(c.medianCrosstalkOntoRingBefore())) << "one ring";
}
