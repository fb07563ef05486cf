// ringalign: the window, or one of the headless commands. No logic of its own:
// the command line is defined here and in the cli_*.cpp files (CLI11).
#include <iostream>
#include <map>
#include <string>
#include <vector>

#include "cli_app.hpp"

#ifdef RINGALIGN_WITH_GUI
#include "gui_main.hpp"
#endif

namespace {

const char* const kForms =
    "Forms:\n"
    "  ringalign [--demo] [--log-file FILE] [FILE...]      the window (FILE: session files or journals)\n"
    "  ringalign --screenshot OUT.png [--demo [--align NM [--hold S [--hold-drift PROFILE]]] | FILE]\n"
    "  ringalign spectrum [--design D] [--start NM --stop NM --points N] [--csv FILE] [--json]\n"
    "  ringalign design --rings N --response butterworth|chebyshev [--ripple-db R] --bandwidth-nm B\n"
    "                  (--fsr-nm F | --ring-length-um L) [--loss-db-per-cm X] [--output FILE] [--json]\n"
    "  ringalign align --target NM --sim [--chip A|B|C|D | --seed N [--design D] | --chip-file FILE]\n"
    "                  [--method fast|paper] [--session FILE] [--noise-seed N] [--voltage-limit V]\n"
    "                  [--drift PROFILE] [--read-time-us T] [--json]\n"
    "                  [--sample-id TEXT] [--operator TEXT] [--notes TEXT]\n"
    "  ringalign align --target NM --board PORT --laser PORT --laser-model M\n"
    "                  [--method fast|paper] [--design D] [--session FILE] [--voltage-limit V] [--watchdog-ms MS]\n"
    "                  [--start-session FILE] [--crosstalk-from FILE | --crosstalk-guess X] [--json]\n"
    "  ringalign calibrate --target NM (--sim [chip options] | --board PORT --laser PORT --laser-model M\n"
    "                  --design D) [--crosstalk-from FILE | --crosstalk-guess X] [--session FILE] [--json]\n"
    "  ringalign study --trials N --seed S --method fast|paper --mode ideal|hardware\n"
    "                  [--design D | --designs random [--rings 2-12]] [--target NM]\n"
    "                  [--threads T] [--json]\n"
    "  ringalign tables [--method fast|paper] [--repeats N] [--json]\n"
    "  ringalign emulate --board LINK --laser LINK [--laser-model M] [--chip ... | --seed N | --chip-file FILE]\n"
    "                  [--drift PROFILE] [fault options]\n"
    "  ringalign hold --target NM (--sim [chip options as align] | --board PORT --laser PORT --laser-model M)\n"
    "                  [--start-session FILE] [--drift PROFILE] [--seconds S] [--read-time-us T]\n"
    "                  [--session FILE] [--json]\n"
    "  ringalign apply --board PORT --session FILE [--voltage-limit V] [--json]\n"
    "  ringalign ports [--json]\n"
    "  ringalign export SESSION [--hdf5 FILE] [--csv FILE]\n"
    "'ringalign COMMAND --help' lists a command's options with their units and defaults.\n";

struct GuiCommandLine {
    bool demo = false;
    std::string screenshotPath;
    double alignNm = 0;
    CLI::Option* screenshotOption = nullptr;
    CLI::Option* alignOption = nullptr;
    double holdSeconds = 0;
    std::string holdDrift = "ramp:1";
    CLI::Option* holdOption = nullptr;
    std::vector<std::string> files;
    std::string logFile;
    bool man = false;
};

void addWindowOptions(CLI::App& root, GuiCommandLine& gui) {
    const std::string g = "Window";
    auto* demo = root.add_flag("--demo", gui.demo, "Open on the simulated demo wafer (die A connected)")->group(g);
    gui.screenshotOption = root.add_option("--screenshot", gui.screenshotPath,
                                           "Render the window offscreen to a PNG and exit (0 aligned or shown, "
                                           "1 not aligned, 3 file not written)")
                               ->type_name("OUT.png")
                               ->group(g);
    gui.alignOption = root.add_option("--align", gui.alignNm, "With --screenshot --demo: align to NM first, nm")
                          ->type_name("NM")
                          ->check(ringalign::cli::numberIn(1260.0, 1675.0))
                          ->needs(gui.screenshotOption)
                          ->needs(demo)
                          ->group(g);
    gui.holdOption = root.add_option("--hold", gui.holdSeconds,
                                     "With --screenshot --demo --align NM: then hold for S seconds of simulated time")
                         ->type_name("S")
                         ->check(ringalign::cli::numberIn(0.1, 3600.0))
                         ->needs(gui.alignOption)
                         ->group(g);
    root.add_option("--hold-drift", gui.holdDrift, "The demo die's drift during --hold (profiles as hold --drift)")
        ->type_name("PROFILE")
        ->capture_default_str()
        ->needs(gui.holdOption)
        ->group(g);
    root.add_option("files", gui.files, "Session files or journals to open, one window each")
        ->type_name("FILE...")
        ->check(ringalign::cli::quiet(CLI::ExistingFile))
        ->excludes(demo)
        ->group(g);
    root.add_option("--log-file", gui.logFile,
                    "Where the window's log goes as well as its pane, rotated at 1 MB, 3 old files kept "
                    "(default: ~/.local/share/RingAlign/RingAlign/logs/ringalign.log)")
        ->type_name("FILE")
        ->group(g);
    root.add_flag("--man", gui.man, "Print the man page (roff) and exit")->group("");  // for the build
}

// The subcommand being parsed when an error or --help came, or the root.
const CLI::App& selectedCommand(const CLI::App& root) {
    const auto chosen = root.get_subcommands();
    return chosen.empty() ? root : *chosen.front();
}

int reportParseError(const CLI::App& root, const CLI::ParseError& e) {
    const CLI::App& where = selectedCommand(root);
    const std::string me = &where == &root ? "ringalign: " : "ringalign " + where.get_name() + ": ";
    std::vector<std::string> extras = where.remaining();
    if (extras.empty()) extras = root.remaining();
    std::string reason = e.what();
    if (dynamic_cast<const CLI::ExtrasError*>(&e) && !extras.empty())
        reason = (extras.front().rfind("-", 0) == 0 ? "unknown option " : "unexpected argument ") + extras.front();
    else if (dynamic_cast<const CLI::ArgumentMismatch*>(&e) && reason.find(':') != std::string::npos)
        reason = reason.substr(0, reason.find(':')) + " needs a value";
    std::cerr << me << reason << "\n\n" << (&where == &root ? root.help() : where.help("ringalign"));
    return ringalign::cli::kExitUsage;
}

}  // namespace

int main(int argc, char** argv) {
    using namespace ringalign::cli;
    CLI::App root("RingAlign aligns the resonances of series-coupled microring filters from the drop-port "
                  "photodetector alone, on a probe station (controller board and tunable laser on serial "
                  "ports) or on simulated chips.",
                  "ringalign");
    root.set_version_flag("--version", "ringalign " RINGALIGN_VERSION, "Print the version and exit");
    root.require_subcommand(0, 1);
    root.footer(std::string(kForms) + kExitCodesHelp);
    GuiCommandLine gui;
    addWindowOptions(root, gui);
    std::map<const CLI::App*, CommandBody> bodies;
    for (auto add : {addSpectrumCommand, addDesignCommand, addAlignCommand, addStudyCommand, addTablesCommand,
                     addEmulateCommand, addPortsCommand, addHoldCommand, addApplyCommand, addExportCommand,
                     addCalibrateCommand}) {
        const Command command = add(root);
        bodies[command.parser] = command.run;
    }
    try {
        root.parse(argc, argv);
    } catch (const CLI::CallForHelp&) {
        std::cout << root.help();  // the chosen subcommand's, if one was given
        return kExitOk;
    } catch (const CLI::CallForVersion& e) {
        std::cout << e.what() << "\n";
        return kExitOk;
    } catch (const CLI::ParseError& e) {
        return reportParseError(root, e);
    }
    if (gui.man) {
        std::cout << manPage(root, RINGALIGN_VERSION);
        return kExitOk;
    }
    const auto chosen = root.get_subcommands();
    if (!chosen.empty()) {
        if (gui.demo || gui.screenshotOption->count() || !gui.files.empty() || !gui.logFile.empty()) {
            std::cerr << "ringalign: window options go without a command\n";
            return kExitUsage;
        }
        return bodies.at(chosen.front())();
    }
#ifdef RINGALIGN_WITH_GUI
    ringalign::ui::GuiLaunch launch;
    launch.demo = gui.demo;
    launch.screenshotPath = gui.screenshotPath;
    launch.alignFirst = gui.alignOption->count() > 0;
    launch.alignNm = gui.alignNm;
    launch.holdSeconds = gui.holdOption->count() ? gui.holdSeconds : 0;
    launch.holdDrift = gui.holdDrift;
    launch.files = gui.files;
    launch.logFile = gui.logFile;
    return ringalign::ui::runGui(argv[0], launch);
#else
    std::cerr << "ringalign: built without the window; give a command\n\n" << root.help();
    return kExitUsage;
#endif
}
