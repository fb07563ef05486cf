// `ringalign spectrum`: a design's computed drop and through spectra and its passband figures.
#include <cmath>
#include <iostream>
#include <memory>

#include "cli_app.hpp"
#include "error.hpp"
#include "metrics.hpp"

namespace ringalign::cli {

namespace {

struct SpectrumOptions {
    std::string design = "paper5";
    double startNm = 0, stopNm = 0;
    CLI::Option* startOption = nullptr;
    CLI::Option* stopOption = nullptr;
    int points = 20001;
    std::string csvPath;
    bool json = false;
};

void printFigures(const FilterDesign& design, const SpectrumOptions& o, double startNm, double stopNm,
                  const PassbandMetrics& m) {
    auto show = [](const char* label, double v, const char* unit) {
        std::cout << label;
        if (std::isfinite(v))
            std::cout << v << ' ' << unit << '\n';
        else
            std::cout << "not in range\n";
    };
    std::cout << "design " << (design.name.empty() ? "(unnamed)" : design.name) << ", " << design.ringCount()
              << " rings, " << o.points << " points " << startNm << "-" << stopNm << " nm\n";
    show("centre            ", m.centerNm, "nm");
    show("insertion loss    ", m.insertionLossDb, "dB");
    show("1 dB bandwidth    ", m.bw1dbNm, "nm");
    show("3 dB bandwidth    ", m.bw3dbNm, "nm");
    show("FSR               ", m.fsrNm, "nm");
    show("in-band ripple    ", m.rippleDb, "dB");
    show("thru extinction   ", m.thruExtinctionDb, "dB");
}

int run(const SpectrumOptions& o) {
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
    CLI::App* c = root.add_subcommand("spectrum", "Compute a design's drop and through spectra and passband figures");
    c->add_option("--design", o->design, "paper5, tworing or a design JSON file")
        ->type_name("D")
        ->capture_default_str();
    o->startOption = c->add_option("--start", o->startNm, "First wavelength, nm (default: lambda0 - 1.25 FSR)")
                         ->type_name("NM");
    o->stopOption =
        c->add_option("--stop", o->stopNm, "Last wavelength, nm (default: lambda0 + 1.25 FSR)")->type_name("NM");
    c->add_option("--points", o->points, "Wavelengths in the sweep")
        ->type_name("N")
        ->check(numberIn(3, 50000000))
        ->capture_default_str();
    c->add_option("--csv", o->csvPath, "Write wavelength_nm,drop_db,thru_db to FILE")->type_name("FILE");
    c->add_flag("--json", o->json,
                "Print the figures as one JSON object (center_nm, insertion_loss_db, fsr_nm, bw_1db_nm, "
                "bw_3db_nm, ripple_db, thru_extinction_db)");
    c->footer(kExitCodesHelp);
    return {c, [o] { return runReportingErrors("spectrum", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
