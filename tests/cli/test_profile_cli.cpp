// `--profile NAME|FILE` on align, hold and spectrum, run as the real binary:
// the station takes the profile's settings and the session records it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_run.hpp"
#include "session.hpp"
#include "station_profile.hpp"

using ringalign::test::runRingalign;
using ringalign::test::shellQuote;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

// XDG_DATA_HOME of this test and of the binaries it runs: a fresh data directory.
class ProfileCommand : public ::testing::Test {
protected:
    void SetUp() override {
        std::string pattern = (fs::temp_directory_path() / "ringalign-profile-cli-XXXXXX").string();
        ASSERT_NE(::mkdtemp(pattern.data()), nullptr);
        home_ = pattern;
        ::setenv("XDG_DATA_HOME", home_.c_str(), 1);
    }
    void TearDown() override {
        std::error_code ec;
        fs::remove_all(home_, ec);
    }
    std::string path(const std::string& name) const { return home_ + "/" + name; }
    std::string home_;
};

ringalign::StationProfile lowLimitBench() {
    ringalign::StationProfile p;
    p.name = "bench low";
    p.laserPowerMw = 2.0;
    p.detector.transimpedanceOhm = 47e3;
    p.sweepHalfWidthNm = 1.5;
    p.sweepPoints = 401;
    p.heaterLimitV = 2.0;
    p.watchdogMs = 2000;
    return p;
}

double highest(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

TEST_F(ProfileCommand, AlignByNameTakesTheProfileAndRecordsIt) {
    const ringalign::StationProfile profile = lowLimitBench();
    EXPECT_EQ(ringalign::saveProfile(profile), home_ + "/RingAlign/RingAlign/profiles/bench low.json");
    const std::string session = path("s.json");
    const auto r = runRingalign("align --sim --chip A --target 1550.6 --json --profile " + shellQuote("bench low") +
                                " --session " + shellQuote(session));
    ASSERT_TRUE(r.exitCode == 0 || r.exitCode == 1) << r.err;
    const ringalign::Session s = ringalign::loadSession(session);
    EXPECT_EQ(s.profile, ringalign::profileToJson(profile));
    // The chain the readings went through is the profile's.
    EXPECT_EQ(s.calibration["drop_transimpedance_ohm"].get<double>(), 47e3);
    EXPECT_EQ(s.calibration["laser_power_mw"].get<double>(), 2.0);
    // Its span and points for the spectra, its heater limit for every read.
    ASSERT_EQ(s.spectrumAfter.size(), 401u);
    EXPECT_NEAR(s.spectrumAfter.wavelengthNm.front(), 1550.6 - 1.5, 1e-9);
    EXPECT_NEAR(s.spectrumAfter.wavelengthNm.back(), 1550.6 + 1.5, 1e-9);
    const json run = json::parse(r.out);
    EXPECT_LE(highest(run["voltages_v"].get<std::vector<double>>()), 2.0 + 1e-9);
    // Without the profile, die A's aligned heaters go past 2 V: the limit above was the profile's doing.
    const auto free = runRingalign("align --sim --chip A --target 1550.6 --json");
    ASSERT_EQ(free.exitCode, 0) << free.err;
    EXPECT_GT(highest(json::parse(free.out)["voltages_v"].get<std::vector<double>>()), 2.0);
    // --voltage-limit, when given, wins over the profile's.
    const auto lower = runRingalign("align --sim --chip A --target 1550.6 --json --voltage-limit 1.2 --profile " +
                                    shellQuote("bench low"));
    ASSERT_TRUE(lower.exitCode == 0 || lower.exitCode == 1) << lower.err;
    EXPECT_LE(highest(json::parse(lower.out)["voltages_v"].get<std::vector<double>>()), 1.2 + 1e-9);
}

TEST_F(ProfileCommand, AProfileFileWorksForAlignAndHold) {
    ringalign::StationProfile profile = lowLimitBench();
    profile.name = "from a file";
    profile.heaterLimitV = 3.0;
    const std::string file = path("elsewhere/bench.json");
    fs::create_directories(path("elsewhere"));
    std::ofstream(file) << ringalign::profileToJson(profile).dump(2);
    const std::string session = path("a.json");
    const auto aligned = runRingalign("align --sim --chip A --target 1550.6 --profile " + shellQuote(file) +
                                      " --session " + shellQuote(session));
    ASSERT_EQ(aligned.exitCode, 0) << aligned.err;
    EXPECT_EQ(ringalign::loadSession(session).profile["name"], "from a file");
    const std::string held = path("h.json");
    const auto hold = runRingalign("hold --sim --chip C --target 1550.6 --seconds 1 --profile " + shellQuote(file) +
                                   " --session " + shellQuote(held));
    ASSERT_EQ(hold.exitCode, 0) << hold.err;
    EXPECT_EQ(ringalign::loadSession(held).profile, ringalign::profileToJson(profile));
    // No profile given: the session says so.
    const auto none = runRingalign("align --sim --chip A --target 1550.6 --spectra none --session " + shellQuote(session));
    ASSERT_EQ(none.exitCode, 0) << none.err;
    EXPECT_TRUE(ringalign::loadSession(session).profile.is_null());
}

TEST_F(ProfileCommand, BadProfilesExitTwoAndStayAsTheyWere) {
    const auto missing = runRingalign("align --sim --chip A --target 1550.6 --profile nothere");
    EXPECT_EQ(missing.exitCode, 2);
    EXPECT_NE(missing.err.find("no station profile named 'nothere'"), std::string::npos) << missing.err;
    EXPECT_NE(missing.err.find("none saved yet"), std::string::npos) << missing.err;

    const std::string file = path("bad.json");
    const std::string text = R"({"format": "ringalign-profile", "name": "bad", "heater_limit_v": 250})";
    std::ofstream(file) << text;
    for (const char* command : {"align --sim --chip A --target 1550.6", "hold --sim --chip A --target 1550.6 --seconds 1"}) {
        const auto r = runRingalign(std::string(command) + " --profile " + shellQuote(file));
        EXPECT_EQ(r.exitCode, 2) << command;
        EXPECT_NE(r.err.find(file + ": field 'heater_limit_v'"), std::string::npos) << r.err;
    }
    std::ifstream in(file);
    std::stringstream back;
    back << in.rdbuf();
    EXPECT_EQ(back.str(), text);

    const auto computed = runRingalign("spectrum --profile " + shellQuote(file));
    EXPECT_EQ(computed.exitCode, 2);
    EXPECT_NE(computed.err.find("--profile is the station's"), std::string::npos) << computed.err;
}

TEST(ProfileHelp, EveryStationCommandTakesIt) {
    for (const char* command : {"align", "hold", "spectrum"}) {
        const auto r = runRingalign(std::string(command) + " --help");
        EXPECT_EQ(r.exitCode, 0);
        EXPECT_NE(r.out.find("--profile NAME|FILE"), std::string::npos) << command;
    }
}
