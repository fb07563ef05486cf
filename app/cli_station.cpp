// The station options align and hold share, and the one place a station is made from them.
#include "chip_station.hpp"
#include "cli_app.hpp"
#include "hardware_station.hpp"

#include <iostream>

namespace ringalign::cli {

CLI::Option* addProfileOption(CLI::App& c, std::string& name) {
    return c.add_option("--profile", name,
                        "Station profile: a name saved in the window (~/.local/share/RingAlign/RingAlign/profiles/"
                        "NAME.json, under $XDG_DATA_HOME if set) or a profile file. Sets the laser power, the detector chain, the spectra's "
                            "span, points and sweep speed, the heater limit and the watchdog (--voltage-limit and "
                            "--watchdog-ms, when given, win); recorded in the session")
        ->type_name("NAME|FILE");
}

const StationProfile* StationOptions::profile() const {
    if (profileName.empty()) return nullptr;
    if (!loadedProfile_) loadedProfile_ = loadProfile(profileName);
    return &*loadedProfile_;
}

nlohmann::json StationOptions::profileRecord() const {
    const StationProfile* p = profile();
    return p ? profileToJson(*p) : nlohmann::json();
}

void StationOptions::addTo(CLI::App& c, const std::string& simGroup, const std::string& hw) {
    addProfileOption(c, profileName);
    voltageLimitOption =
        c.add_option("--voltage-limit", voltageLimitV,
                     "Highest heater voltage, V (default: the DAC's full scale, 3 V, or the board's own limit)")
            ->type_name("V")
            ->check(numberIn(0, 100));
    simFlag = c.add_flag("--sim", sim, "A simulated chip")->group(simGroup);
    chip.addTo(c, simGroup, false);
    c.add_option("--noise-seed", noiseSeed, "Seed of the simulated detector noise")
        ->type_name("N")
        ->capture_default_str()
        ->group(simGroup);
    drift.addTo(c, simGroup);
    addReadTimeOption(c, readTimeUs, simGroup);
    auto* board = c.add_option("--board", boardPort, "Controller board's serial port (or an emulator link)")
                      ->type_name("PORT")
                      ->group(hw);
    auto* laser = c.add_option("--laser", laserPort, "Tunable laser's serial port (or an emulator link)")
                      ->type_name("PORT")
                      ->group(hw);
    c.add_option("--laser-model", laserModel, "Tunable laser model")
        ->check(quiet(CLI::IsMember(devices::laserModelNames())))
        ->type_name("santec-tsl570|keysight-8164b|santec-tsl550")
        ->group(hw);
    watchdogMs = devices::HardwareStationOptions{}.watchdogMs;
    watchdogOption = c.add_option("--watchdog-ms", watchdogMs,
                 "Host silence after which the board switches the heaters off during the run, ms (0: off)")
        ->type_name("MS")
        ->check(numberIn(0, 600000))
        ->capture_default_str()
        ->group(hw);
    c.add_option("--sweep", sweep,
                 "How the laser measures spectra: one continuous sweep clocking the board by its trigger output "
                 "(needs the trigger cable), or stepped point by point")
        ->check(quiet(CLI::IsMember({"swept", "stepped"})))
        ->type_name("swept|stepped")
        ->capture_default_str()
        ->group(hw);
    simFlag->excludes(board)->excludes(laser);
}

std::optional<FilterDesign> StationOptions::knownDesign() const {
    if (chip.designOption->count()) return loadDesign(chip.design);
    if (!sim) return std::nullopt;
    if (chip.fileOption->count()) return chip.make().design;
    return loadDesign("paper5");  // the demo wafer's and a random chip's default design
}

std::unique_ptr<Station> makeStation(const StationOptions& o, double targetNm) {
    const StationProfile* profile = o.profile();
    if (o.sim) {
        ChipSpec chip = o.chip.make();
        if (profile) chip = chipOnStation(std::move(chip), *profile);
        auto station = std::make_unique<ChipStation>(chip, targetNm, o.noiseSeed);
        if (o.voltageLimitOption->count()) station->setVoltageLimitV(o.voltageLimitV);
        station->setReadTimeS(o.readTimeUs * 1e-6);
        station->setDrift(o.drift.make(), o.drift.seed);
        return station;
    }
    if (!o.boardPort.empty() || !o.laserPort.empty()) {  // real instruments (or `ringalign emulate`)
        if (o.boardPort.empty() || o.laserPort.empty() || o.laserModel.empty())
            throw UsageError("hardware needs --board PORT --laser PORT --laser-model M");
        devices::HardwareStationOptions h;
        devices::BoardOptions boardOptions;
        if (profile) devices::applyProfile(*profile, h, boardOptions);
        if (o.voltageLimitOption->count()) h.voltageLimitV = o.voltageLimitV;
        if (!profile || o.watchdogOption->count()) h.watchdogMs = o.watchdogMs;
        h.sweep = o.sweep == "stepped" ? devices::SpectrumSweep::Stepped : devices::SpectrumSweep::Swept;
        if (o.maxSpectrumPoints > 0) h.maxSpectrumPoints = o.maxSpectrumPoints;
        devices::LaserOptions laserOptions;
        laserOptions.pollInterval = std::chrono::milliseconds(2);  // a stepped spectrum polls "settled?" often
        auto station =
            devices::HardwareStation::open(o.boardPort, o.laserPort, o.laserModel, h, boardOptions, laserOptions);
        if (!station->connectNote().empty()) std::cerr << "ringalign: " << station->connectNote() << "\n";
        station->setWavelengthNm(targetNm);
        return station;
    }
    throw UsageError("choose a station: --sim, or --board PORT --laser PORT --laser-model M");
}

}  // namespace ringalign::cli
