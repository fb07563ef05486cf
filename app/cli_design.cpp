// `ringalign design`: a series-coupled design from a filter specification
// (low-pass prototype, coupled-resonator synthesis, refined on the exact
// response). Exit 0 when the design's computed spectrum meets the spec, 1 when
// it cannot, 2 for a malformed spec.
#include <cmath>
#include <fstream>
#include <iostream>
#include <memory>

#include "alignment_run.hpp"  // FileError
#include "cli_app.hpp"
#include "error.hpp"
#include "filter_synthesis.hpp"

namespace ringalign::cli {

namespace {

struct DesignOptions {
    DesignSpec spec;
    std::string response = "butterworth";
    std::string outputPath;
    bool json = false;
};

void writeDesignFile(const FilterDesign& design, const std::string& path) {
    const std::string tmp = path + ".tmp";
    {
        std::ofstream out(tmp);
        out << designToJson(design) << "\n";
        if (!out.good()) throw FileError("cannot write " + path);
    }
    if (std::rename(tmp.c_str(), path.c_str()) != 0) {
        std::remove(tmp.c_str());
        throw FileError("cannot write " + path);
    }
}

void printText(const DesignSpec& spec, const SynthesisResult& r) {
    auto figure = [](double v) { return std::isfinite(v) ? std::to_string(v) : std::string("-"); };
    std::cout << spec.rings << "-ring " << responseShapeName(spec.response) << " design, "
              << (r.met ? "meets the specification" : "does NOT meet the specification") << "\n"
              << "kappa            ";
    for (double k : r.design.kappa) std::cout << ' ' << k;
    std::cout << "\nring length       " << r.design.ringLengthUm << " um\n"
              << "3 dB bandwidth    " << figure(r.achieved.bw3dbNm) << " nm (asked " << spec.bandwidth3dbNm << ")\n"
              << "ripple            " << figure(r.achieved.rippleDb) << " dB (asked " << spec.targetRippleDb() << ")\n"
              << "FSR               " << figure(r.achieved.fsrNm) << " nm (asked " << r.targetFsrNm << ")\n"
              << "1 dB bandwidth    " << figure(r.achieved.bw1dbNm) << " nm\n"
              << "insertion loss    " << figure(r.achieved.insertionLossDb) << " dB\n";
}

int run(DesignOptions& o) {
    o.spec.response = responseShapeFromName(o.response);
    if (o.spec.name.empty())
        o.spec.name = std::to_string(o.spec.rings) + "-ring " + o.response;
    o.spec.validate();
    const SynthesisResult r = synthesizeDesign(o.spec);
    if (o.json)
        std::cout << r.toJson().dump() << std::endl;
    else
        printText(o.spec, r);
    if (!r.met) {
        std::cerr << "ringalign design: the specification cannot be met: " << r.reason << "\n";
        return kExitNotAligned;
    }
    if (!o.outputPath.empty()) writeDesignFile(r.design, o.outputPath);
    return kExitOk;
}

}  // namespace

Command addDesignCommand(CLI::App& root) {
    auto o = std::make_shared<DesignOptions>();
    DesignSpec& s = o->spec;
    CLI::App* c = root.add_subcommand(
        "design",
        "Synthesise a series-coupled N-ring design from a specification (Butterworth or Chebyshev low-pass "
        "prototype, refined on the exact response until its spectrum meets the spec)");
    c->add_option("--rings", s.rings, "Rings (filter order)")
        ->required()->type_name("N")->check(numberIn(1, 16));
    c->add_option("--response", o->response, "Passband shape")
        ->check(quiet(CLI::IsMember({"butterworth", "chebyshev"})))
        ->type_name("butterworth|chebyshev")->capture_default_str();
    c->add_option("--ripple-db", s.rippleDb, "Chebyshev in-band ripple, dB")
        ->type_name("R")->check(numberIn(0.001, 1.0))->capture_default_str();
    c->add_option("--bandwidth-nm", s.bandwidth3dbNm, "3 dB band of the drop port, nm")
        ->required()->type_name("B")->check(positiveNumber());
    auto* fsr = c->add_option("--fsr-nm", s.fsrNm, "Free spectral range, nm (sets the ring length)")
                    ->type_name("F")->check(positiveNumber());
    auto* length = c->add_option("--ring-length-um", s.ringLengthUm, "Ring circumference, um")
                       ->type_name("L")->check(positiveNumber())->excludes(fsr);
    c->add_option("--loss-db-per-cm", s.lossDbPerCm, "Waveguide propagation loss, dB/cm")
        ->type_name("X")->check(numberIn(0, 1000))->capture_default_str();
    c->add_option("--lambda0-nm", s.lambda0Nm, "Design wavelength (where neff is given), nm")
        ->type_name("NM")->check(positiveNumber())->capture_default_str();
    c->add_option("--neff", s.neff, "Effective index at lambda0")
        ->type_name("N")->check(positiveNumber())->capture_default_str();
    c->add_option("--ng", s.ng, "Group index")->type_name("N")->check(positiveNumber())->capture_default_str();
    c->add_option("--name", s.name, "Name written into the design (default: from the order and response)")
        ->type_name("TEXT");
    c->add_option("--output", o->outputPath, "Write the design JSON here (for --design FILE), only if the spec is met")
        ->type_name("FILE");
    c->add_flag("--json", o->json,
                "Print one JSON object: met, reason, design, achieved (the keys of spectrum --json), "
                "target_fsr_nm, prototype_g, initial_kappa");
    c->footer(std::string("One of --fsr-nm and --ring-length-um is needed. Tolerances: 3 dB band within 5 %, "
                          "ripple within 0.05 dB, FSR within 2 %.\n") +
              kExitCodesHelp);
    return {c, [o, fsr, length] {
                return runReportingErrors("design", [&] {
                    if (!fsr->count() && !length->count()) throw UsageError("give --fsr-nm F or --ring-length-um L");
                    return run(*o);
                });
            }};
}

}  // namespace ringalign::cli
