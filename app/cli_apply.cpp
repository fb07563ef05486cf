// `ringalign apply`: puts a session's heater codes back on the board, within
// the board's limit and --voltage-limit, and leaves them held with the
// watchdog off. Exit 0 applied, 2 bad arguments or session file, 3 a device error.
#include <algorithm>
#include <cmath>
#include <iostream>
#include <nlohmann/json.hpp>

#include "board_client.hpp"
#include "cli_app.hpp"
#include "error.hpp"
#include "hold_run.hpp"
#include "transport.hpp"

namespace ringalign::cli {

namespace {

struct ApplyOptions {
    std::string boardPort, sessionPath;
    double voltageLimitV = 0;
    CLI::Option* voltageLimitOption = nullptr;
    bool json = false;
};

int run(const ApplyOptions& o) {
    auto board = std::make_unique<devices::BoardClient>(devices::openTransport(o.boardPort, devices::SerialSettings{}));
    const devices::BoardInfo& info = board->info();
    const SessionSettings s = sessionSettings(o.sessionPath, -1);
    if (static_cast<int>(s.codes.size()) > info.channels)
        throw InputError(o.sessionPath + ": " + std::to_string(s.codes.size()) + " heater codes, the board drives " +
                         std::to_string(info.channels));
    const double codeMax = std::ldexp(1.0, info.dacBits) - 1.0;
    int limit = info.codeLimit;
    if (o.voltageLimitOption->count())
        limit = std::min(limit, static_cast<int>(std::floor(o.voltageLimitV / info.dacFullScaleV * codeMax + 1e-9)));
    std::vector<int> codes = board->codes();  // channels beyond the session's rings keep theirs
    std::vector<int> clamped;
    for (size_t i = 0; i < s.codes.size(); ++i) {
        const int code = static_cast<int>(std::lround(s.codes[i]));
        codes[i] = std::clamp(code, 0, std::max(limit, 0));
        if (codes[i] != code) clamped.push_back(static_cast<int>(i));
    }
    board->setCodes(codes);
    board->setWatchdogMs(0);  // a clean hand-over: the board holds the codes
    const std::vector<int> applied = board->codes();
    if (applied != codes) throw DeviceError("board " + board->port() + " reports other codes than were set");
    std::vector<double> volts;
    for (int c : applied) volts.push_back(info.dacFullScaleV * c / codeMax);
    for (int i : clamped)
        std::cerr << "ringalign apply: ring " << i + 1 << "'s code " << s.codes[i] << " is above the limit, set to "
                  << codes[i] << "\n";
    if (o.json) {
        std::cout << nlohmann::json{{"board", board->port()},
                                    {"session", o.sessionPath},
                                    {"codes", applied},
                                    {"voltages_v", volts},
                                    {"clamped_rings", clamped},
                                    {"code_limit", limit}}
                         .dump()
                  << std::endl;
    } else {
        std::cout << "applied to " << board->port() << ":";
        for (int c : applied) std::cout << ' ' << c;
        std::cout << " (watchdog off: the board holds them)\n";
    }
    return kExitOk;
}

}  // namespace

Command addApplyCommand(CLI::App& root) {
    auto o = std::make_shared<ApplyOptions>();
    CLI::App* c = root.add_subcommand(
        "apply",
        "Put a session's heater codes back on the controller board (limits enforced) and leave them held.\n"
        "  ringalign apply --board PORT --session FILE [--voltage-limit V]");
    c->add_option("--board", o->boardPort, "Controller board's serial port (or an emulator link)")
        ->required()
        ->type_name("PORT");
    c->add_option("--session", o->sessionPath, "Session file or journal whose codes to apply")
        ->required()
        ->type_name("FILE");
    o->voltageLimitOption = c->add_option("--voltage-limit", o->voltageLimitV,
                                          "Highest heater voltage, V (default: the board's own limit)")
                                ->type_name("V")
                                ->check(numberIn(0, 100));
    c->add_flag("--json", o->json, "Print what was applied as one JSON object");
    c->footer(std::string("A code above the limit is set to the limit (and said so on stderr). The watchdog "
                          "is switched off so the board keeps the codes after the link closes.\n") +
              kExitCodesHelp);
    return {c, [o] { return runReportingErrors("apply", [&] { return run(*o); }); }};
}

}  // namespace ringalign::cli
