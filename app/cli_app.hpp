#pragma once
// The command line, defined once with CLI11: every subcommand, its options
// (each help line gives the unit and the default), the exit codes. The same
// definition parses, prints --help and writes the man page (cli_manpage.cpp),
// so the three cannot drift apart.
#include <CLI/CLI.hpp>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "alignment.hpp"  // FastOptions
#include "chip.hpp"
#include "drift.hpp"
#include "station.hpp"
#include "session.hpp"  // SessionLabels
#include "station_profile.hpp"

namespace ringalign::cli {

// A combination of options that parses but makes no sense (found after parsing).
class UsageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

// A validator whose text stays out of --help (the option's type name already
// says what it takes).
inline CLI::Validator quiet(CLI::Validator validator) {
    validator.description("");
    return validator;
}

// Numbers with messages that say what is wrong: "'abc' is not a number",
// "must be between 0 and 600000", "must be positive".
CLI::Validator numberIn(double lowest, double highest);
CLI::Validator positiveNumber();

// --method fast|paper, bound to method (its default shown).
CLI::Option* addMethodOption(CLI::App& command, std::string& method);

// Where fast's through pass starts its crosstalk estimate (each heater's onto
// the ring before) instead of its guess of 0.03: --crosstalk-from FILE, a
// session whose calibration measured it (`calibrate --session` on a die of
// the same design, whose layout sets it), or --crosstalk-guess X, the
// layout's as its engineer expects it (a thermal simulation, a die before).
struct CrosstalkStartOptions {
    std::string sessionPath;
    double guess = -1;  // < 0: not given
    void addTo(CLI::App& command);
    // InputError when the session holds no measured crosstalk, has another
    // number of rings, or its fit did not explain the readings.
    void applyTo(FastOptions& fast, int ringCount) const;
};

// The exit codes every command uses, and their help text.
enum ExitCode { kExitOk = 0, kExitNotAligned = 1, kExitUsage = 2, kExitDeviceOrFile = 3 };
extern const char* const kExitCodesHelp;

using CommandBody = std::function<int()>;
struct Command {
    CLI::App* parser = nullptr;  // the subcommand, owned by the root
    CommandBody run;             // runs it with the parsed options
};

// Each command file adds its subcommand to the root; the options are bound to
// state the returned body owns.
Command addSpectrumCommand(CLI::App& root);  // cli_spectrum.cpp
Command addDesignCommand(CLI::App& root);    // cli_design.cpp
Command addAlignCommand(CLI::App& root);     // cli_align.cpp
Command addStudyCommand(CLI::App& root);     // cli_study.cpp
Command addTablesCommand(CLI::App& root);    // cli_tables.cpp
Command addEmulateCommand(CLI::App& root);   // cli_emulate.cpp
Command addPortsCommand(CLI::App& root);     // cli_ports.cpp
Command addHoldCommand(CLI::App& root);      // cli_hold.cpp
Command addApplyCommand(CLI::App& root);     // cli_apply.cpp
Command addExportCommand(CLI::App& root);    // cli_export.cpp
Command addCalibrateCommand(CLI::App& root); // cli_calibrate.cpp

// Runs a command's body and turns its errors into the exit codes, printing
// "ringalign <command>: <reason>": bad arguments or input file 2, a device or
// file error 3.
int runReportingErrors(const std::string& command, const CommandBody& body);

// The simulated chip of align and emulate: a demo die, a random chip of a
// design from a seed, or a chip file.
struct ChipSourceOptions {
    std::string die = "C";
    std::uint64_t seed = 0;
    std::string design = "paper5";
    std::string chipFile;
    double crosstalk = 0;  // --crosstalk X: nearest-neighbour fraction (setNearestNeighbourCrosstalk)
    CLI::Option* crosstalkOption = nullptr;
    CLI::Option* seedOption = nullptr;
    CLI::Option* designOption = nullptr;
    CLI::Option* fileOption = nullptr;

    // designNeedsSeed: --design only names the random chip's design (emulate);
    // otherwise it is also the filter's design in general (align).
    void addTo(CLI::App& command, const std::string& group, bool designNeedsSeed = true);
    ChipSpec make() const;
};

// --drift PROFILE and --laser-drift NM_PER_S (align --sim, emulate, hold):
// the simulated chip's temperature and the laser against time.
struct DriftOptions {
    std::string profile;
    double laserNmPerS = 0;
    std::uint64_t seed = 1;
    void addTo(CLI::App& command, const std::string& group);
    DriftProfile make() const;
};

// --read-time-us T: how long one simulated read takes (align --sim, hold --sim).
CLI::Option* addReadTimeOption(CLI::App& command, double& readTimeUs, const std::string& group);

// The station of align and hold: a simulated chip (--sim, its chip options,
// noise, drift, read time) or real instruments (--board, --laser,
// --laser-model, --watchdog-ms, --sweep), and the heater limit (cli_station.cpp).
struct StationOptions {
    bool sim = false;
    ChipSourceOptions chip;
    std::uint64_t noiseSeed = 1;
    DriftOptions drift;
    double readTimeUs = 300;
    double voltageLimitV = 0;
    CLI::Option* voltageLimitOption = nullptr;
    std::string boardPort, laserPort, laserModel;
    int watchdogMs = 10000;
    CLI::Option* watchdogOption = nullptr;
    std::string sweep = "swept";  // how the hardware station measures spectra (--sweep)
    int maxSpectrumPoints = 0;    // stepped spectra's cap; 0: the station's (or the profile's) default
    CLI::Option* simFlag = nullptr;
    std::string profileName;      // --profile NAME|FILE; empty: none

    // Adds the options in groups `sim` and `hw` (and --voltage-limit, --profile ungrouped).
    void addTo(CLI::App& command, const std::string& sim, const std::string& hw);
    // The filter's design as the engineer knows it: the one given (--design),
    // else what the simulated chip was made from (paper5 for the demo wafer,
    // the chip file's own); none on hardware without --design.
    std::optional<FilterDesign> knownDesign() const;
    // The --profile given, loaded once (InputError: exit 2); null without one.
    const StationProfile* profile() const;
    // The profile as the session records it: its JSON, or null.
    nlohmann::json profileRecord() const;

private:
    mutable std::optional<StationProfile> loadedProfile_;
};
// --profile NAME|FILE, bound to name (every command that opens a station).
CLI::Option* addProfileOption(CLI::App& command, std::string& name);
// UsageError when neither station (or half of the hardware one) is given. The
// profile's settings apply; --voltage-limit and --watchdog-ms, when given, win.
std::unique_ptr<Station> makeStation(const StationOptions& options, double targetNm);
// --sample-id, --operator, --notes: what a run's session records about it
// (align, and any command that writes a session).
void addSessionLabelOptions(CLI::App& command, SessionLabels& labels);

// The roff man page of the whole command line.
std::string manPage(const CLI::App& root, const std::string& version);

}  // namespace ringalign::cli
