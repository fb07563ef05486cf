// `ringalign calibrate`: aligns the filter at the target (fast), then
// measures each heater's efficiency (v2pi) and the thermal crosstalk matrix
// from the readings (core/calibration.hpp). Exit 0 measured, 1 not measured
// (the filter did not align or the fit did not converge), 2 bad arguments or
// input file, 3 a device or file error.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include <nlohmann/json.hpp>

#include "alignment.hpp"
#include "calibration.hpp"
#include "chip.hpp"
#include "cli_app.hpp"
#include "error.hpp"

namespace ringalign::cli {

namespace {

struct CalibrateOptions : StationOptions {
    double targetNm = 0;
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
    AlignmentOptions alignment;
    alignment.method = AlignmentMethod::Fast;
    alignment.fast.model.design = design;
    const AlignmentResult aligned = align(*station, alignment);
    const long alignmentReads = station->readCount();
    CalibrationOptions options;
    options.design = *design;
    options.fullScaleV = station->voltageForCode(station->codeMax());
    options.fullScalePhaseGuessRad = aligned.fullScalePhaseRad;  // fast's estimate: one more start for the fit
    const Calibration c = measureCalibration(*station, options);
    station->setCodes(aligned.codes);  // left aligned, as found
    station->applySettings();
    const bool ok = measured(c) && !aligned.aborted;
    if (o.json) {
        nlohmann::json j = {{"calibration", c.toJson()},
                            {"reads", c.reads},
                            {"alignment_reads", alignmentReads},
                            {"station", station->description()},
                            {"target_nm", o.targetNm},
                            {"codes", aligned.codes},
                            {"measured", ok}};
        if (const SimulatedChip* chip = station->simulatedChip())
            j["chip"] = nlohmann::json::parse(chipToJson(chip->spec()));
        std::cout << j.dump() << std::endl;
    } else {
        printText(station->description(), c, alignmentReads, !aligned.aborted);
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
