// `ringalign align`: one headless alignment on a station, from a target
// wavelength. Exit 0 aligned, 1 not aligned, 2 bad arguments or input file,
// 3 a device or file error.
#include <cmath>
#include <iostream>
#include <memory>
#include <optional>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "cli_app.hpp"
#include "error.hpp"
#include "hardware_station.hpp"

namespace ringalign::cli {

namespace {

struct AlignOptions {
    double targetNm = 0;
    std::string method = "fast";
    std::string sessionPath;
    double voltageLimitV = 0;
    CLI::Option* voltageLimitOption = nullptr;
    bool json = false;
    bool sim = false;
    ChipSourceOptions chip;
    bool noModel = false;
    std::uint64_t noiseSeed = 1;
    std::string boardPort, laserPort, laserModel;
    int watchdogMs = devices::HardwareStationOptions{}.watchdogMs;
};

// The filter's design as the engineer knows it, for fast's model stage: the
// one given (--design), else what the simulated chip was made from (paper5 for
// the demo wafer, the chip file's own); none on hardware without --design.
std::optional<FilterDesign> modelDesign(const AlignOptions& o) {
    if (o.noModel) return std::nullopt;
    if (o.chip.designOption->count()) return loadDesign(o.chip.design);
    if (!o.sim) return std::nullopt;
    if (o.chip.fileOption->count()) return o.chip.make().design;
    return loadDesign("paper5");  // the demo wafer's and a random chip's default design
}

// The one place a station is made from the options. --sim: a simulated chip
// (demo die, random chip from a seed, or a chip file).
std::unique_ptr<Station> makeStation(const AlignOptions& o) {
    if (o.sim) {
        auto station = std::make_unique<ChipStation>(o.chip.make(), o.targetNm, o.noiseSeed);
        if (o.voltageLimitOption->count()) station->setVoltageLimitV(o.voltageLimitV);
        return station;
    }
    if (!o.boardPort.empty() || !o.laserPort.empty()) {  // real instruments (or `ringalign emulate`)
        if (o.boardPort.empty() || o.laserPort.empty() || o.laserModel.empty())
            throw UsageError("hardware needs --board PORT --laser PORT --laser-model M");
        devices::HardwareStationOptions h;
        h.voltageLimitV = o.voltageLimitOption->count() ? o.voltageLimitV : -1;
        h.watchdogMs = o.watchdogMs;
        devices::LaserOptions laserOptions;
        laserOptions.pollInterval = std::chrono::milliseconds(2);  // a stepped spectrum polls "settled?" often
        auto station = devices::HardwareStation::open(o.boardPort, o.laserPort, o.laserModel, h, {}, laserOptions);
        station->setWavelengthNm(o.targetNm);
        return station;
    }
    throw UsageError("choose a station: --sim, or --board PORT --laser PORT --laser-model M");
}

void printText(const AlignmentRun& run) {
    auto show = [](const char* label, double before, double after, const char* unit) {
        auto one = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("-"); };
        std::cout << label << one(before) << " -> " << one(after) << ' ' << unit << '\n';
    };
    std::cout << run.station << ", method " << run.method << ", target " << run.targetNm << " nm\n"
              << (run.result.aborted ? "aborted" : run.success ? "aligned" : "not aligned") << " after "
              << run.result.reads << " reads in " << run.result.seconds << " s\n";
    std::cout << "codes     ";
    for (double c : run.result.codes) std::cout << ' ' << c;
    std::cout << "\nvoltages  ";
    for (double v : run.voltagesV) std::cout << ' ' << v;
    std::cout << " V\n";
    show("centre          ", run.metricsBefore.centerNm, run.metricsAfter.centerNm, "nm");
    show("insertion loss  ", run.metricsBefore.insertionLossDb, run.metricsAfter.insertionLossDb, "dB");
    show("1 dB bandwidth  ", run.metricsBefore.bw1dbNm, run.metricsAfter.bw1dbNm, "nm");
    show("3 dB bandwidth  ", run.metricsBefore.bw3dbNm, run.metricsAfter.bw3dbNm, "nm");
    show("ripple          ", run.metricsBefore.rippleDb, run.metricsAfter.rippleDb, "dB");
    if (std::isfinite(run.phaseErrorRad))
        std::cout << "phase error      " << run.phaseErrorRad << " rad (drop " << run.dropShortfallDb
                  << " dB below the aligned filter's)\n";
}

}  // namespace

Command addAlignCommand(CLI::App& root) {
    auto o = std::make_shared<AlignOptions>();
    CLI::App* c = root.add_subcommand(
        "align",
        "Align a filter's resonances at a target wavelength, on a simulated chip or on hardware.\n"
        "  ringalign align --target NM --sim [--chip A|B|C|D | --seed N [--design D] | --chip-file FILE] ...\n"
        "  ringalign align --target NM --board PORT --laser PORT --laser-model M [--watchdog-ms MS] ...");
    c->add_option("--target", o->targetNm, "Reference wavelength to align the passband to, nm")
        ->required()
        ->type_name("NM")
        ->check(positiveNumber());
    addMethodOption(*c, o->method);
    c->add_option("--session", o->sessionPath,
                  "Session file to write (journaled to FILE.journal while the run goes on)")
        ->type_name("FILE");
    o->voltageLimitOption =
        c->add_option("--voltage-limit", o->voltageLimitV,
                      "Highest heater voltage, V (default: the DAC's full scale, 3 V, or the board's own limit)")
            ->type_name("V")
            ->check(numberIn(0, 100));
    c->add_flag("--json", o->json, "Print the result as one JSON object");

    const std::string sim = "Simulated station";
    auto* simFlag = c->add_flag("--sim", o->sim, "Align a simulated chip")->group(sim);
    o->chip.addTo(*c, sim, false);
    o->chip.designOption->description(
        "The filter's design (paper5, tworing or a design JSON file): a random chip's with --seed, and on "
        "any station the model fast fits its readings to (default: paper5 on the demo wafer, a chip file's "
        "own; none on hardware)");
    o->chip.designOption->group("Filter");
    c->add_flag("--no-model", o->noModel, "fast without the design's model: tune from the readings alone")
        ->group("Filter");
    c->add_option("--noise-seed", o->noiseSeed, "Seed of the simulated detector noise")
        ->type_name("N")
        ->capture_default_str()
        ->group(sim);

    const std::string hw = "Hardware station";
    auto* board = c->add_option("--board", o->boardPort, "Controller board's serial port (or an emulator link)")
                      ->type_name("PORT")
                      ->group(hw);
    auto* laser = c->add_option("--laser", o->laserPort, "Tunable laser's serial port (or an emulator link)")
                      ->type_name("PORT")
                      ->group(hw);
    c->add_option("--laser-model", o->laserModel, "Tunable laser model")
        ->check(quiet(CLI::IsMember(devices::laserModelNames())))
        ->type_name("santec-tsl570|keysight-8164b|santec-tsl550")
        ->group(hw);
    c->add_option("--watchdog-ms", o->watchdogMs,
                  "Host silence after which the board switches the heaters off during the run, ms (0: off)")
        ->type_name("MS")
        ->check(numberIn(0, 600000))
        ->capture_default_str()
        ->group(hw);
    simFlag->excludes(board)->excludes(laser);
    c->footer(std::string("Success on a simulator: the drop at the target within 0.2 dB of the perfectly "
                          "aligned filter's; on hardware: the passband's centre within 0.05 nm of the target "
                          "and its ripple under 1 dB.\n") +
              kExitCodesHelp);

    return {c, [o] {
                return runReportingErrors("align", [&] {
                    AlignmentRunOptions options;
                    options.targetNm = o->targetNm;
                    options.alignment.method = methodFromName(o->method);
                    options.alignment.fast.model.design = modelDesign(*o);
                    options.sessionPath = o->sessionPath;
                    std::unique_ptr<Station> station = makeStation(*o);
                    const AlignmentRun run = runAlignment(*station, options);
                    if (o->json)
                        std::cout << run.toJson().dump() << std::endl;
                    else
                        printText(run);
                    return run.success ? kExitOk : kExitNotAligned;
                });
            }};
}

}  // namespace ringalign::cli
