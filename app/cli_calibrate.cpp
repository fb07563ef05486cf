// `ringalign calibrate`: aligns the filter at the target (fast), then
// measures each heater's efficiency (v2pi) and the thermal crosstalk matrix
// from the readings (core/calibration.hpp), as one run (runAlignment) whose
// session keeps the measured calibration for `align --start-session`. Exit
// 0 measured, 1 not (the fit did not converge, or its residuals show the
// design's model did not find the chip), 2 bad arguments or input file, 3 a
// device or file error.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "alignment_run.hpp"
#include "calibration.hpp"
#include "cli_app.hpp"
#include "error.hpp"

namespace ringalign::cli {

namespace {

struct CalibrateOptions : StationOptions {
    double targetNm = 0;
    std::string sessionPath;
    CrosstalkStartOptions crosstalkStart;
    SessionLabels labels;
    bool json = false;
};

bool measured(const Calibration& c) {
    if (c.empty() || c.v2piUncertaintyV.size() != c.v2piV.size() || !c.hasCrosstalk()) return false;
    for (double s : c.v2piUncertaintyV)
        if (!std::isfinite(s)) return false;
    return true;
}

void printText(const std::string& station, const Calibration& c, long alignmentReads, bool aligned) {
    std::cout << station << ": " << (aligned ? "aligned" : "not aligned") << " in " << alignmentReads
              << " reads, calibrated in " << c.reads << " reads\n";
    for (int i = 0; i < c.ringCount(); ++i) {
        std::printf("ring %d  v2pi %.4f V", i + 1, c.v2piV[i]);
        if (i < static_cast<int>(c.v2piUncertaintyV.size())) std::printf(" +- %.4f", c.v2piUncertaintyV[i]);
        std::printf("   crosstalk");
        for (int j = 0; c.hasCrosstalk() && j < c.ringCount(); ++j) std::printf(" %7.4f", c.crosstalk(i, j));
        std::printf("\n");
    }
    std::fflush(stdout);
}

int run(const CalibrateOptions& o) {
    const std::optional<FilterDesign> design = o.knownDesign();
    if (!design && (!o.boardPort.empty() || !o.laserPort.empty()))
        throw UsageError("calibrate on hardware needs the filter's design: --design NAME|FILE");
    std::unique_ptr<Station> station = makeStation(o, o.targetNm);  // no station chosen: a usage error
    if (!design) throw UsageError("calibrate needs the filter's design: --design NAME|FILE");
    if (design->ringCount() != station->ringCount())
        throw InputError("the design has " + std::to_string(design->ringCount()) + " rings, the station " +
                         std::to_string(station->ringCount()));
    AlignmentRunOptions options;
    options.targetNm = o.targetNm;
    options.alignment.method = AlignmentMethod::Fast;
    options.alignment.fast.model.design = design;
    o.crosstalkStart.applyTo(options.alignment.fast, station->ringCount());
    options.spectrumBefore = options.spectrumAfter = false;  // the calibration's own reads say what it measured
    options.sessionPath = o.sessionPath;
    options.labels = o.labels;
    options.profile = o.profileRecord();
    options.measureCalibration = CalibrationOptions{};
    options.measureCalibration->design = *design;
    const AlignmentRun run = runAlignment(*station, options);
    const Calibration& c = run.calibration;
    // Trusted when the fit explains the readings: a filter left a little
    // short of aligned still reads sensitively along every heater's sweep.
    const bool ok = measured(c) && !run.result.aborted && !c.fitRejected();
    if (!run.success) std::cerr << "ringalign calibrate: the filter did not align; the calibration is from where it is\n";
    if (c.fitRejected())
        std::cerr << "ringalign calibrate: the fit leaves residuals of " << std::sqrt(c.reducedChiSquare)
                  << " times the noise (chi-square per degree of freedom " << c.reducedChiSquare
                  << "): the design's model did not find this chip, so the calibration is not trusted\n";
    if (o.json) {
        nlohmann::json j = {{"calibration", c.toJson()},
                            {"reads", c.reads},
                            {"alignment_reads", run.result.reads},
                            {"station", run.station},
                            {"target_nm", o.targetNm},
                            {"codes", run.result.codes},
                            {"aligned", run.success},
                            {"measured", ok}};
        if (!run.chip.is_null()) j["chip"] = run.chip;
        std::cout << j.dump() << std::endl;
    } else {
        printText(run.station, c, run.result.reads, run.success);
    }
    return ok ? kExitOk : kExitNotAligned;
}

}  // namespace

Command addCalibrateCommand(CLI::App& root) {
    auto o = std::make_shared<CalibrateOptions>();
    CLI::App* c = root.add_subcommand(
        "calibrate",
        "Measure each heater's efficiency (v2pi) and the thermal crosstalk matrix, with uncertainties.\n"
        "  ringalign calibrate --target NM --sim [--chip A|B|C|D | --seed N [--design D] | --chip-file FILE]\n"
        "  ringalign calibrate --target NM --board PORT --laser PORT --laser-model M --design D");
    c->add_option("--target", o->targetNm, "Wavelength the filter is aligned to before it is calibrated, nm")
        ->required()
        ->type_name("NM")
        ->check(positiveNumber());
    c->add_option("--session", o->sessionPath,
                  "Session file to write, every read journaled to FILE.journal meanwhile: its result holds the "
                  "aligned codes and the measured calibration, which align --start-session re-targets from")
        ->type_name("FILE");
    o->crosstalkStart.addTo(*c);
    addSessionLabelOptions(*c, o->labels);
    c->add_flag("--json", o->json, "Print calibration, reads, alignment_reads and, on a simulator, chip (the truth)");
    o->addTo(*c, "Simulated station", "Hardware station");
    o->simFlag->description("Calibrate a simulated chip");
    o->chip.designOption->description(
        "The filter's design (paper5, tworing or a design JSON file), whose response is fitted to the readings "
        "(default: paper5 on the demo wafer, a chip file's own; required on hardware)");
    o->chip.designOption->group("Filter");
    c->footer(std::string("The filter is aligned with fast first; the calibration then reads the noise, sweeps "
                          "every heater over its range and across its resonance, and fits the design's "
                          "response, in at most 80 reads per ring.\n") +
              kExitCodesHelp);
    return {c, [o] { return runReportingErrors("calibrate", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
