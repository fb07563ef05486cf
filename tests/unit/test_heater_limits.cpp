// Why an alignment cannot succeed under a heater voltage limit: the rings the
// limit keeps from resonance, named from the heater calibration, and none
// when the limit is not what stopped the run.
#include <gtest/gtest.h>

#include <cmath>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "heater_limits.hpp"

using namespace ringalign;

namespace {

// Three heaters of 1.2 FSR at 3 V (v2pi 3 / sqrt(1.2) V) on a 255-code DAC, a 2 V
// limit leaving 53 % of an FSR; the run left them at these codes.
HeaterLimitInputs threeRings(std::vector<int> codes, double limitV = 2.0) {
    HeaterLimitInputs in;
    in.calibration.v2piV.assign(3, 3.0 / std::sqrt(1.2));
    in.limitV = limitV;
    in.codeStepV = 3.0 / 255;
    for (int c : codes) in.voltagesV.push_back(c * in.codeStepV);
    return in;
}

AlignmentRunOptions fastRun(double targetNm) {
    AlignmentRunOptions o;
    o.targetNm = targetNm;
    o.alignment.method = AlignmentMethod::Fast;
    o.spectrumBefore = false;
    o.spectrumPoints = 601;
    return o;
}

}  // namespace

TEST(HeaterLimits, NamesTheRingsPressedAgainstALimitThatLeavesLessThanAnFsr) {
    // the limit's top code is floor(2/3 * 255) = 170
    const std::vector<HeaterLimit> limits = heaterLimits(threeRings({170, 80, 0}));
    ASSERT_EQ(limits.size(), 2u);  // ring 2 sits inside its range: not the limit's doing
    EXPECT_EQ(limits[0].ring, 0);
    EXPECT_TRUE(limits[0].atLimit);
    EXPECT_EQ(limits[1].ring, 2);
    EXPECT_FALSE(limits[1].atLimit);
    EXPECT_NEAR(limits[0].fsrFractionLeft, 1.2 * 4.0 / 9.0, 1e-12);
    EXPECT_NEAR(limits[0].fullFsrV, 3.0 / std::sqrt(1.2), 1e-12);  // (V / 3)^2 * 1.2 = 1
    EXPECT_EQ(limits[0].toJson()["ring"], 1);
    EXPECT_NE(limits[0].message().find("ring 1"), std::string::npos);
    EXPECT_NE(limits[0].message().find("2.00 V limit"), std::string::npos);
}

TEST(HeaterLimits, AnEfficiencyThatWasNotPinnedMakesTheFiguresApproximate) {
    HeaterLimitInputs in = threeRings({170, 170, 170});
    in.calibration.v2piBasis = {V2piBasis::Measured, V2piBasis::AtBound, V2piBasis::Borrowed};
    const std::vector<HeaterLimit> limits = heaterLimits(in);
    ASSERT_EQ(limits.size(), 3u);
    EXPECT_EQ(limits[0].basis, V2piBasis::Measured);
    // an estimate without an uncertainty (fast's, on the way in) is approximate, whatever its basis
    EXPECT_NE(limits[0].message().find("about 53 % of an FSR"), std::string::npos) << limits[0].message();
    EXPECT_TRUE(limits[0].toJson()["full_fsr_uncertainty_v"].is_null());
    EXPECT_EQ(limits[0].toJson()["v2pi_basis"], "measured");
    EXPECT_EQ(limits[1].toJson()["v2pi_basis"], "at_bound");
    EXPECT_NE(limits[1].message().find("about 53 % of an FSR"), std::string::npos) << limits[1].message();
    EXPECT_NE(limits[1].message().find("end of the range it searched"), std::string::npos);
    EXPECT_EQ(limits[2].toJson()["v2pi_basis"], "borrowed");
    EXPECT_NE(limits[2].message().find("not measured"), std::string::npos) << limits[2].message();

    // a measured calibration's uncertainty goes with the figures: the fraction (limit / v2pi)^2
    // has twice the v2pi's relative error (0.1 / 2.74 V: 3.7 %, of 53 %: 4 points)
    in.calibration.v2piUncertaintyV.assign(3, 0.1);
    const HeaterLimit measured = heaterLimits(in).front();
    EXPECT_NEAR(measured.fullFsrUncertaintyV, 0.1, 1e-12);
    EXPECT_NE(measured.message().find("53 \u00b1 4 % of an FSR"), std::string::npos) << measured.message();
    EXPECT_NE(measured.message().find("2.74 \u00b1 0.10 V"), std::string::npos) << measured.message();
    EXPECT_DOUBLE_EQ(measured.toJson()["full_fsr_uncertainty_v"].get<double>(), 0.1);
}

TEST(HeaterLimits, NoneWhenTheLimitLeavesAWholeFsrOrNothingIsKnown) {
    // at 2.9 V (top code 246) the heaters reach (2.9 / 3)^2 * 1.2 = 1.12 FSR: pressed at either
    // end, their resonance is still within reach
    EXPECT_TRUE(heaterLimits(threeRings({246, 245, 1}, 2.9)).empty());
    // the same ends under 2.0 V are named: the whole FSR is what decides
    EXPECT_EQ(heaterLimits(threeRings({170, 169, 1})).size(), 3u);
    EXPECT_TRUE(heaterLimits(threeRings({168, 2, 120})).empty());  // two codes off either end: inside
    HeaterLimitInputs in = threeRings({170, 170, 170});
    in.calibration = Calibration{};  // a method without heater estimates (paper)
    EXPECT_TRUE(heaterLimits(in).empty());
}

TEST(HeaterLimits, AlignmentUnderALowLimitSaysWhichRingAndTheVoltageItNeeds) {
    ChipSpec spec = randomChip(11, loadDesign("paper5"));
    ChipStation station(spec, 1550.6, 1);
    station.setVoltageLimitV(2.0);
    const AlignmentRun run = runAlignment(station, fastRun(1550.6));
    ASSERT_FALSE(run.success);
    ASSERT_FALSE(run.limits.empty()) << run.toJson().dump();
    EXPECT_TRUE(run.toJson().contains("limits"));
    const SimulatedChip& chip = *station.simulatedChip();
    for (const HeaterLimit& l : run.limits) {
        const int i = l.ring;
        // against the truth: the limit leaves that ring less than an FSR (fast's estimate of how
        // much is rough when it saw under a period: within a factor of 1.6 here)
        const double trueFraction = std::pow(2.0 / spec.v2piV[i], 2);
        EXPECT_LT(trueFraction, 1.0);
        EXPECT_LT(l.fsrFractionLeft, 1.0);
        EXPECT_GT(l.fsrFractionLeft, trueFraction / 1.6) << "ring " << i + 1;
        EXPECT_GT(l.fullFsrV, 2.0);
        // what the run knew of this heater is said with the figure (the session keeps it too)
        ASSERT_EQ(run.calibration.v2piBasis.size(), spec.v2piV.size());
        EXPECT_EQ(l.basis, run.calibration.v2piBasis[i]);
        EXPECT_EQ(l.toJson()["v2pi_basis"], v2piBasisName(l.basis));
        // and its resonance, with the others where the run left them, is out of reach
        std::vector<double> codes = run.result.codes;
        bool reachable = false;
        for (int c = 0; c <= station.simulatedChip()->codeLimit(); ++c) {
            codes[i] = c;
            if (std::fabs(std::remainder(chip.ringPhasesRad(1550.6, codes)[i], 2 * M_PI)) < 0.05) reachable = true;
        }
        EXPECT_FALSE(reachable) << "ring " << i + 1;
    }
}

TEST(HeaterLimits, AChipThatAlignsGivesNoLimitsEntry) {
    ChipStation station(randomChip(11, loadDesign("paper5")), 1550.6, 1);
    const AlignmentRun run = runAlignment(station, fastRun(1550.6));
    EXPECT_TRUE(run.success);
    EXPECT_TRUE(run.limits.empty());
    EXPECT_FALSE(run.toJson().contains("limits"));
}
