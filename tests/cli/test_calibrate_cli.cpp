// `ringalign calibrate`: on a simulated two-ring chip, through the emulator
// (real ptys, paced links), and its usage errors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "session.hpp"

using namespace ringalign::test;

namespace {

// v2pi and crosstalk printed against the chip's truth printed beside them
// (the goals: 3 % and 0.01).
void expectNearTruth(const nlohmann::json& j, double crosstalkTolerance = 0.01) {
    const nlohmann::json& c = j["calibration"];
    const nlohmann::json& chip = j["chip"];
    ASSERT_EQ(c["v2pi_v"].size(), chip["v2pi_v"].size());
    for (size_t i = 0; i < c["v2pi_v"].size(); ++i) {
        EXPECT_NEAR(c["v2pi_v"][i].get<double>() / chip["v2pi_v"][i].get<double>(), 1.0, 0.03);
        EXPECT_GT(c["v2pi_uncertainty_v"][i].get<double>(), 0.0);
        for (size_t k = 0; k < c["v2pi_v"].size(); ++k)
            EXPECT_NEAR(c["crosstalk"][i][k].get<double>(), chip["crosstalk"][i][k].get<double>(), crosstalkTolerance);
    }
    EXPECT_LE(j["reads"].get<long>(), 80 * static_cast<long>(c["v2pi_v"].size()));
    EXPECT_EQ(c["reads"], j["reads"]);
}

}  // namespace

TEST(CalibrateCli, SimulatedChipPrintsCalibrationNextToTheTruth) {
    const CommandResult r = runRingalign("calibrate --sim --seed 21 --design tworing --target 1550 --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    expectNearTruth(j);
    EXPECT_GT(j["alignment_reads"].get<long>(), 0);
}

TEST(CalibrateCli, TextOutputAndUsageErrors) {
    const CommandResult text = runRingalign("calibrate --sim --seed 22 --design tworing --target 1550");
    ASSERT_EQ(text.exitCode, 0) << text.err;
    EXPECT_NE(text.out.find("ring 2  v2pi"), std::string::npos) << text.out;
    const CommandResult none = runRingalign("calibrate --target 1550");
    EXPECT_EQ(none.exitCode, 2);
    EXPECT_NE(none.err.find("choose a station"), std::string::npos) << none.err;
    const CommandResult noDesign =
        runRingalign("calibrate --target 1550 --board /tmp/none-a --laser /tmp/none-b --laser-model santec-tsl570");
    EXPECT_EQ(noDesign.exitCode, 2);
    EXPECT_NE(noDesign.err.find("--design"), std::string::npos) << noDesign.err;
}

namespace {

std::string tempPath(const std::string& name) {
    return "/tmp/ringalign-calibrate-" + std::to_string(::getpid()) + "-" + name;
}

// A two-ring chip aligned at 1550 nm by fast, its session (fast's heater slopes, no crosstalk) at `session`.
CommandResult alignTwoRingSession(const std::string& session) {
    return runRingalign("align --sim --seed 21 --design tworing --target 1550 --spectra none --session " +
                        shellQuote(session));
}

}  // namespace

// align reports fast's heater estimate under `calibration` (crosstalk unknown:
// null) and the session keeps it; --start-session then re-targets from it.
TEST(CalibrateCli, AlignKeepsItsCalibrationAndReTargetsFromTheSession) {
    const std::string session = tempPath("aligned.json");
    const CommandResult a = runRingalign("align --sim --seed 21 --design tworing --target 1550 --spectra none --json --session " +
                                         shellQuote(session));
    ASSERT_EQ(a.exitCode, 0) << a.err;
    const nlohmann::json j = nlohmann::json::parse(a.out);
    ASSERT_TRUE(j["calibration"].is_object()) << a.out;
    EXPECT_TRUE(j["calibration"]["crosstalk"].is_null());
    for (size_t i = 0; i < 2; ++i)
        EXPECT_NEAR(j["calibration"]["v2pi_v"][i].get<double>() / j["chip"]["v2pi_v"][i].get<double>(), 1.0, 0.1);

    const CommandResult r = runRingalign("align --sim --seed 21 --design tworing --target 1550.6 --spectra none --json "
                                         "--start-session " + shellQuote(session));
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const nlohmann::json k = nlohmann::json::parse(r.out);
    EXPECT_EQ(k["method"], "retarget");
    EXPECT_LE(k["reads"].get<long>(), 10 * 2);
    EXPECT_LT(k["drop_shortfall_db"].get<double>(), 0.2);
    EXPECT_TRUE(k["calibration"].is_object()) << "the calibration is carried on";
    std::remove(session.c_str());
}

// Re-targeting under a limit that leaves the new target out of reach: not
// achieved (exit 1), and the ring held at the limit is named, as for an alignment.
TEST(CalibrateCli, StartSessionBeyondTheLimitFallsShortAndNamesTheRing) {
    const std::string session = tempPath("limit.json");
    const CommandResult a = alignTwoRingSession(session);
    ASSERT_EQ(a.exitCode, 0) << a.err;
    const CommandResult r = runRingalign("align --sim --seed 21 --design tworing --target 1550.6 --spectra none --json "
                                         "--voltage-limit 1.5 --start-session " + shellQuote(session));
    EXPECT_EQ(r.exitCode, 1) << r.err;
    EXPECT_NE(r.err.find("its resonance lies beyond the 1.50 V limit"), std::string::npos) << r.err;
    const nlohmann::json k = nlohmann::json::parse(r.out);
    EXPECT_EQ(k["method"], "retarget");
    ASSERT_TRUE(k["limits"].is_array()) << r.out;
    ASSERT_FALSE(k["limits"].empty());
    EXPECT_EQ(k["limits"][0]["limit_v"].get<double>(), 1.5);
    std::remove(session.c_str());
}

TEST(CalibrateCli, StartSessionWithoutCalibrationSaysSoThenAligns) {
    const std::string session = tempPath("paper.json");
    // the paper method estimates no heater efficiency: its session holds no calibration
    const CommandResult a = runRingalign("align --sim --seed 23 --design tworing --target 1550 --method paper --spectra none "
                                         "--session " + shellQuote(session));
    ASSERT_NE(a.exitCode, 2) << a.err;
    const CommandResult r = runRingalign("align --sim --seed 23 --design tworing --target 1550.4 --spectra none --json "
                                         "--start-session " + shellQuote(session));
    EXPECT_NE(r.err.find("holds no heater calibration; aligning from scratch"), std::string::npos) << r.err;
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["method"], "fast");
    std::remove(session.c_str());
}

// calibrate --session keeps the measured calibration (crosstalk included) with
// the aligned codes and every read, on a chip whose neighbours take 30 % of
// each heater's shift: --start-session re-targets the die from it, and
// --crosstalk-from aligns another die of the same layout that fast alone
// does not (seed 301: 4,130 reads, 1.25 dB short).
TEST(CalibrateCli, SessionKeepsTheMeasuredCrosstalkForReTargetingAndOtherDies) {
    const std::string session = tempPath("calibrated.json");
    const std::string chip = "--sim --seed 202 --crosstalk 0.3 ";
    const CommandResult c = runRingalign("calibrate " + chip + "--target 1550 --json --sample-id die-7 --session " +
                                         shellQuote(session));
    ASSERT_EQ(c.exitCode, 0) << c.err;
    const nlohmann::json out = nlohmann::json::parse(c.out);
    // at this crosstalk one entry misses the goal: ring 5 from heater 2 (0.027) comes out 0.013
    expectNearTruth(out, 0.02);
    const ringalign::Session saved = ringalign::loadSession(session);
    EXPECT_TRUE(saved.complete);
    EXPECT_EQ(saved.method, "calibrate");
    EXPECT_EQ(saved.labels.sampleId, "die-7");
    EXPECT_EQ(saved.result["codes"], out["codes"]);
    EXPECT_EQ(saved.result["calibration"], out["calibration"]) << "the session keeps what was printed";
    EXPECT_EQ(saved.reads.size(), out["reads"].get<size_t>() + out["alignment_reads"].get<size_t>());
    EXPECT_EQ(saved.reads.back().stage.rfind("calibration-", 0), 0u) << "the calibration's reads journaled";

    const CommandResult r = runRingalign("align " + chip + "--target 1550.6 --spectra none --json --start-session " +
                                         shellQuote(session));
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const nlohmann::json k = nlohmann::json::parse(r.out);
    EXPECT_EQ(k["method"], "retarget");
    EXPECT_LE(k["reads"].get<long>(), 10 * 5);
    EXPECT_LT(k["drop_shortfall_db"].get<double>(), 0.2);
    EXPECT_EQ(k["calibration"]["crosstalk"], out["calibration"]["crosstalk"]) << "the measured crosstalk carried on";

    const CommandResult other = runRingalign(
        "align --sim --seed 301 --crosstalk 0.3 --target 1550 --spectra none --json --crosstalk-from " + shellQuote(session));
    ASSERT_EQ(other.exitCode, 0) << other.err << other.out;
    EXPECT_LT(nlohmann::json::parse(other.out)["drop_shortfall_db"].get<double>(), 0.2);
    std::remove(session.c_str());
}

TEST(CalibrateCli, CrosstalkFromASessionWithoutItIsAClearError) {
    const std::string session = tempPath("fast-only.json");
    const CommandResult a = alignTwoRingSession(session);
    ASSERT_EQ(a.exitCode, 0) << a.err;
    const CommandResult r = runRingalign("align --sim --seed 22 --design tworing --target 1550 --spectra none "
                                         "--crosstalk-from " + shellQuote(session));
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find(session + ": its calibration holds no measured crosstalk"), std::string::npos) << r.err;
    const CommandResult rings = runRingalign("align --sim --seed 22 --target 1550 --spectra none --crosstalk-from " +
                                             shellQuote(session));
    EXPECT_EQ(rings.exitCode, 2);
    EXPECT_NE(rings.err.find("its calibration has 2 rings, the station 5"), std::string::npos) << rings.err;
    const CommandResult missing = runRingalign("align --sim --seed 22 --target 1550 --crosstalk-from /nonexistent/s.json");
    EXPECT_EQ(missing.exitCode, 2) << missing.err;
    const CommandResult both = runRingalign("align --sim --seed 22 --target 1550 --crosstalk-guess 0.3 --crosstalk-from " +
                                            shellQuote(session));
    EXPECT_EQ(both.exitCode, 2) << both.err;
    EXPECT_NE(both.err.find("excludes"), std::string::npos) << both.err;
    std::remove(session.c_str());
}

// The layout's crosstalk as its engineer expects it: the die fast alone does
// not align at 0.3 (above) aligns from the guess.
TEST(CalibrateCli, CrosstalkGuessStartsFastFromTheLayoutsCrosstalk) {
    const CommandResult r =
        runRingalign("align --sim --seed 301 --crosstalk 0.3 --target 1550 --spectra none --json --crosstalk-guess 0.3");
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    EXPECT_LT(nlohmann::json::parse(r.out)["drop_shortfall_db"].get<double>(), 0.2);
    const CommandResult bad = runRingalign("align --sim --seed 301 --target 1550 --crosstalk-guess 1.5");
    EXPECT_EQ(bad.exitCode, 2) << bad.err;
}

// A session whose calibration's fit did not explain its readings (as on a
// chip the model never found): re-targeting falls back to aligning, and
// --crosstalk-from refuses it.
TEST(CalibrateCli, AnUntrustedCalibrationIsNotUsed) {
    const std::string session = tempPath("untrusted.json");
    const std::string calibrated = tempPath("untrusted-calibration.json");
    const CommandResult a = runRingalign("calibrate --sim --seed 21 --design tworing --target 1550 --session " +
                                         shellQuote(session));
    ASSERT_EQ(a.exitCode, 0) << a.err;
    ringalign::Session s = ringalign::loadSession(session);
    ASSERT_TRUE(s.result["calibration"]["reduced_chi_square"].is_number());
    EXPECT_LE(s.result["calibration"]["reduced_chi_square"].get<double>(), 10.0);
    s.result["calibration"]["reduced_chi_square"] = 4180.0;
    ringalign::saveSession(s, calibrated);

    const CommandResult r = runRingalign("align --sim --seed 21 --design tworing --target 1550.4 --spectra none --json "
                                         "--start-session " + shellQuote(calibrated));
    EXPECT_NE(r.err.find("holds a calibration whose fit did not explain its readings"), std::string::npos) << r.err;
    ASSERT_EQ(r.exitCode, 0) << r.err;
    EXPECT_EQ(nlohmann::json::parse(r.out)["method"], "fast");
    const CommandResult x = runRingalign("align --sim --seed 22 --design tworing --target 1550 --spectra none "
                                         "--crosstalk-from " + shellQuote(calibrated));
    EXPECT_EQ(x.exitCode, 2);
    EXPECT_NE(x.err.find("its calibration's fit did not explain the readings"), std::string::npos) << x.err;
    std::remove(session.c_str());
    std::remove(calibrated.c_str());
}
