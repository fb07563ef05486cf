// The one mapping from errors to exit codes, and the options every simulator
// command shares.
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>

#include "alignment_run.hpp"  // FileError
#include "calibration.hpp"
#include "cli_app.hpp"
#include "hold_run.hpp"  // sessionCalibration
#include "error.hpp"
#include "objective.hpp"  // DeviceError
#include "session.hpp"

namespace ringalign::cli {

const char* const kExitCodesHelp =
    "Exit codes: 0 success; 1 not aligned (align) or a specification that cannot be met (design); 2 bad arguments or a bad input file (reason on "
    "standard error); 3 a device or file error.";

int runReportingErrors(const std::string& command, const CommandBody& body) {
    const std::string me = "ringalign " + command + ": ";
    try {
        return body();
    } catch (const UsageError& e) {
        std::cerr << me << e.what() << "\n(ringalign " << command << " --help lists the options)\n";
        return kExitUsage;
    } catch (const InputError& e) {
        std::cerr << me << e.what() << "\n";
        return kExitUsage;
    } catch (const DeviceError& e) {
        std::cerr << me << "device error: " << e.what() << "\n";
        return kExitDeviceOrFile;
    } catch (const FileError& e) {
        std::cerr << me << "file error: " << e.what() << "\n";
        return kExitDeviceOrFile;
    }
}

namespace {

// The number in text, or an error message in message.
bool parseNumber(const std::string& text, double& value, std::string& message) {
    errno = 0;
    char* end = nullptr;
    value = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || errno == ERANGE || !std::isfinite(value)) {
        message = "'" + text + "' is not a number";
        return false;
    }
    return true;
}

std::string shortNumber(double v) {
    std::ostringstream s;
    s << v;
    return s.str();
}

}  // namespace

CLI::Validator numberIn(double lowest, double highest) {
    return CLI::Validator(
        [lowest, highest](std::string& text) {
            double v = 0;
            std::string message;
            if (!parseNumber(text, v, message)) return message;
            if (v < lowest || v > highest)
                return "must be between " + shortNumber(lowest) + " and " + shortNumber(highest);
            return std::string();
        },
        "");
}

CLI::Validator positiveNumber() {
    return CLI::Validator(
        [](std::string& text) {
            double v = 0;
            std::string message;
            if (!parseNumber(text, v, message)) return message;
            return v > 0 ? std::string() : std::string("must be positive");
        },
        "");
}

CLI::Option* addMethodOption(CLI::App& command, std::string& method) {
    return command.add_option("--method", method, "Alignment method")
        ->check(quiet(CLI::IsMember({"fast", "paper"})))
        ->type_name("fast|paper")
        ->capture_default_str();
}

void CrosstalkStartOptions::addTo(CLI::App& command) {
    const std::string g = "Thermal crosstalk";
    auto* from = command
                     .add_option("--crosstalk-from", sessionPath,
                                 "Session of calibrate --session on a die of the same design: fast starts from the "
                                 "thermal crosstalk measured there instead of its guess of 0.03 (for chips whose rings "
                                 "heat their neighbours strongly)")
                     ->type_name("FILE")
                     ->group(g);
    command
        .add_option("--crosstalk-guess", guess,
                    "fast's starting estimate of each heater's crosstalk onto the ring before, a fraction of its own "
                    "ring's shift (default 0.03), as the layout is expected to have it")
        ->type_name("X")
        ->check(CLI::Range(0.0, 0.999))
        ->excludes(from)
        ->group(g);
}

void CrosstalkStartOptions::applyTo(FastOptions& fast, int ringCount) const {
    if (guess >= 0) fast.through.neighbourCrosstalkGuess = guess;
    if (sessionPath.empty()) return;
    const std::string& path = sessionPath;
    const Calibration c = sessionCalibration(loadSession(path), path);
    if (c.empty()) throw InputError(path + ": holds no calibration (calibrate --session measures one)");
    if (c.fitRejected())
        throw InputError(path + ": its calibration's fit did not explain the readings (chi-square per degree of "
                         "freedom " + std::to_string(c.reducedChiSquare) + "), so it cannot be trusted");
    if (c.ringCount() != ringCount)
        throw InputError(path + ": its calibration has " + std::to_string(c.ringCount()) + " rings, the station " +
                         std::to_string(ringCount));
    const double x = c.medianCrosstalkOntoRingBefore();
    if (!(x >= 0 && x < 1))
        throw InputError(path + ": its calibration holds no measured crosstalk (calibrate --session measures it)");
    fast.through.neighbourCrosstalkGuess = x;
}

void ChipSourceOptions::addTo(CLI::App& command, const std::string& group, bool designNeedsSeed) {
    auto* dieOption = command.add_option("--chip", die, "Demo die of the simulated wafer")
                          ->check(quiet(CLI::IsMember({"A", "B", "C", "D"})))
                          ->type_name("A|B|C|D")
                          ->capture_default_str()
                          ->group(group);
    seedOption = command.add_option("--seed", seed, "Random chip of --design made from this seed")
                     ->type_name("N")
                     ->excludes(dieOption)
                     ->group(group);
    designOption = command.add_option("--design", design, "Design of the random chip: paper5, tworing or a design JSON file")
                       ->type_name("D")
                       ->capture_default_str()
                       ->group(group);
    if (designNeedsSeed) designOption->needs(seedOption);
    fileOption = command.add_option("--chip-file", chipFile, "Chip JSON file (the 'chip' key of align --json)")
                     ->type_name("FILE")
                     ->excludes(dieOption)
                     ->excludes(seedOption)
                     ->group(group);
    crosstalkOption = command.add_option("--crosstalk", crosstalk,
                                         "The chip's nearest-neighbour thermal crosstalk instead of its own: a "
                                         "fraction in [0, 1); rings d apart get X^d, heaters keep their spare range")
                          ->type_name("X")
                          ->check(CLI::Range(0.0, 0.999))
                          ->group(group);
}

ChipSpec ChipSourceOptions::make() const {
    ChipSpec chip = fileOption && fileOption->count()   ? chipFromJson(readTextFile(chipFile), chipFile)
                    : seedOption && seedOption->count() ? randomChip(seed, loadDesign(design))
                                                        : demoDie(die);
    if (crosstalkOption && crosstalkOption->count()) setNearestNeighbourCrosstalk(chip, crosstalk);
    return chip;
}

void addSessionLabelOptions(CLI::App& command, SessionLabels& labels) {
    const std::string g = "Session record";
    command.add_option("--sample-id", labels.sampleId, "The sample measured, as the lab names it (\"wafer 7, die B3\")")
        ->type_name("TEXT")
        ->group(g);
    command.add_option("--operator", labels.operatorName, "Who runs the measurement")->type_name("TEXT")->group(g);
    command.add_option("--notes", labels.notes, "Free-text notes kept with the session")->type_name("TEXT")->group(g);
}

}  // namespace ringalign::cli
