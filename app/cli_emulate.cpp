// `ringalign emulate`: the virtual probe station. Two ptys behind symlinks, the
// board protocol (the firmware's own core) and a laser's command set, over one
// simulated chip, until SIGINT or SIGTERM. Fault options for tests.
#include <csignal>
#include <cmath>
#include <iostream>
#include <memory>
#include <thread>

#include "chip.hpp"
#include "cli_app.hpp"
#include "emulator.hpp"
#include "error.hpp"
#include "filter_design.hpp"
#include "laser.hpp"

namespace ringalign::cli {

namespace {

volatile std::sig_atomic_t stopRequested = 0;
extern "C" void onStopSignal(int) { stopRequested = 1; }

struct EmulateOptions {
    std::string boardLink, laserLink;
    std::string laserModel = "santec-tsl570";
    ChipSourceOptions chip;
    std::uint64_t noiseSeed = 1;
    DriftOptions drift;
    double voltageLimitV = 0;
    CLI::Option* voltageLimitOption = nullptr;
    double latencyMs = 0;
    int laserTuneMs = 30;
    CLI::Option* laserTuneOption = nullptr;
    long closeBoardAfter = -1, garbageEvery = 0, staleEvery = 0, delayEvery = 0, laserFaultAfter = -1;
    int delayMs = 0;
    bool noTriggerCable = false;
};

devices::EmulatorOptions emulatorOptions(const EmulateOptions& e) {
    devices::EmulatorOptions o;
    o.chip = e.chip.make();
    if (e.voltageLimitOption->count()) {
        if (!(e.voltageLimitV <= o.chip.vMax))
            throw UsageError("--voltage-limit must be between 0 and the DAC full scale (" +
                             std::to_string(o.chip.vMax) + " V)");
        o.chip.voltageLimitV = e.voltageLimitV;
    }
    o.noiseSeed = e.noiseSeed;
    o.drift = e.drift.make();
    o.driftSeed = e.drift.seed;
    o.laserModel = e.laserModel;
    o.boardLink = e.boardLink;
    o.laserLink = e.laserLink;
    o.latency = std::chrono::microseconds(std::lround(e.latencyMs * 1000));
    if (e.laserTuneOption->count()) {
        o.laser.tuneTime = std::chrono::milliseconds(e.laserTuneMs);
        o.laser.ldOnTime = o.laser.tuneTime;
    }
    devices::EmulatorFaults& f = o.faults;
    f.closeBoardAfter = e.closeBoardAfter;
    f.garbageEvery = e.garbageEvery;
    f.staleEvery = e.staleEvery;
    f.delayEvery = e.delayEvery;
    f.delay = std::chrono::milliseconds(e.delayMs);
    f.laserFaultAfter = e.laserFaultAfter;
    f.triggerCableMissing = e.noTriggerCable;
    if (f.delayEvery > 0 && f.delay.count() == 0) throw UsageError("--delay-every needs --delay-ms");
    return o;
}

int run(const EmulateOptions& e) {
    const devices::EmulatorOptions o = emulatorOptions(e);
    std::signal(SIGINT, onStopSignal);
    std::signal(SIGTERM, onStopSignal);
    devices::Emulator emulator(o);
    emulator.start();
    std::cout << "board " << o.boardLink << " (" << o.chip.ringCount() << " heaters, code limit "
              << emulator.codeLimit() << ")\n"
              << "laser " << o.laserLink << " (" << o.laserModel << ")\n"
              << "chip " << (o.chip.name.empty() ? "(unnamed)" : o.chip.name) << "\n"
              << "ready" << std::endl;
    while (!stopRequested) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    emulator.stop();
    std::cout << "stopped after " << emulator.boardRequests() << " board and " << emulator.laserRequests()
              << " laser requests" << std::endl;
    return kExitOk;  // the emulator's destructor removes the links
}

void addFaultOptions(CLI::App& c, EmulateOptions& o) {
    const std::string g = "Faults (for tests)";
    c.add_option("--close-board-after", o.closeBoardAfter, "Hang up the board link after K replies (-1: never)")
        ->type_name("K")->check(numberIn(-1L, 1L << 40))->capture_default_str()->group(g);
    c.add_option("--garbage-every", o.garbageEvery, "Send garbage before every K-th reply (0: never)")
        ->type_name("K")->check(numberIn(0L, 1L << 40))->capture_default_str()->group(g);
    c.add_option("--stale-every", o.staleEvery, "Repeat the previous reply before every K-th (0: never)")
        ->type_name("K")->check(numberIn(0L, 1L << 40))->capture_default_str()->group(g);
    c.add_option("--delay-every", o.delayEvery, "Hold back every K-th reply (0: never)")
        ->type_name("K")->check(numberIn(0L, 1L << 40))->capture_default_str()->group(g);
    c.add_option("--delay-ms", o.delayMs, "How long --delay-every holds a reply back, ms")
        ->type_name("MS")->check(numberIn(0, 600000))->capture_default_str()->group(g);
    c.add_option("--laser-fault-after", o.laserFaultAfter,
                 "The laser reports an LD temperature fault after K requests (-1: never)")
        ->type_name("K")->check(numberIn(-1L, 1L << 40))->capture_default_str()->group(g);
    c.add_flag("--no-trigger-cable", o.noTriggerCable,
               "The laser's trigger output reaches no board input: a swept spectrum is cut short")
        ->group(g);
}

}  // namespace

Command addEmulateCommand(CLI::App& root) {
    auto o = std::make_shared<EmulateOptions>();
    CLI::App* c = root.add_subcommand(
        "emulate",
        "The virtual probe station: serves the controller board and a tunable laser on two pseudo-terminals "
        "(symlinked at the LINK paths) over one simulated chip; prints 'ready', runs until SIGINT or SIGTERM. "
        "Every byte is paced at its link's baud rate (board 115200, laser 9600) and the laser's trigger output "
        "clocks the board's capture");
    c->add_option("--board", o->boardLink, "Path for the board link's symlink")->required()->type_name("LINK");
    c->add_option("--laser", o->laserLink, "Path for the laser link's symlink")->required()->type_name("LINK");
    c->add_option("--laser-model", o->laserModel, "Laser whose command set is served")
        ->check(quiet(CLI::IsMember(devices::laserModelNames())))
        ->type_name("santec-tsl570|keysight-8164b|santec-tsl550")
        ->capture_default_str();
    o->chip.addTo(*c, "Chip");
    c->add_option("--noise-seed", o->noiseSeed, "Seed of the detector noise")
        ->type_name("N")->capture_default_str()->group("Chip");
    o->drift.addTo(*c, "Chip");
    o->voltageLimitOption = c->add_option("--voltage-limit", o->voltageLimitV,
                                          "The board's heater limit, V (default: the DAC's full scale)")
                                ->type_name("V")
                                ->check(numberIn(0, 100));
    c->add_option("--latency-ms", o->latencyMs, "Delay before every reply, ms")
        ->type_name("MS")->check(numberIn(0.0, 10000.0))->capture_default_str();
    o->laserTuneOption = c->add_option("--laser-tune-ms", o->laserTuneMs, "Time a wavelength change takes, ms")
                             ->type_name("MS")
                             ->check(numberIn(0, 60000))
                             ->capture_default_str();
    addFaultOptions(*c, *o);
    c->footer(kExitCodesHelp);
    return {c, [o] { return runReportingErrors("emulate", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
