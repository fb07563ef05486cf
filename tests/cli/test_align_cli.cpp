// `ringalign align --sim`, `study` and `tables`, run as the real binary.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "chip.hpp"
#include "cli_run.hpp"
#include "session.hpp"

using ringalign::test::runRingalign;
using ringalign::test::shellQuote;
using nlohmann::json;

TEST(AlignCommand, SimulatedDieAlignsWithTheIssuesKeys) {
    const auto r = runRingalign("align --target 1550.6 --sim --chip C --method paper --json");
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const json j = json::parse(r.out);
    for (const char* key : {"success", "reads", "seconds", "codes", "voltages_v", "metrics_before", "metrics_after",
                            "chip", "phase_error_rad"})
        ASSERT_TRUE(j.contains(key)) << key;
    for (const char* key : {"center_nm", "insertion_loss_db", "fsr_nm", "bw_1db_nm", "bw_3db_nm", "ripple_db",
                            "thru_extinction_db"}) {
        EXPECT_TRUE(j["metrics_before"].contains(key)) << key;
        EXPECT_TRUE(j["metrics_after"].contains(key)) << key;
    }
    EXPECT_TRUE(j["success"].get<bool>());
    EXPECT_GT(j["reads"].get<long>(), 10000);
    EXPECT_EQ(j["codes"].size(), 5u);
    for (const auto& v : j["voltages_v"]) EXPECT_LE(v.get<double>(), 3.0);
    EXPECT_NEAR(j["metrics_after"]["center_nm"].get<double>(), 1550.6, 0.05);
    EXPECT_GT(j["metrics_after"]["insertion_loss_db"].get<double>(), -2.5);
    EXPECT_LT(j["metrics_before"]["insertion_loss_db"].get<double>(), -8.0);
    // the chip JSON is the die, loadable by anyone
    const ringalign::ChipSpec chip = ringalign::chipFromJson(j["chip"].dump(), "output");
    EXPECT_EQ(ringalign::chipToJson(chip), ringalign::chipToJson(ringalign::demoDie("C")));
}

TEST(AlignCommand, ExitCodeFollowsSuccessForEitherMethod) {
    for (const char* method : {"paper", "fast"}) {
        const auto r = runRingalign(std::string("align --target 1548.8 --sim --chip B --json --method ") + method);
        ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << method << ": " << r.err;
        const json j = json::parse(r.out);
        EXPECT_EQ(r.exitCode == 0, j["success"].get<bool>()) << method;
        EXPECT_EQ(j["method"], method);
    }
}

TEST(AlignCommand, CrosstalkOptionSetsTheSimulatedChips) {
    const auto r = runRingalign("align --sim --seed 4 --target 1550 --crosstalk 0.25 --json");
    ASSERT_LE(r.exitCode, 1) << r.err;
    const json chip = json::parse(r.out)["chip"];
    EXPECT_DOUBLE_EQ(chip["crosstalk"][1][2].get<double>(), 0.25);
    EXPECT_DOUBLE_EQ(chip["crosstalk"][1][3].get<double>(), 0.0625);
    EXPECT_EQ(runRingalign("align --sim --target 1550 --crosstalk 1.5").exitCode, 2);
}

TEST(AlignCommand, SaysWhichRingAVoltageLimitKeepsFromResonance) {
    const auto limited = runRingalign("align --sim --seed 11 --target 1550.6 --voltage-limit 2.0 --json");
    EXPECT_EQ(limited.exitCode, 1) << limited.err;
    const json j = json::parse(limited.out);
    ASSERT_TRUE(j.contains("limits")) << limited.out;
    ASSERT_FALSE(j["limits"].empty());
    const json& l = j["limits"][0];
    EXPECT_EQ(l["limit_v"], 2.0);
    EXPECT_LT(l["fsr_fraction_left"].get<double>(), 1.0);
    EXPECT_GT(l["full_fsr_v"].get<double>(), 2.0);
    const std::string ring = "ring " + std::to_string(l["ring"].get<int>());
    EXPECT_NE(limited.err.find(ring + ": its resonance lies beyond the 2.00 V limit"), std::string::npos) << limited.err;
    // the same chip without the limit aligns and gives no reason
    const auto fine = runRingalign("align --sim --seed 11 --target 1550.6 --json");
    EXPECT_EQ(fine.exitCode, 0) << fine.err;
    EXPECT_FALSE(json::parse(fine.out).contains("limits"));
    EXPECT_EQ(fine.err.find("limit"), std::string::npos) << fine.err;
}

TEST(AlignCommand, ChipFileAndSeedForms) {
    const std::string path = ::testing::TempDir() + "/cli_chip.json";
    std::ofstream(path) << ringalign::chipToJson(ringalign::randomChip(17, ringalign::loadDesign("paper5")));
    auto r = runRingalign("align --target 1550 --sim --method paper --json --chip-file " + shellQuote(path));
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
    const json fromFile = json::parse(r.out);
    r = runRingalign("align --target 1550 --sim --method paper --json --seed 17");
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
    const json fromSeed = json::parse(r.out);
    EXPECT_EQ(fromFile["chip"], fromSeed["chip"]);
    EXPECT_EQ(fromFile["codes"], fromSeed["codes"]);  // same chip, same noise seed: same run
}

TEST(AlignCommand, BadArgumentsExitTwo) {
    const std::string bad = ::testing::TempDir() + "/cli_bad_chip.json";
    std::ofstream(bad) << R"({"kappa":[0.7,0.2,0.7],"ring_length_um":263.5,"neff":2.524,"ng":3.671,)"
                          R"("lambda0_nm":1550,"loss_db_per_cm":20,"phase_offset_rad":[0,0],"v2pi_v":[2.5],)"
                          R"("crosstalk":[[1,0],[0,1]],"dac_bits":8,"v_max":3})";
    const std::pair<std::string, std::string> cases[] = {
        {"align --sim --chip C", "--target"},
        {"align --target 1550 --sim --chip Z", "Z not in"},
        {"align --target 1550 --sim --chip C --method gradient", "gradient"},
        {"align --target 1550 --sim --chip C --seed 3", "excludes"},
        {"align --target 1550 --chip C", "--sim"},
        {"align --target abc --sim", "not a number"},
        {"align --target 1550 --sim --chip-file /nonexistent/chip.json", "cannot open"},
        {"align --target 1550 --sim --chip-file " + shellQuote(bad), "'v2pi_v'"},
    };
    for (const auto& [args, reason] : cases) {
        const auto r = runRingalign(args);
        EXPECT_EQ(r.exitCode, 2) << args;
        EXPECT_NE(r.err.find(reason), std::string::npos) << args << ": " << r.err;
        EXPECT_TRUE(r.out.empty()) << args;
    }
}

TEST(AlignCommand, SessionRecordsEveryRead) {
    const std::string path = ::testing::TempDir() + "/cli_session.json";
    std::remove(path.c_str());
    const auto r = runRingalign("align --target 1552 --sim --chip D --method paper --json --session " + shellQuote(path));
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
    const json j = json::parse(r.out);
    const ringalign::Session s = ringalign::loadSession(path);
    EXPECT_TRUE(s.complete);
    EXPECT_EQ(static_cast<long>(s.reads.size()), j["reads"].get<long>());
    EXPECT_EQ(s.method, "paper");
    EXPECT_DOUBLE_EQ(s.targetNm, 1552.0);
    EXPECT_EQ(s.reads.front().stage, "coordinate-descent");
    EXPECT_EQ(s.reads.back().stage, "nelder-mead");
    EXPECT_FALSE(s.chip.is_null());
    EXPECT_FALSE(s.spectrumAfter.empty());
    EXPECT_EQ(s.result["codes"], j["codes"]);

    const auto unwritable = runRingalign("align --target 1552 --sim --chip D --session /nonexistent/dir/s.json");
    EXPECT_EQ(unwritable.exitCode, 3) << unwritable.err;
    EXPECT_NE(unwritable.err.find("/nonexistent/dir"), std::string::npos) << unwritable.err;
}

TEST(StudyCommand, IdealPaperStudyJson) {
    const auto a = runRingalign("study --trials 16 --seed 3 --method paper --mode ideal --threads 2 --json");
    ASSERT_EQ(a.exitCode, 0) << a.err;
    json ja = json::parse(a.out);
    for (const char* key : {"trials", "success_rate", "reads_median", "reads_p95", "reads_max", "phase_error_median",
                            "phase_error_max", "seconds"})
        ASSERT_TRUE(ja.contains(key)) << key;
    EXPECT_EQ(ja["trials"], 16);
    EXPECT_EQ(ja["success_rate"], 1.0);
    const auto b = runRingalign("study --trials 16 --seed 3 --method paper --mode ideal --threads 1 --json");
    ASSERT_EQ(b.exitCode, 0) << b.err;
    json jb = json::parse(b.out);
    ja.erase("seconds");
    jb.erase("seconds");
    EXPECT_EQ(ja, jb);

    const auto crosstalk = runRingalign("study --trials 2 --mode hardware --method fast --threads 1 --crosstalk 0.1-0.3 --json");
    ASSERT_EQ(crosstalk.exitCode, 0) << crosstalk.err;
    EXPECT_EQ(json::parse(crosstalk.out)["crosstalk"], json({{"low", 0.1}, {"high", 0.3}}));
    for (const char* bad : {"--crosstalk 1.5 --mode hardware", "--crosstalk 0.3-0.1 --mode hardware",
                            "--crosstalk x --mode hardware", "--crosstalk 0.2 --mode ideal"}) {
        const auto r = runRingalign(std::string("study --trials 1 ") + bad);
        EXPECT_EQ(r.exitCode, 2) << bad;
        EXPECT_NE(r.err.find("--crosstalk"), std::string::npos) << r.err;
    }
    EXPECT_EQ(runRingalign("study --trials 5 --mode bogus").exitCode, 2);
    EXPECT_EQ(runRingalign("study --trials 0").exitCode, 2);
}

TEST(TablesCommand, PrintsTheThreeTables) {
    const auto r = runRingalign("tables --repeats 2 --json");
    ASSERT_EQ(r.exitCode, 0) << r.err;
    const json j = json::parse(r.out);
    EXPECT_EQ(j["table1"].size(), 4u);
    EXPECT_EQ(j["table2"]["trials"], 2);
    EXPECT_EQ(j["table3"]["rows"].size(), 8u);
    const auto text = runRingalign("tables --repeats 1");
    EXPECT_NE(text.out.find("TABLE I "), std::string::npos);
    EXPECT_NE(text.out.find("Chip D"), std::string::npos);
}
