// `ringalign hold --sim` and `align --sim --drift`, run as the real binary.
#include <gtest/gtest.h>

#include <cstdio>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "session.hpp"

using ringalign::test::runRingalign;
using ringalign::test::shellQuote;
using nlohmann::json;

TEST(HoldCommand, HoldsThroughARampWithTheIssuesKeys) {
    const std::string path = ::testing::TempDir() + "/cli_hold_session.json";
    std::remove(path.c_str());
    const auto r = runRingalign("hold --sim --chip C --target 1550.6 --drift ramp:1.0 --seconds 4 --json --session " +
                                shellQuote(path));
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const json j = json::parse(r.out);
    for (const char* key : {"seconds", "reads", "reads_per_second", "relocks", "fraction_within_0_2_db",
                            "fraction_within_0_5_db", "worst_shortfall_db", "temperature_change_k"})
        ASSERT_TRUE(j.contains(key)) << key;
    EXPECT_NEAR(j["seconds"].get<double>(), 4.0, 0.05);
    EXPECT_LE(j["reads_per_second"].get<double>(), 1100.0);
    EXPECT_GT(j["temperature_change_k"].get<double>(), 3.9);
    EXPECT_GE(j["fraction_within_0_5_db"].get<double>(), 0.95);
    // the demo wafer's design is known: its lock balances the edges only when due
    ASSERT_TRUE(j.contains("cycles") && j.contains("common_balances"));
    EXPECT_GT(j["cycles"].get<long>(), 10);
    EXPECT_LT(j["common_balances"].get<long>(), j["cycles"].get<long>());
    // the session journals every read: the alignment's, the calibration's and the lock's
    const ringalign::Session s = ringalign::loadSession(path);
    EXPECT_TRUE(s.complete);
    EXPECT_EQ(s.method, "hold");
    EXPECT_EQ(static_cast<long>(s.reads.size()), j["total_reads"].get<long>());
    EXPECT_GT(j["total_reads"].get<long>(), j["reads"].get<long>() + j["calibration_reads"].get<long>());
    EXPECT_EQ(s.reads.back().stage, "hold");
    EXPECT_GT(s.reads.back().timeS, j["seconds"].get<double>()) << "simulated time in the journal";
    EXPECT_LT(s.reads.back().timeS, j["seconds"].get<double>() + 1.0);

    // a second hold starts from the first one's codes and calibration: no alignment, no sweeps
    const auto again = runRingalign("hold --sim --chip C --target 1550.6 --seconds 1 --json --start-session " +
                                    shellQuote(path));
    ASSERT_EQ(again.exitCode, 0) << again.err;
    const json k = json::parse(again.out);
    EXPECT_FALSE(k["aligned_first"].get<bool>());
    EXPECT_EQ(k["calibration_reads"].get<long>(), 0);
    std::remove(path.c_str());
}

TEST(HoldCommand, BadDriftProfilesAreUsageErrors) {
    const auto r = runRingalign("hold --sim --target 1550.6 --drift sine:5");
    EXPECT_EQ(r.exitCode, 2);
    EXPECT_NE(r.err.find("'sine' takes 2 numbers"), std::string::npos) << r.err;
    const auto a = runRingalign("align --sim --target 1550.6 --drift wobble:1");
    EXPECT_EQ(a.exitCode, 2);
    EXPECT_NE(a.err.find("unknown profile 'wobble'"), std::string::npos) << a.err;
    const auto e = runRingalign("emulate --board /tmp/x --laser /tmp/y --drift ramp:");
    EXPECT_EQ(e.exitCode, 2);
    const auto missing = runRingalign("hold --target 1550.6");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("choose a station"), std::string::npos) << missing.err;
}

TEST(HoldCommand, AlignUnderDriftStillAligns) {
    const auto r = runRingalign("align --sim --chip C --target 1550.6 --drift ramp:1 --json");
    EXPECT_EQ(r.exitCode, 0) << r.err;
}
