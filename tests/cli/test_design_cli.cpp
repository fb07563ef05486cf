// `ringalign design` as a user runs it: the design file it writes, measured by
// `ringalign spectrum`, meets the specification; one that cannot be met says
// why. `study --designs random` reports its figures per order.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using nlohmann::json;
using ringalign::test::runRingalign;
using ringalign::test::shellQuote;

namespace {

json measured(const std::string& designFile) {
    const auto r = runRingalign("spectrum --json --design " + shellQuote(designFile));
    EXPECT_EQ(r.exitCode, 0) << r.err;
    return json::parse(r.out);
}

}  // namespace

TEST(DesignCommand, ButterworthFileMeetsItsSpecificationInSpectrum) {
    const std::string file = ::testing::TempDir() + "/cli_butterworth4.json";
    const auto r = runRingalign("design --rings 4 --response butterworth --bandwidth-nm 0.4 --fsr-nm 4 "
                                "--loss-db-per-cm 5 --output " + shellQuote(file));
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const json m = measured(file);
    EXPECT_NEAR(m["bw_3db_nm"].get<double>() / 0.4, 1.0, 0.05);
    EXPECT_LT(m["ripple_db"].get<double>(), 0.05);
    EXPECT_NEAR(m["fsr_nm"].get<double>() / 4.0, 1.0, 0.02);
}

TEST(DesignCommand, ChebyshevFileMeetsItsRippleAndBand) {
    const std::string file = ::testing::TempDir() + "/cli_chebyshev5.json";
    const auto r = runRingalign("design --rings 5 --response chebyshev --ripple-db 0.2 --bandwidth-nm 0.6 "
                                "--ring-length-um 120 --json --output " + shellQuote(file));
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json printed = json::parse(r.out);
    EXPECT_TRUE(printed["met"].get<bool>());
    const json m = measured(file);
    EXPECT_NEAR(m["bw_3db_nm"].get<double>() / 0.6, 1.0, 0.05);
    EXPECT_NEAR(m["ripple_db"].get<double>(), 0.2, 0.05);
    EXPECT_NEAR(m["fsr_nm"].get<double>(), printed["target_fsr_nm"].get<double>(), 0.02 * m["fsr_nm"].get<double>());
}

TEST(DesignCommand, ASpecificationThatCannotBeMetSaysWhy) {
    const std::string file = ::testing::TempDir() + "/cli_impossible.json";
    std::remove(file.c_str());
    const auto r = runRingalign("design --rings 3 --bandwidth-nm 3 --fsr-nm 4 --output " + shellQuote(file));
    EXPECT_EQ(r.exitCode, 1);
    EXPECT_NE(r.err.find("cannot be met"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("FSR"), std::string::npos) << r.err;
    EXPECT_EQ(std::fopen(file.c_str(), "r"), nullptr) << "no design file for an unmet spec";
}

TEST(DesignCommand, BadSpecificationsExitTwo) {
    for (const char* args : {"design --rings 4 --bandwidth-nm 0.4", "design --rings 4 --bandwidth-nm -1 --fsr-nm 4",
                             "design --rings 4 --bandwidth-nm 0.4 --fsr-nm 4 --ring-length-um 100",
                             "design --rings 4 --response elliptic --bandwidth-nm 0.4 --fsr-nm 4"}) {
        const auto r = runRingalign(args);
        EXPECT_EQ(r.exitCode, 2) << args << ": " << r.err;
        EXPECT_TRUE(r.out.empty()) << args;
    }
}

TEST(StudyCommand, RandomDesignsReportEachOrder) {
    const auto r = runRingalign("study --designs random --rings 2-3 --trials 12 --seed 5 --method fast --mode ideal "
                                "--threads 2 --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    ASSERT_TRUE(j["by_rings"].is_array());
    int trials = 0;
    for (const json& group : j["by_rings"]) {
        const int rings = group["rings"].get<int>();
        EXPECT_TRUE(rings == 2 || rings == 3) << rings;
        trials += group["trials"].get<int>();
    }
    EXPECT_EQ(trials, 12);
    EXPECT_GT(j["success_rate"].get<double>(), 0.5);
    EXPECT_EQ(runRingalign("study --designs random --rings 0-40 --trials 2").exitCode, 2);
    EXPECT_EQ(runRingalign("study --rings 2-4 --trials 2").exitCode, 2);  // --rings needs --designs random
}
