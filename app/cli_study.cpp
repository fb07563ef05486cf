// `ringalign study`: the paper's robustness study, for either method.
#include <algorithm>
#include <cstdio>
#include <tuple>
#include <iostream>
#include <memory>
#include <thread>

#include "cli_app.hpp"
#include "error.hpp"
#include "study.hpp"

namespace ringalign::cli {

namespace {

struct StudyCommandOptions {
    int trials = 100;
    std::uint64_t seed = 1;
    std::string method = "paper";
    std::string mode = "ideal";
    int threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    std::string design = "paper5";
    CLI::Option* designOption = nullptr;
    std::string designs;       // "random": a random design per trial
    std::string rings = "2-12";  // their orders
    double targetNm = 1550.0;
    std::string crosstalk;  // "X" or "LO-HI"; empty: the chip generator's own
    bool json = false;
};

// "X" or "LO-HI": nearest-neighbour crosstalk fractions within [0, 1).
CrosstalkRange crosstalkRange(const std::string& text) {
    const auto dash = text.find('-');
    try {
        size_t used = 0;
        CrosstalkRange r;
        r.low = r.high = std::stod(text.substr(0, dash), &used);
        if (used != (dash == std::string::npos ? text.size() : dash)) throw std::invalid_argument(text);
        if (dash != std::string::npos) {
            r.high = std::stod(text.substr(dash + 1), &used);
            if (used != text.size() - dash - 1) throw std::invalid_argument(text);
        }
        r.validate();
        return r;
    } catch (const std::logic_error&) {
    } catch (const InputError&) {
    }
    throw UsageError("--crosstalk: '" + text +
                     "' is not a fraction in [0, 1) or a range LO-HI of them (e.g. 0.3 or 0.1-0.5)");
}

// "N" or "A-B" (orders), within 1..16.
std::pair<int, int> ringRange(const std::string& text) {
    const auto dash = text.find('-');
    try {
        size_t used = 0;
        const int low = std::stoi(text.substr(0, dash), &used);
        if (used != (dash == std::string::npos ? text.size() : dash)) throw std::invalid_argument(text);
        int high = low;
        if (dash != std::string::npos) {
            high = std::stoi(text.substr(dash + 1), &used);
            if (used != text.size() - dash - 1) throw std::invalid_argument(text);
        }
        if (low >= 1 && high <= 16 && low <= high) return {low, high};
    } catch (const std::logic_error&) {
    }
    throw UsageError("--rings: '" + text + "' is not an order or a range of orders within 1-16 (e.g. 2-12)");
}

void printGroups(const StudyResult& r) {
    auto row = [](const std::string& label, const StudyFigures& f) {
        std::printf("%-9s %7d %8.2f %% %9.0f %9.0f %9ld %11.1f\n", label.c_str(), f.trials, 100.0 * f.successRate,
                    f.readsMedian, f.readsP95, f.readsMax, f.readsMedianPerRing);
    };
    std::printf("%-9s %7s %10s %9s %9s %9s %11s\n", "group", "trials", "success", "median", "p95", "max",
                "median/N");
    for (const auto& [rings, f] : r.byRings) row(std::to_string(rings) + " rings", f);
    for (const auto& [response, f] : r.byResponse) row(response, f);
}

void printText(const StudyOptions& o, const StudyResult& r) {
    std::cout << "study: " << r.trials << " trials, method " << methodName(o.method) << ", "
              << studyModeName(o.mode) << " mode, seed " << o.seed << ", " << o.threads << " threads\n"
              << "success rate     " << 100.0 * r.successRate << " %\n"
              << "reads            median " << r.readsMedian << ", 95th percentile " << r.readsP95 << ", max "
              << r.readsMax << "\n"
              << "phase error      median " << r.phaseErrorMedian << " rad, max " << r.phaseErrorMax << " rad\n"
              << "time             " << r.seconds << " s\n";
    if (o.randomDesigns) {
        std::cout << "\n";
        printGroups(r);
    }
}

int run(const StudyCommandOptions& c) {
    StudyOptions o;
    o.trials = c.trials;
    o.seed = c.seed;
    o.method = methodFromName(c.method);
    o.mode = studyModeFromName(c.mode);
    o.threads = c.threads;
    o.design = c.design;
    if (c.designs == "random") {
        o.randomDesigns = true;
        std::tie(o.designRanges.minRings, o.designRanges.maxRings) = ringRange(c.rings);
    }
    o.targetNm = c.targetNm;
    if (!c.crosstalk.empty()) {
        if (o.mode != StudyMode::Hardware) throw UsageError("--crosstalk needs --mode hardware (ideal mode has no heaters)");
        o.crosstalk = crosstalkRange(c.crosstalk);
    }
    const StudyResult r = runStudy(o);
    if (c.json)
        std::cout << r.toJson().dump() << std::endl;
    else
        printText(o, r);
    return kExitOk;
}

}  // namespace

Command addStudyCommand(CLI::App& root) {
    auto o = std::make_shared<StudyCommandOptions>();
    CLI::App* c = root.add_subcommand(
        "study",
        "The paper's robustness study: many alignments from random starts (ideal mode: the paper's simulation; "
        "hardware mode: one random chip per trial)");
    c->add_option("--trials", o->trials, "Alignments to run")
        ->type_name("N")
        ->check(numberIn(1, 100000000))
        ->capture_default_str();
    c->add_option("--seed", o->seed, "Seed of the study (results depend on it alone)")
        ->type_name("S")
        ->capture_default_str();
    addMethodOption(*c, o->method);
    c->add_option("--mode", o->mode,
                  "ideal: phases set directly, no noise, success ||phi|| <= 0.02 rad; hardware: 8-bit heaters, "
                  "crosstalk, noise, success within 0.2 dB of the aligned drop")
        ->check(quiet(CLI::IsMember({"ideal", "hardware"})))
        ->type_name("ideal|hardware")
        ->capture_default_str();
    c->add_option("--threads", o->threads, "Worker threads (default: the machine's cores)")
        ->type_name("T")
        ->check(numberIn(1, 1024));
    o->designOption = c->add_option("--design", o->design, "paper5, tworing or a design JSON file")
                          ->type_name("D")
                          ->capture_default_str();
    auto* designs = c->add_option("--designs", o->designs,
                                  "random: a random design per trial (order, Butterworth or Chebyshev, band, "
                                  "ring length, loss), figures per order and for flat and rippled designs")
                        ->check(quiet(CLI::IsMember({"random"})))
                        ->type_name("random")
                        ->excludes(o->designOption);
    c->add_option("--rings", o->rings, "Orders of the random designs: N or A-B")
        ->type_name("A-B")
        ->needs(designs)
        ->capture_default_str();
    c->add_option("--target", o->targetNm, "Hardware mode's reference wavelength, nm")
        ->type_name("NM")
        ->check(positiveNumber())
        ->capture_default_str();
    c->add_option("--crosstalk", o->crosstalk,
                  "Hardware mode: every chip's nearest-neighbour thermal crosstalk, a fraction X, or LO-HI for one "
                  "drawn per trial (rings d apart get X^d; default: the generator's 2-5 %)")
        ->type_name("X|LO-HI");
    c->add_flag("--json", o->json,
                "Print one JSON object: trials, success_rate, reads_median, reads_p95, reads_max, "
                "phase_error_median, phase_error_max, seconds, by_rings and by_response (random designs), crosstalk");
    c->footer(kExitCodesHelp);
    return {c, [o] { return runReportingErrors("study", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
