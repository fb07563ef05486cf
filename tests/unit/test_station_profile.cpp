// Station profiles: the JSON round trip, malformed files (a clear error, the
// file untouched), the limits, saving and finding them by name.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "station_profile.hpp"

using namespace ringalign;
namespace fs = std::filesystem;

namespace {

class ProfileDir {
public:
    ProfileDir() {
        std::string pattern = (fs::temp_directory_path() / "ringalign-profile-XXXXXX").string();
        if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
        path_ = pattern;
    }
    ~ProfileDir() {
        std::error_code ec;
        fs::remove_all(path_, ec);
    }
    std::string path(const std::string& name = "") const { return name.empty() ? path_ : path_ + "/" + name; }

private:
    std::string path_;
};

std::string slurp(const std::string& path) {
    std::ifstream in(path);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
}

void write(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

StationProfile benchB() {
    StationProfile p;
    p.name = "bench B 1310";
    p.laserPowerMw = 2.5;
    p.detector.tapFraction = 0.1;
    p.detector.couplerLossDb = 7.5;
    p.detector.responsivityAPerW = 0.8;
    p.detector.transimpedanceOhm = 47e3;
    p.detector.thruTransimpedanceOhm = 10e3;
    p.detector.adcBits = 16;
    p.detector.adcFullScaleV = 2.5;
    p.detector.samplesPerRead = 64;
    p.sweepHalfWidthNm = 1.25;
    p.sweepPoints = 801;
    p.sweepSpeedNmPerS = 5;
    p.heaterLimitV = 2.2;
    p.watchdogMs = 2000;
    return p;
}

// What a profile file with one field replaced says when read.
std::string errorWith(const std::string& key, const nlohmann::json& value) {
    nlohmann::json doc = profileToJson(benchB());
    if (key.rfind("detector.", 0) == 0)
        doc["detector"][key.substr(9)] = value;
    else
        doc[key] = value;
    try {
        profileFromJson(doc, "p.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(StationProfile, RoundTripsEveryField) {
    const StationProfile p = benchB();
    const StationProfile q = profileFromJson(nlohmann::json::parse(profileToJson(p).dump()), "p");
    EXPECT_EQ(q.name, p.name);
    EXPECT_EQ(q.laserPowerMw, p.laserPowerMw);
    EXPECT_EQ(q.detector.laserPowerMw, p.laserPowerMw);  // one laser power: the profile's
    EXPECT_EQ(q.detector.tapFraction, p.detector.tapFraction);
    EXPECT_EQ(q.detector.couplerLossDb, p.detector.couplerLossDb);
    EXPECT_EQ(q.detector.responsivityAPerW, p.detector.responsivityAPerW);
    EXPECT_EQ(q.detector.transimpedanceOhm, p.detector.transimpedanceOhm);
    EXPECT_EQ(q.detector.thruTransimpedanceOhm, p.detector.thruTransimpedanceOhm);
    EXPECT_EQ(q.detector.adcBits, p.detector.adcBits);
    EXPECT_EQ(q.detector.adcFullScaleV, p.detector.adcFullScaleV);
    EXPECT_EQ(q.detector.samplesPerRead, p.detector.samplesPerRead);
    EXPECT_EQ(q.sweepHalfWidthNm, p.sweepHalfWidthNm);
    EXPECT_EQ(q.sweepPoints, p.sweepPoints);
    EXPECT_EQ(q.sweepSpeedNmPerS, p.sweepSpeedNmPerS);
    EXPECT_EQ(q.heaterLimitV, p.heaterLimitV);
    EXPECT_EQ(q.watchdogMs, p.watchdogMs);
    EXPECT_EQ(profileToJson(q), profileToJson(p));
    // The simulator's noise is no station setting: not in the file.
    EXPECT_FALSE(profileToJson(p)["detector"].contains("noise_fraction"));
    EXPECT_FALSE(profileToJson(p)["detector"].contains("laser_power_mw"));
}

TEST(StationProfile, MissingFieldsKeepTheDefaults) {
    const StationProfile q = profileFromJson(nlohmann::json::parse(R"({"format": "ringalign-profile", "name": "x"})"), "p");
    const StationProfile d;
    EXPECT_EQ(q.sweepPoints, d.sweepPoints);
    EXPECT_EQ(q.heaterLimitV, d.heaterLimitV);
    EXPECT_EQ(q.detector.transimpedanceOhm, d.detector.transimpedanceOhm);
}

TEST(StationProfile, MalformedFilesSayWhatIsWrong) {
    auto message = [](const std::string& text) -> std::string {
        try {
            profileFromJson(nlohmann::json::parse(text), "p.json");
        } catch (const InputError& e) {
            return e.what();
        }
        return "";
    };
    EXPECT_NE(message(R"({"name": "x"})").find("not a RingAlign station profile"), std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-session", "name": "x"})").find("not a RingAlign station profile"),
              std::string::npos);
    EXPECT_NE(message(R"([1, 2])").find("not a RingAlign station profile"), std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-profile"})").find("missing field 'name'"), std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-profile", "name": "x", "heater_limt_v": 2})")
                  .find("unknown field 'heater_limt_v'"),
              std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-profile", "name": "x", "detector": {"gain": 1}})")
                  .find("unknown field 'gain'"),
              std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-profile", "name": "x", "detector": 5})").find("must be an object"),
              std::string::npos);
    EXPECT_NE(message(R"({"format": "ringalign-profile", "name": "x", "version": 2})").find("newer"),
              std::string::npos);
    EXPECT_NE(errorWith("sweep_points", "many").find("field 'sweep_points' must be an integer"), std::string::npos);
    EXPECT_NE(errorWith("sweep_points", 800.5).find("field 'sweep_points' must be an integer"), std::string::npos);
    EXPECT_NE(errorWith("laser_power_mw", "2").find("field 'laser_power_mw' must be a number"), std::string::npos);
    EXPECT_NE(errorWith("name", 3).find("field 'name' must be a string"), std::string::npos);
    // Every message starts with where it came from.
    EXPECT_EQ(errorWith("sweep_points", 1).rfind("p.json: ", 0), 0u);
}

TEST(StationProfile, LimitsAreEnforced) {
    EXPECT_EQ(errorWith("sweep_points", 801), "");
    EXPECT_NE(errorWith("sweep_points", 2).find("'sweep_points' must be between 3 and 8192"), std::string::npos);
    EXPECT_NE(errorWith("sweep_points", 8193).find("'sweep_points'"), std::string::npos);
    EXPECT_NE(errorWith("heater_limit_v", 0).find("'heater_limit_v'"), std::string::npos);
    EXPECT_NE(errorWith("heater_limit_v", -1).find("'heater_limit_v'"), std::string::npos);
    EXPECT_NE(errorWith("heater_limit_v", 101).find("'heater_limit_v'"), std::string::npos);
    EXPECT_EQ(errorWith("watchdog_ms", 0), "");  // off
    EXPECT_NE(errorWith("watchdog_ms", 10).find("'watchdog_ms' must be 0 (off) or between 50"), std::string::npos);
    EXPECT_NE(errorWith("watchdog_ms", 600001).find("'watchdog_ms'"), std::string::npos);
    EXPECT_NE(errorWith("sweep_half_width_nm", 0).find("'sweep_half_width_nm'"), std::string::npos);
    EXPECT_NE(errorWith("sweep_speed_nm_per_s", -1).find("'sweep_speed_nm_per_s'"), std::string::npos);
    EXPECT_NE(errorWith("laser_power_mw", 0).find("'laser_power_mw'"), std::string::npos);
    EXPECT_NE(errorWith("detector.tap_fraction", 1.5).find("'detector.tap_fraction'"), std::string::npos);
    EXPECT_NE(errorWith("detector.adc_bits", 30).find("'detector.adc_bits'"), std::string::npos);
    EXPECT_NE(errorWith("detector.samples_per_read", 2048).find("'detector.samples_per_read' must be between 1 and 1024"),
              std::string::npos);
    EXPECT_NE(errorWith("name", "../etc/passwd").find("field 'name'"), std::string::npos);
    EXPECT_NE(errorWith("name", "").find("field 'name'"), std::string::npos);
}

TEST(StationProfile, SavedByNameAndFoundAgain) {
    ProfileDir dir;
    EXPECT_TRUE(savedProfileNames(dir.path()).empty());
    const std::string path = saveProfile(benchB(), dir.path("profiles"));
    EXPECT_EQ(path, dir.path("profiles/bench B 1310.json"));
    StationProfile other = benchB();
    other.name = "alpha";
    saveProfile(other, dir.path("profiles"));
    EXPECT_EQ(savedProfileNames(dir.path("profiles")), (std::vector<std::string>{"alpha", "bench B 1310"}));
    EXPECT_EQ(profileToJson(loadProfile("bench B 1310", dir.path("profiles"))), profileToJson(benchB()));
    EXPECT_EQ(profileToJson(loadProfile(path, "/nonexistent")), profileToJson(benchB()));  // a file, by its path
    try {
        loadProfile("bench C", dir.path("profiles"));
        FAIL() << "no error for a profile never saved";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("no station profile named 'bench C'"), std::string::npos) << e.what();
        EXPECT_NE(std::string(e.what()).find("saved: alpha, bench B 1310"), std::string::npos) << e.what();
    }
}

TEST(StationProfile, ABadFileIsReportedAndLeftAsItWas) {
    ProfileDir dir;
    const std::string path = dir.path("broken.json");
    const std::string text = "{\"format\": \"ringalign-profile\", \"name\": \"broken\", \"sweep_points\": ";
    write(path, text);
    try {
        loadProfile("broken", dir.path());
        FAIL() << "no error for a cut-off file";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find(path + ": not valid JSON"), std::string::npos) << e.what();
    }
    EXPECT_EQ(slurp(path), text);
    EXPECT_THROW(loadProfile(dir.path("missing.json")), InputError);
}

TEST(StationProfile, AFailedSaveKeepsTheOldProfile) {
    ProfileDir dir;
    saveProfile(benchB(), dir.path());
    const std::string before = slurp(dir.path("bench B 1310.json"));
    StationProfile bad = benchB();
    bad.sweepPoints = 1;
    EXPECT_THROW(saveProfile(bad, dir.path()), InputError);
    EXPECT_EQ(slurp(dir.path("bench B 1310.json")), before);
    StationProfile blocked = benchB();
    blocked.name = "taken";
    fs::create_directory(dir.path("taken.json"));  // a directory where the file would go
    EXPECT_THROW(saveProfile(blocked, dir.path()), InputError);
    EXPECT_EQ(slurp(dir.path("bench B 1310.json")), before);
}

TEST(StationProfile, ASimulatedChipIsMeasuredThroughTheProfilesChain) {
    ChipSpec die = demoDie("A");
    die.detector.noiseFraction = 0.004;
    const ChipSpec onStation = chipOnStation(die, benchB());
    EXPECT_EQ(onStation.detector.transimpedanceOhm, 47e3);
    EXPECT_EQ(onStation.detector.laserPowerMw, 2.5);
    EXPECT_EQ(onStation.detector.noiseFraction, 0.004);  // the chip's noise stays
    EXPECT_EQ(onStation.voltageLimitV, 2.2);
    StationProfile high = benchB();
    high.heaterLimitV = 50;
    EXPECT_EQ(chipOnStation(die, high).voltageLimitV, die.vMax);  // never past the DAC's full scale
    EXPECT_NO_THROW(onStation.validate());
}
