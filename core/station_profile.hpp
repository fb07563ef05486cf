#pragma once
// A station profile: the settings of one probe station that a run depends on
// and that are not the chip's: the laser power, the detector chain (tap,
// responsivity, transimpedance gains, ADC range, averaging), the spectra's
// span, points and sweep speed, the heater limit and the board's watchdog.
// Saved as named JSON files, one per profile, in the data directory's
// profiles/ (shared by the window and the command line); a session records
// the profile its run used.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "chip.hpp"  // DetectorChain

namespace ringalign {

struct StationProfile {
    std::string name;
    double laserPowerMw = 1.0;             // at the chip input; the detector chain assumes it
    DetectorChain detector;                // its laserPowerMw is laserPowerMw; noise is the simulator's, not kept
    double sweepHalfWidthNm = 3.0;         // spectra before and after a run: target +- this
    int sweepPoints = 1601;                // per spectrum (a stepped laser: at most this many)
    double sweepSpeedNmPerS = 0;           // a swept laser's speed; 0: chosen from the board's trigger rate
    double heaterLimitV = 3.0;             // on top of the board's own limit
    int watchdogMs = 10000;                // 0: off; else 50 ms or more (what the board accepts)

    // InputError naming the field ("field 'sweep_points' must be ...").
    void validate() const;
};

// The limits validate() enforces, for the window's spin boxes too.
struct ProfileLimits {
    static constexpr double kMaxHalfWidthNm = 50;
    static constexpr int kMinPoints = 3, kMaxPoints = 8192;
    static constexpr double kMaxSpeedNmPerS = 200;
    static constexpr double kMaxHeaterLimitV = 100;
    static constexpr int kMinWatchdogMs = 50, kMaxWatchdogMs = 600000;
    static constexpr int kMaxSamplesPerRead = 1024;  // the board's READ/SETREAD
};

// {"format": "ringalign-profile", "version": 1, "name", "laser_power_mw",
//  "detector": {tap_fraction, coupler_loss_db, responsivity_a_per_w,
//  drop_transimpedance_ohm, thru_transimpedance_ohm, adc_bits,
//  adc_full_scale_v, samples_per_read}, "sweep_half_width_nm",
// "sweep_points", "sweep_speed_nm_per_s", "heater_limit_v", "watchdog_ms"}.
// Reading: missing keys keep the defaults above; an unknown key (a typo) or a
// bad value is an InputError naming origin and the field.
nlohmann::json profileToJson(const StationProfile& profile);
StationProfile profileFromJson(const nlohmann::json& doc, const std::string& origin);

// $XDG_DATA_HOME/RingAlign/RingAlign/profiles (default ~/.local/share/...):
// the window's data directory, so both see the same profiles.
std::string profilesDirectory();
// A name is 1-64 letters, digits, '-', '_', '.' and spaces, not starting with
// '.' or a space (it becomes the file name NAME.json).
bool isProfileName(const std::string& name);
// NAME (a saved profile) or a file (a path with '/' or ending in .json).
// InputError if there is no such profile (the message lists the saved ones)
// or the file is not a valid profile; the file is never changed.
StationProfile loadProfile(const std::string& nameOrPath, const std::string& directory = profilesDirectory());
// Writes DIRECTORY/NAME.json atomically (creating the directory): on failure
// an old profile of that name is kept. Returns the path; InputError on a bad
// profile or a write failure.
std::string saveProfile(const StationProfile& profile, const std::string& directory = profilesDirectory());
// The names of the saved profiles (DIRECTORY/*.json), sorted.
std::vector<std::string> savedProfileNames(const std::string& directory = profilesDirectory());

// What a simulated chip becomes on a station of this profile: measured
// through its detector chain (the chip's own noise kept) and its heaters
// limited to the profile's limit (never past the chip's full scale).
ChipSpec chipOnStation(ChipSpec chip, const StationProfile& profile);

}  // namespace ringalign
