// The three emulated lasers. SCPI parsing is the subset the instruments'
// own manuals describe for the commands we emulate: case-insensitive
// mnemonics in short or long form, optional leading colon, optional nodes,
// numeric suffixes (SOURce0), parameters after white space, separated by
// commas; errors go to a bounded SCPI error queue.
#include "laser_emulation.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <deque>
#include <functional>
#include <initializer_list>
#include <optional>
#include <utility>
#include <vector>

#include "error.hpp"
#include "laser.hpp"  // laser_detail::parseNumber

namespace ringalign::devices {

namespace {

using laser_detail::parseNumber;

constexpr size_t kMaxLine = 256;    // longer lines are a syntax error, not acted on
constexpr size_t kQueueLength = 30;  // SCPI error queue depth (then -350 overflow)
constexpr double kSpeedOfLightNmTHz = 299792.458;

std::string trim(const std::string& text) { return laser_detail::trimmed(text); }

std::string upper(std::string text) {
    for (char& c : text) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    return text;
}

std::string format(const char* pattern, double value) { return laser_detail::formatted(pattern, value); }

double mwToDbm(double mw) { return mw > 0 ? 10 * std::log10(mw) : -40.0; }
double dbmToMw(double dbm) { return std::pow(10.0, dbm / 10); }

// IEEE 488.2 definite-length block: '#', the count of length digits, the
// length, then the bytes.
std::string definiteBlock(const std::string& payload) {
    const std::string length = std::to_string(payload.size());
    return "#" + std::to_string(length.size()) + length + payload;
}
// Little-endian bytes of a value ("Intel byte order" in the Santec and Keysight manuals).
template <typename T>
void appendLittleEndian(std::string& out, T value) {
    unsigned char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));
    for (size_t i = 0; i < sizeof(T); ++i) out += static_cast<char>(bytes[i]);  // x86 and ARM hosts: little-endian
}

// ---- SCPI ----

struct ScpiLine {
    bool valid = false;
    bool query = false;
    std::vector<std::string> nodes;  // upper case, suffix removed ("*IDN" for common commands)
    std::vector<int> suffixes;       // -1: none
    std::vector<std::string> params;
};

ScpiLine parseScpi(const std::string& line) {
    ScpiLine out;
    size_t split = 0;
    while (split < line.size() && !std::isspace(static_cast<unsigned char>(line[split]))) ++split;
    std::string header = line.substr(0, split);
    const std::string rest = trim(line.substr(split));
    if (!header.empty() && header.back() == '?') {
        out.query = true;
        header.pop_back();
    }
    if (header.empty()) return out;
    if (header[0] == '*') {
        if (header.size() < 2) return out;
        for (size_t i = 1; i < header.size(); ++i)
            if (!std::isalpha(static_cast<unsigned char>(header[i]))) return out;
        out.nodes.push_back(upper(header));
        out.suffixes.push_back(-1);
    } else {
        size_t pos = header[0] == ':' ? 1 : 0;
        for (;;) {
            const size_t colon = header.find(':', pos);
            const std::string token = header.substr(pos, colon == std::string::npos ? std::string::npos : colon - pos);
            size_t letters = 0;
            while (letters < token.size() && std::isalpha(static_cast<unsigned char>(token[letters]))) ++letters;
            if (letters == 0 || letters > 12 || token.size() - letters > 2) return out;
            for (size_t i = letters; i < token.size(); ++i)
                if (!std::isdigit(static_cast<unsigned char>(token[i]))) return out;
            out.nodes.push_back(upper(token.substr(0, letters)));
            out.suffixes.push_back(token.size() > letters ? std::stoi(token.substr(letters)) : -1);
            if (colon == std::string::npos) break;
            pos = colon + 1;
        }
    }
    if (!rest.empty()) {
        size_t pos = 0;
        for (;;) {
            const size_t comma = rest.find(',', pos);
            out.params.push_back(trim(rest.substr(pos, comma == std::string::npos ? std::string::npos : comma - pos)));
            if (comma == std::string::npos) break;
            pos = comma + 1;
        }
    }
    out.valid = true;
    return out;
}

// "WAVelength" matches WAV and WAVELENGTH; "[LEVel]" may be left out.
bool mnemonicMatches(const std::string& token, const std::string& pattern) {
    std::string longForm, shortForm;
    for (char c : pattern) {
        if (c == '[' || c == ']') continue;
        longForm += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
        if (std::isupper(static_cast<unsigned char>(c))) shortForm += c;
    }
    return token == longForm || token == shortForm;
}

bool matchFrom(const ScpiLine& line, size_t node, const std::vector<std::string>& pattern, size_t at) {
    if (at == pattern.size()) return node == line.nodes.size();
    const bool optional = pattern[at].front() == '[';
    if (node < line.nodes.size() && mnemonicMatches(line.nodes[node], pattern[at]) &&
        matchFrom(line, node + 1, pattern, at + 1))
        return true;
    return optional && matchFrom(line, node, pattern, at + 1);
}

bool matches(const ScpiLine& line, const std::vector<std::string>& pattern) { return matchFrom(line, 0, pattern, 0); }

// A number with an optional unit suffix ("1550.0000NM", "1.00 MW").
bool parseNumberWithUnit(const std::string& text, double& value, std::string& unit) {
    size_t end = 0;
    while (end < text.size() && (std::isdigit(static_cast<unsigned char>(text[end])) || text[end] == '+' ||
                                 text[end] == '-' || text[end] == '.' ||
                                 ((text[end] == 'e' || text[end] == 'E') && end + 1 < text.size() &&
                                  (std::isdigit(static_cast<unsigned char>(text[end + 1])) || text[end + 1] == '-' ||
                                   text[end + 1] == '+'))))
        ++end;
    if (!parseNumber(text.substr(0, end), value)) return false;
    unit = upper(trim(text.substr(end)));
    return true;
}

// A number in a setting's unit, by the factor of its suffix; nullopt for a
// suffix the setting does not take.
std::optional<double> scaleBySuffix(double value, const std::string& unit,
                                    std::initializer_list<std::pair<const char*, double>> factors) {
    for (const auto& [suffix, factor] : factors)
        if (unit == suffix) return value * factor;
    return std::nullopt;
}

// The part both SCPI lasers share: the error queue and the common commands.
class ScpiLaser : public LaserEmulation {
protected:
    ScpiLaser(std::string model, char terminator, const LaserEmulationOptions& options, std::string identity,
              std::string noError)
        : LaserEmulation(std::move(model), terminator, options),
          identity_(std::move(identity)),
          noError_(std::move(noError)) {}

    // Malformed lines and the common commands here, the rest per model.
    std::optional<std::string> handleLocked(const std::string& text) final {
        ScpiLine line;
        if (rejectMalformed(text, line)) return std::nullopt;
        std::optional<std::string> reply;
        if (commonCommand(line, reply)) return reply;
        return modelCommand(line);
    }
    virtual std::optional<std::string> modelCommand(const ScpiLine& line) = 0;

    // *IDN?, *OPC?, *CLS and the error queue; false if `line` is none of them.
    bool commonCommand(const ScpiLine& line, std::optional<std::string>& reply) {
        reply.reset();
        if (matches(line, {"*IDN"}) && line.query) {
            reply = identity_;
        } else if (matches(line, {"*OPC"}) && line.query) {
            reply = tuningLocked() || ldComingUpLocked() ? "0" : "1";
        } else if (matches(line, {"*CLS"}) && !line.query) {
            errors_.clear();
        } else if (matches(line, {"SYSTem", "ERRor", "[NEXT]"}) && line.query) {
            reply = popError(noError_);
        } else {
            return false;
        }
        return true;
    }

    void pushError(int code, const std::string& text) {
        if (errors_.size() >= kQueueLength) {
            errors_.back() = "-350,\"Queue overflow\"";
            return;
        }
        errors_.push_back((code > 0 ? "+" : "") + std::to_string(code) + ",\"" + text + "\"");
    }
    std::string popError(const std::string& noError) {
        if (errors_.empty()) return noError;
        std::string entry = errors_.front();
        errors_.pop_front();
        return entry;
    }
    std::optional<std::string> undefinedHeader() {
        pushError(-113, "Undefined header");
        return std::nullopt;
    }
    std::optional<std::string> missingParameter() {
        pushError(-109, "Missing parameter");
        return std::nullopt;
    }
    std::optional<std::string> parameterNotAllowed() {
        pushError(-108, "Parameter not allowed");
        return std::nullopt;
    }
    std::optional<std::string> outOfRange() {
        pushError(-222, "Data out of range");
        return std::nullopt;
    }
    // Exactly one parameter; queues the error and returns false otherwise.
    bool oneParam(const ScpiLine& line) {
        if (line.params.size() == 1) return true;
        line.params.empty() ? missingParameter() : parameterNotAllowed();
        return false;
    }
    // Parses a 0/1/ON/OFF parameter; queues the error and returns false otherwise.
    bool boolParam(const ScpiLine& line, bool& value) {
        if (!oneParam(line)) return false;
        const std::string p = upper(line.params[0]);
        if (p == "1" || p == "ON") {
            value = true;
        } else if (p == "0" || p == "OFF") {
            value = false;
        } else {
            pushError(-224, "Illegal parameter value");
            return false;
        }
        return true;
    }
    // Lines that are not SCPI at all, or too long, are answered with an error only.
    bool rejectMalformed(const std::string& text, ScpiLine& line) {
        if (text.size() > kMaxLine) {
            pushError(-102, "Syntax error");
            return true;
        }
        for (char c : text)
            if (!std::isprint(static_cast<unsigned char>(c)) && c != '\t') {
                pushError(-101, "Invalid character");
                return true;
            }
        line = parseScpi(text);
        if (!line.valid) {
            pushError(-102, "Syntax error");
            return true;
        }
        return false;
    }
    // A new setting within the model's limits; out of them, -222 and no change.
    std::optional<std::string> tuneWithin(double nm, double minNm, double maxNm) {
        if (!(nm >= minNm && nm <= maxNm)) return outOfRange();
        tuneTo(nm);
        return std::nullopt;
    }
    std::optional<std::string> powerWithin(double mw, double minMw, double maxMw) {
        if (!(mw >= minMw - 1e-9 && mw <= maxMw + 1e-9)) return outOfRange();  // 1e-9: dBm round trips
        powerMw_ = mw;
        return std::nullopt;
    }

    std::deque<std::string> errors_;
    std::string identity_, noError_;
};

// ---- Santec TSL-570 ----

class Tsl570Emulation : public ScpiLaser {
public:
    explicit Tsl570Emulation(const LaserEmulationOptions& options)
        : ScpiLaser("santec-tsl570", '\r', options, "SANTEC,TSL-570,23110042,0001.0005.0001", "0,\"No error\"") {}

protected:
    static constexpr double kMinNm = 1480, kMaxNm = 1640, kMinMw = 0.04, kMaxMw = 20;

    std::optional<std::string> modelCommand(const ScpiLine& line) override {
        const bool q = line.query;
        if (matches(line, {"SYSTem", "ALERt"}) && q) {
            if (alerts_.empty()) return std::string("No alerts.");
            std::string alert = alerts_.front();
            alerts_.pop_front();
            return alert;
        }
        if (matches(line, {"SYSTem", "COMMunicate", "CODe"})) {  // command set: 0 legacy (nm), 1 SCPI (m)
            if (q) return std::to_string(commandSet_);
            double code = 0;
            if (!numberParam(line, code)) return std::nullopt;
            if (code != 0 && code != 1) return outOfRange();
            commandSet_ = static_cast<int>(code);
            return std::nullopt;
        }
        if (auto reply = sweepCommand(line)) return *reply;
        if (matches(line, {"WAVelength", "MINimum"}) && q) return wavelengthText(kMinNm);
        if (matches(line, {"WAVelength", "MAXimum"}) && q) return wavelengthText(kMaxNm);
        if (matches(line, {"WAVelength", "UNIT"})) {
            if (q) return std::string(thz_ ? "1" : "0");
            bool thz = false;
            if (boolParam(line, thz)) thz_ = thz;
            return std::nullopt;
        }
        if (matches(line, {"WAVelength"})) {
            if (q) return wavelengthText(wavelengthNm_);
            double value = 0;
            if (!numberParam(line, value)) return std::nullopt;
            return tuneWithin(thz_ ? kSpeedOfLightNmTHz / value : value, kMinNm, kMaxNm);
        }
        if (matches(line, {"POWer", "UNIT"})) {
            if (q) return std::string(mw_ ? "1" : "0");
            bool mw = false;
            if (boolParam(line, mw)) mw_ = mw;
            return std::nullopt;
        }
        if (matches(line, {"POWer", "STATe"})) {
            if (q) return std::string(ldOnLocked() ? "1" : "0");
            bool on = false;
            if (boolParam(line, on)) switchDiode(on);
            return std::nullopt;
        }
        if (matches(line, {"POWer", "ACTual"}) && q) return powerText(ldOnLocked() ? powerMw_ : 0);
        if (matches(line, {"POWer", "[LEVel]"})) {
            if (q) return powerText(powerMw_);
            double value = 0;
            if (!numberParam(line, value)) return std::nullopt;
            return powerWithin(mw_ ? value : dbmToMw(value), kMinMw, kMaxMw);
        }
        return undefinedHeader();
    }

    void faultLocked(LaserFault fault) override {
        // Alert codes from the TSL-570 alert table (QMI's Santec_Tsl570 driver).
        alerts_.push_back(fault == LaserFault::LdTemperature ? "No20.,Temperature control Error1"
                                                             : "No06.,Power setting Error");
    }

private:
    bool numberParam(const ScpiLine& line, double& value) {
        if (!oneParam(line)) return false;
        if (!parseNumber(line.params[0], value)) {
            pushError(-148, "Character data not allowed");
            return false;
        }
        return true;
    }
    std::string wavelengthText(double nm) const {
        if (commandSet_ == 1) return thz_ ? format("%.8e", kSpeedOfLightNmTHz / nm * 1e12) : format("%.8e", nm * 1e-9);
        return thz_ ? format("%.5f", kSpeedOfLightNmTHz / nm) : format("%.4f", nm);
    }
    // A wavelength parameter in nm (the SCPI command set takes metres).
    bool wavelengthParam(const ScpiLine& line, double& nm) {
        if (!numberParam(line, nm)) return false;
        if (commandSet_ == 1) nm *= 1e9;
        return true;
    }
    std::string powerText(double mw) const { return mw_ ? format("%.2f", mw) : format("%.2f", mwToDbm(mw)); }

    // The sweep and trigger commands (TSL-570 manual, SCPI command set):
    // nullopt if `line` is none of them, else the reply (itself optional).
    std::optional<std::optional<std::string>> sweepCommand(const ScpiLine& line) {
        const bool q = line.query;
        using Reply = std::optional<std::optional<std::string>>;
        auto setting = [&](double& value, double min, double max, double scale, const char* pattern) -> Reply {
            if (q) return Reply(std::optional<std::string>(format(pattern, value / scale)));
            double v = 0;
            if (!numberParam(line, v)) return Reply(std::optional<std::string>());
            v *= scale;
            if (!(v >= min && v <= max)) return Reply(outOfRange());
            value = v;
            return Reply(std::optional<std::string>());
        };
        const double nmScale = commandSet_ == 1 ? 1e9 : 1;
        const char* nmPattern = commandSet_ == 1 ? "%.8e" : "%.4f";
        if (matches(line, {"WAVelength", "SWEep", "STARt"})) return setting(sweep_.startNm, kMinNm, kMaxNm, nmScale, nmPattern);
        if (matches(line, {"WAVelength", "SWEep", "STOP"})) return setting(sweep_.stopNm, kMinNm, kMaxNm, nmScale, nmPattern);
        if (matches(line, {"WAVelength", "SWEep", "SPEed"}))
            return setting(sweep_.speedNmPerS, 1, 200, commandSet_ == 1 ? 1e9 : 1, commandSet_ == 1 ? "%.8e" : "%.1f");
        if (matches(line, {"TRIGger", "OUTPut", "STEP"}))
            return setting(sweep_.triggerStepNm, 0.0001, 160, nmScale, nmPattern);
        if (matches(line, {"WAVelength", "SWEep", "MODe"})) {
            double mode = sweepMode_;
            Reply r = setting(mode, 0, 3, 1, "%.0f");
            sweepMode_ = static_cast<int>(mode);
            sweep_.continuousOneWay = sweepMode_ == 1;  // 0 step one-way, 1 continuous one-way, 2/3 two-way
            return r;
        }
        if (matches(line, {"WAVelength", "SWEep", "CYCLes"})) return setting(cycles_, 0, 999, 1, "%.0f");
        if (matches(line, {"WAVelength", "SWEep", "DELay"})) return setting(delayS_, 0, 999.9, 1, "%.1f");
        if (matches(line, {"TRIGger", "OUTPut"})) {  // 0 none, 1 at the stop, 2 at the start, 3 every step
            double mode = triggerMode_;
            Reply r = setting(mode, 0, 3, 1, "%.0f");
            triggerMode_ = static_cast<int>(mode);
            sweep_.triggerPerStep = triggerMode_ == 3;
            return r;
        }
        if (matches(line, {"WAVelength", "SWEep", "[STATe]"})) {
            if (q) {  // 0 stopped, 1 running, 3 waiting for a trigger, 4 preparing
                const SweepPhase p = sweepPhaseLocked();
                return Reply(std::optional<std::string>(p == SweepPhase::Idle ? "0" : p == SweepPhase::Running ? "1" : "4"));
            }
            bool start = false;
            if (!boolParam(line, start)) return Reply(std::optional<std::string>());
            if (!start) {
                stopSweepLocked();
            } else if (cycles_ != 1 || !startSweepLocked()) {
                pushError(-221, "Settings conflict");  // one continuous one-way sweep with the LD on is emulated
            }
            return Reply(std::optional<std::string>());
        }
        if (matches(line, {"READout", "POINts"}) && q)
            return Reply(std::optional<std::string>(std::to_string(loggedWavelengthsLocked().size())));
        if (matches(line, {"READout", "DATa"}) && q) {
            std::string bytes;
            for (double nm : loggedWavelengthsLocked()) {
                if (commandSet_ == 1) {
                    appendLittleEndian(bytes, nm * 1e-9);  // 8-byte doubles, metres
                } else {
                    appendLittleEndian(bytes, static_cast<std::int32_t>(std::lround(nm * 1e4)));  // 0.1 pm units
                }
            }
            return Reply(std::optional<std::string>(definiteBlock(bytes)));
        }
        return std::nullopt;
    }

    int commandSet_ = 0;
    int sweepMode_ = 1, triggerMode_ = 0;
    double cycles_ = 1, delayS_ = 0;
    bool thz_ = false;
    bool mw_ = false;  // power-up unit: dBm
    std::deque<std::string> alerts_;
};

// ---- Keysight 8164B, laser module in slot 0 ----

// Keysight's number format: +1.55000000E-006.
std::string keysightNumber(double value) {
    if (value == 0) return "+0.00000000E+000";
    int exponent = static_cast<int>(std::floor(std::log10(std::abs(value))));
    double mantissa = value / std::pow(10.0, exponent);
    if (std::abs(mantissa) >= 9.999999995) {
        mantissa /= 10;
        ++exponent;
    }
    char buffer[48];
    std::snprintf(buffer, sizeof buffer, "%+.8fE%c%03d", mantissa, exponent < 0 ? '-' : '+', std::abs(exponent));
    return buffer;
}

class Keysight8164bEmulation : public ScpiLaser {
public:
    explicit Keysight8164bEmulation(const LaserEmulationOptions& options)
        : ScpiLaser("keysight-8164b", '\n', options, "Keysight Technologies,8164B,MY51234567,V5.25(72637)",
                    "+0,\"No error\"") {}

protected:
    static constexpr double kMinNm = 1440, kMaxNm = 1640, kMinMw = 0.01, kMaxMw = 10;

    // *OPC? (in ScpiLaser): a real 8164B holds the reply until pending
    // operations are done; the emulation answers at once, 0 while busy (the
    // driver takes both).
    std::optional<std::string> modelCommand(const ScpiLine& line) override {
        const bool q = line.query;
        if (!line.nodes.empty() && mnemonicMatches(line.nodes[0], "TRIGger")) return trigger(line);
        if (line.nodes.empty() || !mnemonicMatches(line.nodes[0], "SOURce")) return undefinedHeader();
        // Only slot 0 holds a laser; a module-less slot is "hardware missing".
        if (line.suffixes[0] != 0) {
            pushError(-241, "Hardware missing");
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "[CW]"}) ||
            matches(line, {"SOURce", "[CHANnel]", "WAVelength", "FIXed"}))
            return wavelength(line);
        if (matches(line, {"SOURce", "[CHANnel]", "POWer", "UNIT"})) {
            if (q) return std::string(watts_ ? "+1" : "+0");
            if (!oneParam(line)) return std::nullopt;
            const std::string p = upper(line.params[0]);
            if (p == "W" || p == "WATT" || p == "1") {
                watts_ = true;
            } else if (p == "DBM" || p == "0") {
                watts_ = false;
            } else {
                pushError(-224, "Illegal parameter value");
            }
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "POWer", "STATe"})) {
            if (q) return std::string(ldOnLocked() ? "+1" : "+0");
            bool on = false;
            if (boolParam(line, on)) switchDiode(on);
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "POWer", "[LEVel]", "[IMMediate]", "[AMPLitude]"}))
            return power(line);
        if (line.nodes.size() >= 3 && mnemonicMatches(line.nodes[1], "WAVelength") &&
            mnemonicMatches(line.nodes[2], "SWEep"))
            return sweepCommand(line);
        if (line.nodes.size() >= 2 && mnemonicMatches(line.nodes[1], "READout")) return readout(line);
        return undefinedHeader();
    }

    void faultLocked(LaserFault fault) override {
        pushError(-300, fault == LaserFault::LdTemperature ? "Device-specific error;laser temperature out of range"
                                                           : "Device-specific error;laser current limit");
    }

private:
    // MIN|MAX as the one query parameter; false for anything else.
    bool limitParam(const ScpiLine& line, double min, double max, double current, double& value) {
        if (line.params.empty()) {
            value = current;
            return true;
        }
        const std::string p = upper(line.params[0]);
        if (line.params.size() != 1) return false;
        if (p == "MIN" || p == "MINIMUM") {
            value = min;
        } else if (p == "MAX" || p == "MAXIMUM") {
            value = max;
        } else {
            return false;
        }
        return true;
    }

    std::optional<std::string> wavelength(const ScpiLine& line) {
        if (line.query) {
            double nm = 0;
            if (!limitParam(line, kMinNm, kMaxNm, wavelengthNm_, nm)) return parameterNotAllowed();
            return keysightNumber(nm * 1e-9);
        }
        // SCPI's default unit for a wavelength: metres.
        const std::optional<double> nm = numberWithUnitParam(line, [](double value, const std::string& unit) {
            return scaleBySuffix(value, unit, {{"", 1e9}, {"M", 1e9}, {"NM", 1}, {"PM", 1e-3}, {"UM", 1e3}});
        });
        return nm ? tuneWithin(*nm, kMinNm, kMaxNm) : std::nullopt;
    }

    std::optional<std::string> power(const ScpiLine& line) {
        if (line.query) {
            double mw = 0;
            if (!limitParam(line, kMinMw, kMaxMw, powerMw_, mw)) return parameterNotAllowed();
            return keysightNumber(watts_ ? mw * 1e-3 : mwToDbm(mw));
        }
        // A bare number is in the unit :POW:UNIT set. SCPI suffix M is milli (mega is MA).
        const std::optional<double> mw = numberWithUnitParam(line, [this](double value, const std::string& unit) {
            if (unit == "DBM" || (unit.empty() && !watts_)) return std::optional<double>(dbmToMw(value));
            return scaleBySuffix(value, unit, {{"", 1e3}, {"W", 1e3}, {"MW", 1}, {"UW", 1e-3}, {"NW", 1e-6}});
        });
        return mw ? powerWithin(*mw, kMinMw, kMaxMw) : std::nullopt;
    }

    // The one number of a setting with its optional unit suffix ("1561.25NM",
    // "2.5 MW"), in the setting's unit by `convert` (nullopt: a suffix the
    // setting does not take). Queues the error and returns nullopt otherwise.
    std::optional<double> numberWithUnitParam(
        const ScpiLine& line, const std::function<std::optional<double>(double, const std::string&)>& convert) {
        if (!oneParam(line)) return std::nullopt;
        double number = 0;
        std::string unit;
        if (!parseNumberWithUnit(line.params[0], number, unit)) {
            pushError(-148, "Character data not allowed");
            return std::nullopt;
        }
        const std::optional<double> value = convert(number, unit);
        if (!value) pushError(-131, "Invalid suffix");
        return value;
    }

    // :TRIGger0:OUTPut DISabled|STFinished|SWSTarted|SWFinished (8164B
    // programming guide); only STFinished (a pulse when a sweep step
    // finishes) clocks the board.
    std::optional<std::string> trigger(const ScpiLine& line) {
        if (line.suffixes[0] != 0 && line.suffixes[0] != -1) {
            pushError(-241, "Hardware missing");
            return std::nullopt;
        }
        if (!matches(line, {"TRIGger", "[CHANnel]", "OUTPut"})) return undefinedHeader();
        if (line.query) return triggerOutput_;
        if (!oneParam(line)) return std::nullopt;
        const std::string p = upper(line.params[0]);
        static const std::pair<const char*, const char*> modes[] = {
            {"DISABLED", "DIS"}, {"AVGOVER", "AVG"}, {"MEASURE", "MEAS"}, {"MODULATION", "MOD"},
            {"STFINISHED", "STF"}, {"SWSTARTED", "SWST"}, {"SWFINISHED", "SWF"}};
        for (const auto& [longForm, shortForm] : modes)
            if (p == longForm || p == shortForm) {
                triggerOutput_ = shortForm;
                sweep_.triggerPerStep = triggerOutput_ == "STF";
                return std::nullopt;
            }
        pushError(-224, "Illegal parameter value");
        return std::nullopt;
    }

    // :SOURce0:WAVelength:SWEep:... The continuous sweep with lambda logging.
    std::optional<std::string> sweepCommand(const ScpiLine& line) {
        const bool q = line.query;
        auto nmSetting = [&](double& valueNm, double minNm, double maxNm) -> std::optional<std::string> {
            if (q) return keysightNumber(valueNm * 1e-9);
            const std::optional<double> nm = numberWithUnitParam(line, [](double value, const std::string& unit) {
                return scaleBySuffix(value, unit, {{"", 1e9}, {"M", 1e9}, {"NM", 1}, {"PM", 1e-3}, {"UM", 1e3}});
            });
            if (!nm) return std::nullopt;
            if (!(*nm >= minNm && *nm <= maxNm)) return outOfRange();
            valueNm = *nm;
            return std::nullopt;
        };
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "STARt"}))
            return nmSetting(sweep_.startNm, kMinNm, kMaxNm);
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "STOP"}))
            return nmSetting(sweep_.stopNm, kMinNm, kMaxNm);
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "STEP", "[WIDTh]"}))
            return nmSetting(sweep_.triggerStepNm, 0.0001, 200);
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "SPEed"})) {
            if (q) return keysightNumber(sweep_.speedNmPerS * 1e-9);
            const std::optional<double> speed = numberWithUnitParam(line, [](double value, const std::string& unit) {
                return scaleBySuffix(value, unit, {{"", 1e9}, {"M/S", 1e9}, {"NM/S", 1}, {"PM/S", 1e-3}});
            });
            if (!speed) return std::nullopt;
            if (!(*speed >= 0.5 && *speed <= 80)) return outOfRange();
            sweep_.speedNmPerS = *speed;
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "MODE"}))
            return word(line, mode_, {{"STEP", "STEP"}, {"MANUAL", "MAN"}, {"CONTINUOUS", "CONT"}});
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "REPeat"}))
            return word(line, repeat_, {{"ONEWAY", "ONEW"}, {"TWOWAY", "TWOW"}});
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "CYCLes"})) {
            if (q) return "+" + std::to_string(cycles_);
            double n = 0;
            if (!oneParam(line) || !parseNumber(line.params[0], n) || n < 0 || n > 999 || n != std::floor(n))
                return outOfRange();
            cycles_ = static_cast<int>(n);
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "LLOGging"})) {
            if (q) return std::string(sweep_.logging ? "+1" : "+0");
            bool on = false;
            if (boolParam(line, on)) sweep_.logging = on;
            return std::nullopt;
        }
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "CHECkparams"}) && q)
            return checkParams();
        if (matches(line, {"SOURce", "[CHANnel]", "WAVelength", "SWEep", "[STATe]"})) {
            if (q) return std::string(sweepPhaseLocked() == SweepPhase::Idle ? "+0" : "+1");
            if (!oneParam(line)) return std::nullopt;
            const std::string p = upper(line.params[0]);
            if (p == "0" || p == "STOP") {
                stopSweepLocked();
            } else if (p == "1" || p == "START") {
                if (checkParams() != "0,OK" || !startSweepLocked()) pushError(-221, "Settings conflict");
            } else {
                pushError(-224, "Illegal parameter value");
            }
            return std::nullopt;
        }
        return undefinedHeader();
    }

    // What :WAVelength:SWEep:CHECkparams? says of the settings.
    std::string checkParams() const {
        if (mode_ != "CONT") return "368,Sweep mode: only CONTinuous is emulated";
        if (repeat_ != "ONEW") return "368,Repeat mode: only ONEWay is emulated";
        if (!(sweep_.stopNm > sweep_.startNm)) return "368,Start wavelength must be smaller than stop wavelength";
        if (!sweep_.logging) return "0,OK";
        if (cycles_ != 1) return "368,Lambda logging needs exactly one cycle";
        return "0,OK";
    }

    // :SOURce0:READout:POINts? LLOGging, :READout:DATA? LLOGging, and
    // :READout:DATA:BLOCk? LLOGging,<offset>,<count> (8-byte doubles, metres).
    std::optional<std::string> readout(const ScpiLine& line) {
        if (!line.query || line.params.empty() || !mnemonicMatches(upper(line.params[0]), "LLOGging"))
            return parameterNotAllowed();
        const std::vector<double> log = loggedWavelengthsLocked();
        if (matches(line, {"SOURce", "[CHANnel]", "READout", "POINts"}))
            return "+" + std::to_string(log.size());
        size_t first = 0, count = log.size();
        if (matches(line, {"SOURce", "[CHANnel]", "READout", "DATA", "BLOCk"})) {
            double offset = 0, n = 0;
            if (line.params.size() != 3 || !parseNumber(line.params[1], offset) || !parseNumber(line.params[2], n) ||
                offset < 0 || n < 1 || offset + n > static_cast<double>(log.size()))
                return outOfRange();
            first = static_cast<size_t>(offset);
            count = static_cast<size_t>(n);
        } else if (!matches(line, {"SOURce", "[CHANnel]", "READout", "DATA"}) || line.params.size() != 1) {
            return undefinedHeader();
        }
        std::string bytes;
        for (size_t k = first; k < first + count; ++k) appendLittleEndian(bytes, log[k] * 1e-9);
        return definiteBlock(bytes);
    }

    // A parameter that is one of a few words (long and short form); its short form kept.
    std::optional<std::string> word(const ScpiLine& line, std::string& value,
                                    std::initializer_list<std::pair<const char*, const char*>> choices) {
        if (line.query) return value;
        if (!oneParam(line)) return std::nullopt;
        const std::string p = upper(line.params[0]);
        for (const auto& [longForm, shortForm] : choices)
            if (p == longForm || p == shortForm) {
                value = shortForm;
                sweep_.continuousOneWay = mode_ == "CONT" && repeat_ == "ONEW";
                return std::nullopt;
            }
        pushError(-224, "Illegal parameter value");
        return std::nullopt;
    }

    bool watts_ = false;  // power-up unit: dBm
    std::string triggerOutput_ = "DIS";
    std::string mode_ = "STEP", repeat_ = "ONEW";
    int cycles_ = 1;
};

// ---- Santec TSL-550, Santec command set ----

class Tsl550Emulation : public LaserEmulation {
public:
    explicit Tsl550Emulation(const LaserEmulationOptions& options) : LaserEmulation("santec-tsl550", '\r', options) {}

protected:
    static constexpr double kMinNm = 1500, kMaxNm = 1630, kMinMw = 0.02, kMaxMw = 20;

    std::optional<std::string> handleLocked(const std::string& text) override {
        if (text.size() > kMaxLine) return std::nullopt;
        const std::string line = upper(text);
        if (line == "*IDN?") return std::string("SANTEC,TSL-550,06020001,0001.0000");
        if (line.size() < 2) return std::nullopt;
        const std::string command = line.substr(0, 2);
        const std::string argument = trim(line.substr(2));
        if (command == "SU" && argument.empty()) return status();
        if ((command == "LO" || command == "LF") && argument.empty()) {
            switchDiode(command == "LO");
            return std::string();
        }
        if ((command == "SO" || command == "SC") && argument.empty()) return std::string();  // shutter: no effect here
        if (auto reply = sweepCommand(command, argument)) return *reply;
        if (command == "WA") {
            const std::string before = format("%.4f", wavelengthNm_);
            double nm = 0;
            // Out of range: the setting stays (the real reply is not documented).
            if (!argument.empty() && parseNumber(argument, nm) && nm >= kMinNm && nm <= kMaxNm) tuneTo(nm);
            return before;  // a setting answers with the value from before (pyrolab's observation)
        }
        if (command == "LP" || command == "OP") {
            const double live = ldOnLocked() ? powerMw_ : 0;
            const std::string before = command == "LP" ? format("%.2f", live) : format("%.3f", mwToDbm(live));
            double value = 0;
            if (!argument.empty() && parseNumber(argument, value)) {
                const double mw = command == "LP" ? value : dbmToMw(value);
                if (mw >= kMinMw - 1e-9 && mw <= kMaxMw + 1e-9) powerMw_ = mw;
            }
            return before;
        }
        return std::nullopt;  // unknown: not answered (a guess; real firmware is not documented here)
    }

    void faultLocked(LaserFault) override {}  // reported through SU's digits

private:
    // The sweep and trigger commands (as the TSL-550 drivers use them): a
    // setting answers the value in effect after it, out of range leaves it.
    std::optional<std::string> sweepCommand(const std::string& command, const std::string& argument) {
        auto setting = [&](double& value, double min, double max, const char* pattern) {
            double v = 0;
            if (!argument.empty() && parseNumber(argument, v) && v >= min && v <= max) value = v;
            return format(pattern, value);
        };
        if (command == "SS") return setting(sweep_.startNm, kMinNm, kMaxNm, "%.4f");
        if (command == "SE") return setting(sweep_.stopNm, kMinNm, kMaxNm, "%.4f");
        if (command == "SN") return setting(sweep_.speedNmPerS, 1, 100, "%.1f");
        if (command == "SA") return setting(delayS_, 0, 999.9, "%.1f");
        if (command == "TW") return setting(sweep_.triggerStepNm, 0.0001, 160, "%.4f");
        if (command == "SZ") return setting(cycles_, 1, 999, "%.0f");
        if (command == "SM") {  // 1 continuous one-way ... 12 (see the drivers' table)
            std::string reply = setting(mode_, 1, 12, "%.0f");
            sweep_.continuousOneWay = mode_ == 1;
            return reply;
        }
        if (command == "TM") {  // trigger output: 0 none, 1 at the stop, 2 at the start, 3 every step
            std::string reply = setting(triggerMode_, 0, 3, "%.0f");
            sweep_.triggerPerStep = triggerMode_ == 3;
            return reply;
        }
        if (command == "SG" && argument.empty()) {
            if (cycles_ == 1) startSweepLocked();  // settings that cannot run: SK stays 0
            return std::string();
        }
        if (command == "SQ" && argument.empty()) {
            stopSweepLocked();
            return std::string();
        }
        if (command == "SK" && argument.empty()) {  // 0 stopped, 1 running, 3 waiting for a trigger, 4 going to the start
            const SweepPhase p = sweepPhaseLocked();
            return std::string(p == SweepPhase::Idle ? "0" : p == SweepPhase::Running ? "1" : "4");
        }
        if (command == "TN" && argument.empty()) return std::to_string(loggedWavelengthsLocked().size());
        if (command == "TA" && argument.empty()) {  // the log: 4 bytes per point, big-endian, 0.1 pm units
            std::string bytes;
            for (double nm : loggedWavelengthsLocked()) {
                const auto v = static_cast<std::uint32_t>(std::lround(nm * 1e4));
                for (int shift = 24; shift >= 0; shift -= 8) bytes += static_cast<char>((v >> shift) & 0xff);
            }
            return bytes;
        }
        return std::nullopt;
    }

    double delayS_ = 0, cycles_ = 1, mode_ = 1, triggerMode_ = 0;

    std::string status() const {
        const int operation = (tuningLocked() ? 1 : 0) + (ldComingUpLocked() ? 2 : 0);
        std::string s = ldCommanded_ ? "-" : "";
        s += "000";
        s += temperatureFault_ ? '1' : '0';
        s += currentFault_ ? '1' : '0';
        s += static_cast<char>('0' + operation);
        return s;
    }
};

}  // namespace

// ---- Shared state ----

LaserEmulation::LaserEmulation(std::string model, char terminator, const LaserEmulationOptions& options)
    : model_(std::move(model)),
      terminator_(terminator),
      options_(options),
      wavelengthNm_(options.wavelengthNm),
      previousWavelengthNm_(options.wavelengthNm),
      powerMw_(options.powerMw),
      ldCommanded_(options.outputOn) {
    if (!options_.clock) options_.clock = [] { return std::chrono::steady_clock::now(); };
    const TimePoint start = now();
    tuneStart_ = start - options_.tuneTime;
    ldOnStart_ = start - options_.ldOnTime;
}

std::optional<std::string> LaserEmulation::handle(const std::string& line) {
    std::lock_guard<std::mutex> lock(mutex_);
    ++commands_;
    const std::string text = trim(line);
    if (text.empty()) return std::nullopt;
    return handleLocked(text);
}

LaserEmulation::TimePoint LaserEmulation::now() const { return options_.clock(); }

int SweepTimeline::edgesBy(TimePoint t) const {
    if (edges <= 0 || t < firstEdge) return 0;
    const TimePoint until = std::min(t, end);
    const double nm = speedNmPerS * std::chrono::duration<double>(until - firstEdge).count();
    return std::clamp(static_cast<int>(std::floor(nm / stepNm + 1e-9)) + 1, 0, edges);
}

bool LaserEmulation::startSweepLocked() {
    const SweepSettings& w = sweep_;
    if (!(w.stopNm > w.startNm) || !(w.speedNmPerS > 0) || !w.continuousOneWay || !ldOnLocked()) return false;
    if (w.triggerPerStep && !(w.triggerStepNm > 0)) return false;
    SweepTimeline t;
    t.run = timeline_ ? timeline_->run + 1 : 1;
    t.firstEdge = now() + options_.sweepStartDelay;
    t.end = t.firstEdge + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                              std::chrono::duration<double>((w.stopNm - w.startNm) / w.speedNmPerS));
    t.startNm = w.startNm;
    t.stepNm = w.triggerStepNm;
    t.speedNmPerS = w.speedNmPerS;
    t.edges = w.triggerPerStep ? static_cast<int>(std::floor((w.stopNm - w.startNm) / w.triggerStepNm + 1e-9)) + 1 : 0;
    timeline_ = t;
    sweepOwnsWavelength_ = true;
    return true;
}

void LaserEmulation::stopSweepLocked() {
    if (timeline_ && now() < timeline_->end) timeline_->end = std::max(now(), timeline_->firstEdge);
}

LaserEmulation::SweepPhase LaserEmulation::sweepPhaseLocked() const {
    if (!timeline_ || now() >= timeline_->end) return SweepPhase::Idle;
    return now() < timeline_->firstEdge ? SweepPhase::Preparing : SweepPhase::Running;
}

std::vector<double> LaserEmulation::loggedWavelengthsLocked() const {
    std::vector<double> log;
    if (!timeline_ || !sweep_.logging) return log;
    const int n = timeline_->edgesBy(now());
    for (int k = 0; k < n; ++k) log.push_back(timeline_->wavelengthAtEdgeNm(k));
    return log;
}

std::optional<SweepTimeline> LaserEmulation::sweepTimeline() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return timeline_;
}

void LaserEmulation::tuneTo(double nm) {
    sweepOwnsWavelength_ = false;
    previousWavelengthNm_ = emittedWavelengthLocked();
    wavelengthNm_ = nm;
    tuneStart_ = now();
}

void LaserEmulation::switchDiode(bool on) {
    if (on && !ldCommanded_) ldOnStart_ = now();
    ldCommanded_ = on;
}

bool LaserEmulation::tuningLocked() const { return now() < tuneStart_ + options_.tuneTime; }
bool LaserEmulation::ldComingUpLocked() const { return ldCommanded_ && now() < ldOnStart_ + options_.ldOnTime; }
bool LaserEmulation::ldOnLocked() const { return ldCommanded_ && !ldComingUpLocked(); }

double LaserEmulation::emittedWavelengthLocked() const {
    if (sweepOwnsWavelength_ && timeline_) {
        const auto t = std::min(now(), timeline_->end);
        if (t <= timeline_->firstEdge) return timeline_->startNm;
        return timeline_->startNm + timeline_->speedNmPerS * std::chrono::duration<double>(t - timeline_->firstEdge).count();
    }
    if (!tuningLocked() || options_.tuneTime.count() <= 0) return wavelengthNm_;
    const double fraction = std::chrono::duration<double>(now() - tuneStart_).count() /
                            std::chrono::duration<double>(options_.tuneTime).count();
    return previousWavelengthNm_ + (wavelengthNm_ - previousWavelengthNm_) * std::clamp(fraction, 0.0, 1.0);
}

double LaserEmulation::emittedWavelengthNm() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return emittedWavelengthLocked();
}
double LaserEmulation::emittedPowerMw() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return ldOnLocked() ? powerMw_ : 0.0;
}
double LaserEmulation::wavelengthSettingNm() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return wavelengthNm_;
}
double LaserEmulation::powerSettingMw() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return powerMw_;
}
bool LaserEmulation::outputCommanded() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return ldCommanded_;
}
bool LaserEmulation::settled() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return !tuningLocked() && !ldComingUpLocked();
}
long LaserEmulation::commandCount() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return commands_;
}

void LaserEmulation::injectFault(LaserFault fault) {
    std::lock_guard<std::mutex> lock(mutex_);
    (fault == LaserFault::LdTemperature ? temperatureFault_ : currentFault_) = true;
    faultLocked(fault);
}

void LaserEmulation::clearFaults() {
    std::lock_guard<std::mutex> lock(mutex_);
    temperatureFault_ = currentFault_ = false;
}

std::unique_ptr<LaserEmulation> makeLaserEmulation(const std::string& model, const LaserEmulationOptions& options) {
    if (model == "santec-tsl570") return std::make_unique<Tsl570Emulation>(options);
    if (model == "keysight-8164b") return std::make_unique<Keysight8164bEmulation>(options);
    if (model == "santec-tsl550") return std::make_unique<Tsl550Emulation>(options);
    throw InputError("unknown laser model '" + model + "' (expected santec-tsl570|keysight-8164b|santec-tsl550)");
}

}  // namespace ringalign::devices
