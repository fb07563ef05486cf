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
#include "hold_run.hpp"  // sessionSettings

namespace ringalign::cli {

namespace {

struct AlignOptions : StationOptions {
    double targetNm = 0;
    std::string method = "fast";
    std::string sessionPath;
    std::string startSession;
    CrosstalkStartOptions crosstalkStart;
    SessionLabels labels;
    bool json = false;
    bool noModel = false;
    std::string spectra = "both";
    int spectrumPoints = 1601;
    CLI::Option* spectrumPointsOption = nullptr;
};

// What --start-session gives the re-targeting, or nothing (said on stderr)
// when the session cannot predict the codes: a normal alignment follows.
std::optional<RetargetOptions> retargetFrom(const AlignOptions& o, const Station& station) {
    const double fullScaleV = station.voltageForCode(station.codeMax());
    const SessionSettings s = sessionSettings(o.startSession, station.ringCount(), fullScaleV);
    auto fallBack = [&](const std::string& why) {
        std::cerr << "ringalign align: " << o.startSession << " " << why << "; aligning from scratch\n";
        return std::nullopt;
    };
    if (s.calibration.empty()) return fallBack("holds no heater calibration");
    if (s.calibration.fitRejected())
        return fallBack("holds a calibration whose fit did not explain its readings (chi-square per degree of freedom " +
                        std::to_string(s.calibration.reducedChiSquare) + ")");
    if (!std::isfinite(s.targetNm)) return fallBack("holds no target wavelength");
    const std::optional<FilterDesign> design = o.knownDesign();
    if (!design) return fallBack("cannot be re-targeted without the filter's design (--design)");
    RetargetOptions r;
    r.startCodes = s.codes;
    r.calibration = s.calibration;
    r.fromTargetNm = s.targetNm;
    r.design = *design;
    return r;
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
    c->add_option("--start-session", o->startSession,
                  "Re-target from this aligned session: its final codes and heater calibration predict the codes "
                  "at --target, then a short polish (without a calibration: a normal alignment)")
        ->type_name("FILE");
    o->crosstalkStart.addTo(*c);
    addSessionLabelOptions(*c, o->labels);
    c->add_flag("--json", o->json, "Print the result as one JSON object");
    c->add_option("--spectra", o->spectra,
                  "Spectra of target +- 3 nm (or the profile's span) measured around the run: before and after it, after only, or none "
                  "(on hardware, success is then the run finishing)")
        ->check(quiet(CLI::IsMember({"none", "after", "both"})))
        ->type_name("none|after|both")
        ->capture_default_str();
    o->spectrumPointsOption =
        c->add_option("--spectrum-points", o->spectrumPoints,
                      "Points in each spectrum (default: the profile's; else 1601 on hardware, 401 of them when "
                      "stepped; 3001 on a simulator)")
            ->type_name("N")
            ->check(numberIn(3, 8192));

    const std::string sim = "Simulated station";
    o->addTo(*c, sim, "Hardware station");
    o->simFlag->description("Align a simulated chip");
    o->chip.designOption->description(
        "The filter's design (paper5, tworing or a design JSON file): a random chip's with --seed, and on "
        "any station the model fast fits its readings to (default: paper5 on the demo wafer, a chip file's "
        "own; none on hardware)");
    o->chip.designOption->group("Filter");
    c->add_flag("--no-model", o->noModel, "fast without the design's model: tune from the readings alone")
        ->group("Filter");
    c->footer(std::string("Success on a simulator: the drop at the target within 0.2 dB of the perfectly "
                          "aligned filter's; on hardware: the passband's centre within 0.05 nm of the target "
                          "and its ripple under 1 dB.\n") +
              kExitCodesHelp);

    return {c, [o] {
                return runReportingErrors("align", [&] {
                    AlignmentRunOptions options;
                    options.targetNm = o->targetNm;
                    options.alignment.method = methodFromName(o->method);
                    options.alignment.fast.model.design = o->noModel ? std::nullopt : o->knownDesign();
                    options.sessionPath = o->sessionPath;
                    options.profile = o->profileRecord();
                    if (const StationProfile* profile = o->profile()) {  // its span and points, unless told
                        options.spectrumHalfWidthNm = profile->sweepHalfWidthNm;
                        options.spectrumPoints = profile->sweepPoints;
                    }
                    if (o->spectrumPointsOption->count() || (!o->sim && !o->profile()))
                        options.spectrumPoints = o->spectrumPoints;
                    if (o->spectrumPointsOption->count()) o->maxSpectrumPoints = o->spectrumPoints;  // stepped too
                    options.spectrumBefore = o->spectra == "both";
                    options.spectrumAfter = o->spectra != "none";
                    options.labels = o->labels;
                    std::unique_ptr<Station> station = makeStation(*o, o->targetNm);
                    o->crosstalkStart.applyTo(options.alignment.fast, station->ringCount());
                    if (!o->startSession.empty()) options.retarget = retargetFrom(*o, *station);
                    const AlignmentRun run = runAlignment(*station, options);
                    for (const HeaterLimit& l : run.limits) std::cerr << "ringalign align: " << l.message() << "\n";
                    if (o->json)
                        std::cout << run.toJson().dump() << std::endl;
                    else
                        printText(run);
                    return run.success ? kExitOk : kExitNotAligned;
                });
            }};
}

}  // namespace ringalign::cli
