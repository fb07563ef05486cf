// `ringalign spectrum`: a design's computed drop and through spectra and its
// passband figures, or a spectrum measured on the station (board + laser).
#include <chrono>
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>
#include <nlohmann/json.hpp>

#include "cli_app.hpp"
#include "error.hpp"
#include "hardware_station.hpp"
#include "metrics.hpp"

namespace ringalign::cli {

namespace {

struct SpectrumOptions {
    std::string design = "paper5";
    double startNm = 0, stopNm = 0;
    CLI::Option* startOption = nullptr;
    CLI::Option* stopOption = nullptr;
    int points = 20001;
    CLI::Option* pointsOption = nullptr;
    std::string csvPath;
    bool json = false;
    std::string boardPort, laserPort, laserModel;
    std::string sweep = "swept";
    std::string profileName;
};

void show(const char* label, double v, const char* unit) {
    std::cout << label;
    if (std::isfinite(v))
        std::cout << v << ' ' << unit << '\n';
    else
        std::cout << "not in range\n";
}

void printMetrics(const PassbandMetrics& m) {
    show("centre            ", m.centerNm, "nm");
    show("insertion loss    ", m.insertionLossDb, "dB");
    show("1 dB bandwidth    ", m.bw1dbNm, "nm");
    show("3 dB bandwidth    ", m.bw3dbNm, "nm");
    show("FSR               ", m.fsrNm, "nm");
    show("in-band ripple    ", m.rippleDb, "dB");
    show("thru extinction   ", m.thruExtinctionDb, "dB");
}

// On the station: the laser's sweep (or steps) over start..stop, both photodiodes read.
int runOnStation(const SpectrumOptions& o) {
    if (o.boardPort.empty() || o.laserPort.empty() || o.laserModel.empty())
        throw UsageError("a measured spectrum needs --board PORT --laser PORT --laser-model M");
    devices::HardwareStationOptions h;
    devices::BoardOptions boardOptions;
    std::optional<StationProfile> profile;
    if (!o.profileName.empty()) {
        profile = loadProfile(o.profileName);
        devices::applyProfile(*profile, h, boardOptions);
    }
    h.sweep = o.sweep == "stepped" ? devices::SpectrumSweep::Stepped : devices::SpectrumSweep::Swept;
    h.watchdogMs = 0;  // the station starts with every heater off: the chip's spectrum as made
    const int points = o.pointsOption->count() ? o.points : profile ? profile->sweepPoints : 1601;
    h.maxSpectrumPoints = points;
    devices::LaserOptions laserOptions;
    laserOptions.pollInterval = std::chrono::milliseconds(2);
    auto station =
        devices::HardwareStation::open(o.boardPort, o.laserPort, o.laserModel, h, boardOptions, laserOptions);
    const double here = station->wavelengthNm();
    const double halfWidthNm = profile ? profile->sweepHalfWidthNm : 3.0;
    const double start = o.startOption->count() ? o.startNm : here - halfWidthNm;
    const double stop = o.stopOption->count() ? o.stopNm : here + halfWidthNm;
    if (!(start > 0) || !(stop > start)) throw UsageError("need 0 < --start < --stop");
    const auto began = std::chrono::steady_clock::now();
    const Spectrum spectrum = station->measureSpectrum(start, stop, points);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - began).count();
    if (!o.csvPath.empty()) writeSpectrumCsv(spectrum, o.csvPath);
    const PassbandMetrics m = measurePassband(spectrum, 0.5 * (start + stop));
    if (o.json) {
        nlohmann::json j = nlohmann::json::parse(metricsToJson(m));
        j["points"] = spectrum.size();
        j["seconds"] = seconds;
        j["sweep"] = o.sweep;
        std::cout << j.dump() << std::endl;
    } else {
        std::cout << station->description() << ", " << o.sweep << ", " << spectrum.size() << " points " << start
                  << "-" << stop << " nm in " << seconds << " s\n";
        printMetrics(m);
    }
    return kExitOk;
}

void printFigures(const FilterDesign& design, const SpectrumOptions& o, double startNm, double stopNm,
                  const PassbandMetrics& m) {
    std::cout << "design " << (design.name.empty() ? "(unnamed)" : design.name) << ", " << design.ringCount()
              << " rings, " << o.points << " points " << startNm << "-" << stopNm << " nm\n";
    printMetrics(m);
}

int run(const SpectrumOptions& o) {
    if (!o.boardPort.empty() || !o.laserPort.empty()) return runOnStation(o);
    if (!o.profileName.empty()) throw UsageError("--profile is the station's: it needs --board, --laser, --laser-model");
    const FilterDesign design = loadDesign(o.design);
    // default window: 2.5 FSR around lambda0, so a whole passband and a neighbour show
    const double fsr = design.fsrEstimateNm();
    const double start = o.startOption->count() ? o.startNm : design.lambda0Nm - 1.25 * fsr;
    const double stop = o.stopOption->count() ? o.stopNm : design.lambda0Nm + 1.25 * fsr;
    if (!(start > 0) || !(stop > start)) throw UsageError("need 0 < --start < --stop");
    const FilterResponse response(design);
    const Spectrum spectrum = computeSpectrum(response, start, stop, o.points);
    if (!o.csvPath.empty()) writeSpectrumCsv(spectrum, o.csvPath);
    const PassbandMetrics m = measurePassband(spectrum);
    if (o.json)
        std::cout << metricsToJson(m) << std::endl;
    else
        printFigures(design, o, start, stop, m);
    return kExitOk;
}

}  // namespace

Command addSpectrumCommand(CLI::App& root) {
    auto o = std::make_shared<SpectrumOptions>();
    CLI::App* c = root.add_subcommand(
        "spectrum",
        "Compute a design's drop and through spectra and passband figures, or measure them on the station.\n"
        "  ringalign spectrum [--design D] [--start NM --stop NM --points N] [--csv FILE] [--json]\n"
        "  ringalign spectrum --board PORT --laser PORT --laser-model M [--start NM --stop NM --points N] "
        "[--sweep swept|stepped] [--csv FILE] [--json]");
    c->add_option("--design", o->design, "paper5, tworing or a design JSON file")
        ->type_name("D")
        ->capture_default_str();
    o->startOption = c->add_option("--start", o->startNm, "First wavelength, nm (default: lambda0 - 1.25 FSR)")
                         ->type_name("NM");
    o->stopOption =
        c->add_option("--stop", o->stopNm, "Last wavelength, nm (default: lambda0 + 1.25 FSR)")->type_name("NM");
    o->pointsOption = c->add_option("--points", o->points,
                                    "Wavelengths in the sweep (default: 20001 computed, 1601 measured)")
                          ->type_name("N")
                          ->check(numberIn(3, 50000000));
    c->add_option("--csv", o->csvPath, "Write wavelength_nm,drop_db,thru_db to FILE")->type_name("FILE");
    c->add_flag("--json", o->json,
                "Print the figures as one JSON object (center_nm, insertion_loss_db, fsr_nm, bw_1db_nm, "
                "bw_3db_nm, ripple_db, thru_extinction_db; measured: also points, seconds, sweep)");
    const std::string hw = "Measured on the station";
    c->add_option("--board", o->boardPort, "Controller board's serial port (or an emulator link)")
        ->type_name("PORT")
        ->group(hw);
    c->add_option("--laser", o->laserPort, "Tunable laser's serial port (or an emulator link)")
        ->type_name("PORT")
        ->group(hw);
    c->add_option("--laser-model", o->laserModel, "Tunable laser model")
        ->check(quiet(CLI::IsMember(devices::laserModelNames())))
        ->type_name("santec-tsl570|keysight-8164b|santec-tsl550")
        ->group(hw);
    c->add_option("--sweep", o->sweep,
                  "One continuous sweep clocking the board by the laser's trigger output (needs the trigger "
                  "cable), or the laser stepped point by point (default range: the laser's wavelength +- 3 nm)")
        ->check(quiet(CLI::IsMember({"swept", "stepped"})))
        ->type_name("swept|stepped")
        ->capture_default_str()
        ->group(hw);
    addProfileOption(*c, o->profileName)->group(hw);
    c->footer(kExitCodesHelp);
    return {c, [o] { return runReportingErrors("spectrum", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
