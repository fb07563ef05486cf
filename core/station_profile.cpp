#include "station_profile.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <set>

#include "error.hpp"
#include "filter_design.hpp"  // readTextFile
#include "json_fields.hpp"
#include "session.hpp"        // writeFileAtomically

namespace ringalign {

namespace {

using nlohmann::json;
using namespace json_fields;
namespace fs = std::filesystem;

constexpr const char* kProfileFormat = "ringalign-profile";
constexpr int kProfileVersion = 1;
// The detector keys a profile keeps: the laser power is the profile's own, the noise the simulator's.
const std::set<std::string> kDetectorKeys = {"tap_fraction",        "coupler_loss_db",         "responsivity_a_per_w",
                                             "drop_transimpedance_ohm", "thru_transimpedance_ohm", "adc_bits",
                                             "adc_full_scale_v",    "samples_per_read"};
const std::set<std::string> kProfileKeys = {"format",         "version",        "name",
                                            "laser_power_mw", "detector",       "sweep_half_width_nm",
                                            "sweep_points",   "sweep_speed_nm_per_s", "heater_limit_v",
                                            "watchdog_ms"};

void rejectUnknownKeys(const json& object, const std::set<std::string>& known, const std::string& origin) {
    for (const auto& item : object.items())
        if (!known.count(item.key())) {
            std::string list;
            for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
            throw InputError(origin + ": unknown field '" + item.key() + "' (a profile has " + list + ")");
        }
}

}  // namespace

void StationProfile::validate() const {
    using L = ProfileLimits;
    auto fail = [](const std::string& what) { throw InputError(what); };
    if (!isProfileName(name))
        fail("field 'name' '" + name + "': use 1 to 64 letters, digits, '-', '_', '.' and spaces, not starting with "
             "'.' or a space");
    if (!(laserPowerMw > 0 && laserPowerMw <= 1000)) fail("field 'laser_power_mw' must be in (0, 1000] mW");
    if (!(sweepHalfWidthNm > 0 && sweepHalfWidthNm <= L::kMaxHalfWidthNm))
        fail("field 'sweep_half_width_nm' must be in (0, " + std::to_string(static_cast<int>(L::kMaxHalfWidthNm)) + "] nm");
    if (sweepPoints < L::kMinPoints || sweepPoints > L::kMaxPoints)
        fail("field 'sweep_points' must be between " + std::to_string(L::kMinPoints) + " and " +
             std::to_string(L::kMaxPoints));
    if (!(sweepSpeedNmPerS >= 0 && sweepSpeedNmPerS <= L::kMaxSpeedNmPerS))
        fail("field 'sweep_speed_nm_per_s' must be 0 (automatic) or up to " +
             std::to_string(static_cast<int>(L::kMaxSpeedNmPerS)) + " nm/s");
    if (!(heaterLimitV > 0 && heaterLimitV <= L::kMaxHeaterLimitV))
        fail("field 'heater_limit_v' must be in (0, " + std::to_string(static_cast<int>(L::kMaxHeaterLimitV)) + "] V");
    if (watchdogMs != 0 && (watchdogMs < L::kMinWatchdogMs || watchdogMs > L::kMaxWatchdogMs))
        fail("field 'watchdog_ms' must be 0 (off) or between " + std::to_string(L::kMinWatchdogMs) + " and " +
             std::to_string(L::kMaxWatchdogMs));
    DetectorChain chain = detector;
    chain.laserPowerMw = laserPowerMw;
    validateDetector(chain, "profile '" + name + "'");
    if (detector.samplesPerRead > L::kMaxSamplesPerRead)
        fail("field 'detector.samples_per_read' must be between 1 and " + std::to_string(L::kMaxSamplesPerRead) +
             " (the board averages at most that many)");
}

json profileToJson(const StationProfile& p) {
    json detector = detectorToJson(p.detector);
    for (auto it = detector.begin(); it != detector.end();)
        it = kDetectorKeys.count(it.key()) ? std::next(it) : detector.erase(it);
    return {{"format", kProfileFormat},
            {"version", kProfileVersion},
            {"name", p.name},
            {"laser_power_mw", p.laserPowerMw},
            {"detector", detector},
            {"sweep_half_width_nm", p.sweepHalfWidthNm},
            {"sweep_points", p.sweepPoints},
            {"sweep_speed_nm_per_s", p.sweepSpeedNmPerS},
            {"heater_limit_v", p.heaterLimitV},
            {"watchdog_ms", p.watchdogMs}};
}

StationProfile profileFromJson(const json& doc, const std::string& origin) {
    if (!doc.is_object() || !doc.contains("format") || doc["format"] != kProfileFormat)
        throw InputError(origin + ": not a RingAlign station profile (expected \"format\": \"" +
                         std::string(kProfileFormat) + "\")");
    rejectUnknownKeys(doc, kProfileKeys, origin);
    if (doc.contains("version") && integer(doc, "version", origin) > kProfileVersion)
        throw InputError(origin + ": profile version " + doc["version"].dump() + " is newer than this RingAlign reads (" +
                         std::to_string(kProfileVersion) + ")");
    StationProfile p;
    const json& name = require(doc, "name", origin);
    if (!name.is_string()) throw InputError(origin + ": field 'name' must be a string");
    p.name = name.get<std::string>();
    p.laserPowerMw = numberOr(doc, "laser_power_mw", p.laserPowerMw, origin);
    if (doc.contains("detector")) {
        const std::string where = origin + ": field 'detector'";
        if (!doc["detector"].is_object()) throw InputError(where + " must be an object");
        rejectUnknownKeys(doc["detector"], kDetectorKeys, where);
        p.detector = detectorFromJson(doc["detector"], p.detector, where);
    }
    p.detector.laserPowerMw = p.laserPowerMw;
    p.sweepHalfWidthNm = numberOr(doc, "sweep_half_width_nm", p.sweepHalfWidthNm, origin);
    if (doc.contains("sweep_points")) p.sweepPoints = integer(doc, "sweep_points", origin);
    p.sweepSpeedNmPerS = numberOr(doc, "sweep_speed_nm_per_s", p.sweepSpeedNmPerS, origin);
    p.heaterLimitV = numberOr(doc, "heater_limit_v", p.heaterLimitV, origin);
    if (doc.contains("watchdog_ms")) p.watchdogMs = integer(doc, "watchdog_ms", origin);
    try {
        p.validate();
    } catch (const InputError& e) {
        throw InputError(origin + ": " + e.what());
    }
    return p;
}

std::string profilesDirectory() {
    const char* xdg = std::getenv("XDG_DATA_HOME");
    const char* home = std::getenv("HOME");
    const std::string data = xdg && *xdg ? xdg : std::string(home && *home ? home : ".") + "/.local/share";
    return data + "/RingAlign/RingAlign/profiles";
}

bool isProfileName(const std::string& name) {
    if (name.empty() || name.size() > 64 || name.front() == '.' || name.front() == ' ') return false;
    return std::all_of(name.begin(), name.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_' || c == '.' || c == ' ';
    });
}

StationProfile loadProfile(const std::string& nameOrPath, const std::string& directory) {
    const bool isPath = nameOrPath.find('/') != std::string::npos ||
                        (nameOrPath.size() > 5 && nameOrPath.compare(nameOrPath.size() - 5, 5, ".json") == 0);
    if (!isPath && !isProfileName(nameOrPath))
        throw InputError("'" + nameOrPath + "' is neither a profile name nor a profile file (NAME or PATH.json)");
    const std::string path = isPath ? nameOrPath : directory + "/" + nameOrPath + ".json";
    std::error_code ec;
    if (!isPath && !fs::exists(path, ec)) {
        std::string known;
        for (const std::string& n : savedProfileNames(directory)) known += (known.empty() ? "" : ", ") + n;
        throw InputError("no station profile named '" + nameOrPath + "' in " + directory +
                         (known.empty() ? " (none saved yet)" : " (saved: " + known + ")"));
    }
    return profileFromJson(parse(readTextFile(path), path), path);
}

std::string saveProfile(const StationProfile& profile, const std::string& directory) {
    profile.validate();
    std::error_code ec;
    fs::create_directories(directory, ec);
    if (ec) throw InputError(directory + ": cannot make the profiles directory: " + ec.message());
    const std::string path = directory + "/" + profile.name + ".json";
    writeFileAtomically(path, profileToJson(profile).dump(2) + "\n", "cannot save the profile");
    return path;
}

std::vector<std::string> savedProfileNames(const std::string& directory) {
    std::vector<std::string> names;
    std::error_code ec;
    for (fs::directory_iterator it(directory, ec), end; !ec && it != end; it.increment(ec))
        if (it->path().extension() == ".json" && isProfileName(it->path().stem().string()))
            names.push_back(it->path().stem().string());
    std::sort(names.begin(), names.end());
    return names;
}

ChipSpec chipOnStation(ChipSpec chip, const StationProfile& profile) {
    const double noise = chip.detector.noiseFraction;
    chip.detector = profile.detector;
    chip.detector.laserPowerMw = profile.laserPowerMw;
    chip.detector.noiseFraction = noise;
    chip.voltageLimitV = std::min(profile.heaterLimitV, chip.vMax);
    return chip;
}

}  // namespace ringalign
