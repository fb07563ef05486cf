// `ringalign hold`: align (or start from a session's codes), then keep the
// filter aligned while the chip drifts. Exit 0 held, 1 lost, 2 bad arguments
// or input file, 3 a device or file error.
#include <csignal>
#include <iostream>

#include "cli_app.hpp"
#include "error.hpp"
#include "hold_run.hpp"

namespace ringalign::cli {

namespace {

volatile std::sig_atomic_t interrupted = 0;
extern "C" void onInterrupt(int) { interrupted = 1; }

struct HoldCliOptions : StationOptions {
    double targetNm = 0;
    std::string startSession;
    double seconds = 60;
    CLI::Option* secondsOption = nullptr;
    double maxReadsPerSecond = 1000;
    std::string sessionPath;
    SessionLabels labels;
    bool json = false;
};

void printText(const HoldRun& run) {
    std::cout << run.station << ", target " << run.targetNm << " nm\n"
              << (run.hold.aborted ? "aborted" : run.hold.lost ? "lost the filter" : "held") << " for "
              << run.hold.seconds << " s: " << run.hold.lockReads << " reads, " << run.hold.relocks.size()
              << " relocks, " << run.hold.realignments << " re-alignments\n";
    if (std::isfinite(run.fractionWithin02Db))
        std::cout << "within 0.2 dB " << 100 * run.fractionWithin02Db << " % of the time, within 0.5 dB "
                  << 100 * run.fractionWithin05Db << " %, worst " << run.worstShortfallDb << " dB; temperature "
                  << run.temperatureChangeK << " K (span " << run.temperatureSpanK << " K)\n";
    std::cout << "codes     ";
    for (double c : run.hold.codes) std::cout << ' ' << c;
    std::cout << "\n";
}

}  // namespace

Command addHoldCommand(CLI::App& root) {
    auto o = std::make_shared<HoldCliOptions>();
    CLI::App* c = root.add_subcommand(
        "hold",
        "Align a filter, then keep it aligned while the chip drifts (relocking rings whose heater runs out).\n"
        "  ringalign hold --target NM --sim [chip options as align] [--drift PROFILE] [--seconds S] ...\n"
        "  ringalign hold --target NM --board PORT --laser PORT --laser-model M [--seconds S] ...");
    c->add_option("--target", o->targetNm, "Reference wavelength the passband is held at, nm")
        ->required()
        ->type_name("NM")
        ->check(positiveNumber());
    c->add_option("--start-session", o->startSession,
                  "Start from this session's codes (and its heater calibration, if a hold's) instead of aligning")
        ->type_name("FILE");
    o->secondsOption = c->add_option("--seconds", o->seconds,
                                     "How long to hold, s (simulated time on a simulator; hardware: until "
                                     "SIGINT when not given)")
                           ->type_name("S")
                           ->check(numberIn(0, 1e7))
                           ->capture_default_str();
    c->add_option("--max-reads-per-second", o->maxReadsPerSecond, "The read budget of the lock")
        ->type_name("R")
        ->check(numberIn(1, 1e6))
        ->capture_default_str();
    c->add_option("--session", o->sessionPath, "Session file to write (every read journaled to FILE.journal)")
        ->type_name("FILE");
    addSessionLabelOptions(*c, o->labels);
    c->add_flag("--json", o->json, "Print the result as one JSON object");
    o->addTo(*c, "Simulated station", "Hardware station");
    o->simFlag->description("Hold a simulated chip");
    c->footer(std::string("Exit 0 when the lock held, 1 when it lost the filter for longer than it could "
                          "recover. On hardware the heaters are left as they are at the end.\n") +
              kExitCodesHelp);

    return {c, [o] {
                return runReportingErrors("hold", [&] {
                    std::unique_ptr<Station> station = makeStation(*o, o->targetNm);
                    HoldRunOptions options;
                    options.targetNm = o->targetNm;
                    options.hold.maxReadsPerSecond = o->maxReadsPerSecond;
                    options.alignment.fast.model.design = o->knownDesign();
                    options.sessionPath = o->sessionPath;
                    options.labels = o->labels;
                    options.profile = o->profileRecord();
                    options.seconds = o->sim || o->secondsOption->count() ? o->seconds : 0;
                    if (!o->startSession.empty()) {
                        const double fullScaleV = station->voltageForCode(station->codeMax());
                        const SessionSettings s = sessionSettings(o->startSession, station->ringCount(), fullScaleV);
                        options.startCodes = s.codes;
                        if (!s.calibration.empty() && !s.calibration.fitRejected())
                            options.hold.fullScalePhaseRad = s.calibration.fullScalePhaseRad(fullScaleV);
                    }
                    interrupted = 0;
                    std::signal(SIGINT, onInterrupt);
                    std::signal(SIGTERM, onInterrupt);
                    options.stopRequested = [] { return interrupted != 0; };
                    const HoldRun run = runHold(*station, options);
                    if (o->json)
                        std::cout << run.toJson().dump() << std::endl;
                    else
                        printText(run);
                    return run.held() ? kExitOk : kExitNotAligned;
                });
            }};
}

}  // namespace ringalign::cli
