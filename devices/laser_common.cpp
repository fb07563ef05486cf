// What every laser driver shares: the retrying query, reply parsers, range
// checks and read-back of settings, the settle loop, the factory.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <thread>

#include "laser.hpp"

namespace ringalign::devices {

namespace {

constexpr size_t kMaxReplyBytes = 256;  // the longest real reply (*IDN?) is under 100
constexpr int kMaxQueueEntries = 32;    // bounded drain of an error queue

std::string formatNm(double nm) { return laser_detail::formatted("%.4f nm", nm); }

}  // namespace

void TunableLaser::checkErrors() {
    const std::vector<std::string> errors = errorQueue();
    if (errors.empty()) return;
    std::string message = modelName() + " reports:";
    for (size_t i = 0; i < errors.size(); ++i) message += (i ? "; " : " ") + errors[i];
    throw DeviceError(message);
}

int SweepPlan::points() const {
    if (!(stepNm > 0) || !(stopNm > startNm)) return 0;
    return static_cast<int>(std::floor((stopNm - startNm) / stepNm + 1e-6)) + 1;
}

const std::vector<std::string>& laserModelNames() {
    static const std::vector<std::string> names{"santec-tsl570", "keysight-8164b", "santec-tsl550"};
    return names;
}

LaserLink laserLink(const std::string& modelName) {
    // Terminators as the instruments' manuals give them: the Santecs CR, the 8164B LF.
    // Baud: the TSL-550 runs at 9600; the SCPI models are opened at 9600 too,
    // their serial setting is the user's to match.
    LaserLink link;
    link.serial.baud = 9600;
    link.serial.flow = FlowControl::None;
    if (modelName == "santec-tsl570" || modelName == "santec-tsl550") {
        link.terminator = '\r';
    } else if (modelName == "keysight-8164b") {
        link.terminator = '\n';
    } else {
        std::string valid;
        for (const auto& name : laserModelNames()) valid += (valid.empty() ? "" : "|") + name;
        throw InputError("unknown laser model '" + modelName + "' (expected " + valid + ")");
    }
    return link;
}

std::unique_ptr<TunableLaser> makeLaser(const std::string& modelName, std::unique_ptr<Transport> transport,
                                        const LaserOptions& options) {
    laserLink(modelName);  // validates the name
    if (!transport) throw DeviceError(modelName + ": no link to the laser");
    if (options.attempts < 1) throw InputError("laser options: attempts must be at least 1");
    if (modelName == "santec-tsl570") return laser_detail::makeTsl570(std::move(transport), options);
    if (modelName == "keysight-8164b") return laser_detail::makeKeysight8164b(std::move(transport), options);
    return laser_detail::makeTsl550(std::move(transport), options);
}

namespace laser_detail {

bool parseNumber(const std::string& text, double& value) {
    if (text.empty() || text.size() > 40) return false;
    // Only decimal notation: strtod alone would also take "inf", "nan", hex.
    bool digit = false;
    for (char c : text) {
        if (std::isdigit(static_cast<unsigned char>(c))) {
            digit = true;
        } else if (c != '+' && c != '-' && c != '.' && c != 'e' && c != 'E') {
            return false;
        }
    }
    if (!digit) return false;
    char* end = nullptr;
    const double parsed = std::strtod(text.c_str(), &end);
    if (end != text.c_str() + text.size() || !std::isfinite(parsed)) return false;
    value = parsed;
    return true;
}

bool parseOnOff(const std::string& text, bool& on) {
    std::string upper;
    for (char c : text) upper += static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    if (upper == "1" || upper == "+1" || upper == "ON") {
        on = true;
        return true;
    }
    if (upper == "0" || upper == "+0" || upper == "-0" || upper == "OFF") {
        on = false;
        return true;
    }
    return false;
}

bool parseScpiError(const std::string& text, int& code, std::string& message) {
    const size_t comma = text.find(',');
    if (comma == std::string::npos || comma == 0 || comma > 7) return false;
    const std::string codeText = text.substr(0, comma);
    size_t i = (codeText[0] == '+' || codeText[0] == '-') ? 1 : 0;
    if (i == codeText.size()) return false;
    for (; i < codeText.size(); ++i)
        if (!std::isdigit(static_cast<unsigned char>(codeText[i]))) return false;
    std::string rest = trimmed(text.substr(comma + 1));
    if (rest.size() >= 2 && rest.front() == '"' && rest.back() == '"') {
        rest = rest.substr(1, rest.size() - 2);
    } else if (!rest.empty() && (rest.front() == '"' || rest.back() == '"')) {
        return false;  // half-quoted: a partial line
    }
    for (char c : rest)
        if (!std::isprint(static_cast<unsigned char>(c))) return false;
    code = std::atoi(codeText.c_str());
    message = rest;
    return true;
}

std::string printable(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (out.size() >= 60) {
            out += "...";
            break;
        }
        const auto u = static_cast<unsigned char>(c);
        if (std::isprint(u)) {
            out += c;
        } else {
            char hex[8];
            std::snprintf(hex, sizeof hex, "\\x%02x", u);
            out += hex;
        }
    }
    return out;
}

std::string formatted(const char* pattern, double value) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, pattern, value);
    return buffer;
}

std::string trimmed(const std::string& text) {
    size_t first = 0, last = text.size();
    while (first < last && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
    while (last > first && std::isspace(static_cast<unsigned char>(text[last - 1]))) --last;
    return text.substr(first, last - first);
}

bool containsNoCase(const std::string& text, const std::string& part) {
    auto it = std::search(text.begin(), text.end(), part.begin(), part.end(), [](char a, char b) {
        return std::toupper(static_cast<unsigned char>(a)) == std::toupper(static_cast<unsigned char>(b));
    });
    return it != text.end();
}

SerialLaser::SerialLaser(std::string model, std::unique_ptr<Transport> transport, const LaserOptions& options,
                         char terminator)
    : model_(std::move(model)), options_(options), transport_(std::move(transport)), terminator_(terminator) {
    baud_ = laserLink(model_).serial.baud;
}

double SerialLaser::linkSeconds(double bytes) const { return bytes * 10.0 / baud_; }

void SerialLaser::checkSweepPlan(const SweepPlan& plan) const {
    const SweepSpeedRange speeds = sweepSpeedRange();
    if (plan.points() < 2 || !range_.contains(plan.startNm) || !range_.contains(plan.stopNm))
        throw InputError(model_ + ": a sweep needs start < stop within " + formatNm(range_.min) + " to " +
                         formatNm(range_.max) + " and a step giving at least 2 points");
    if (!(plan.speedNmPerS >= speeds.min && plan.speedNmPerS <= speeds.max))
        throw InputError(model_ + ": sweep speed " + formatted("%.2f", plan.speedNmPerS) + " nm/s is outside " +
                         formatted("%.1f", speeds.min) + " to " + formatted("%.1f", speeds.max) + " nm/s");
    if (plan.stepNm < 1e-4) throw InputError(model_ + ": the trigger step resolves 0.1 pm at best");
}

std::string SerialLaser::queryBlock(const std::string& command, std::chrono::milliseconds timeout) {
    try {
        transport_->discardInput();
        transport_->write(command + terminator_, options_.replyTimeout);
        const std::string head = transport_->readBytes(2, timeout);
        if (head[0] != '#' || head[1] < '1' || head[1] > '9')
            throw DeviceError(where() + ": '" + command + "' answered '" + printable(head) + "', not a data block");
        const std::string digits = transport_->readBytes(static_cast<size_t>(head[1] - '0'), timeout);
        double length = 0;
        if (!parseNumber(digits, length) || length < 0 || length > 64e6)
            throw DeviceError(where() + ": '" + command + "' block length '" + printable(digits) + "'");
        std::string bytes = transport_->readBytes(static_cast<size_t>(length), timeout);
        transport_->readLine(terminator_, options_.replyTimeout, 4);  // the terminator after the block
        return bytes;
    } catch (const LinkClosed&) {
        throw;
    } catch (const LinkTimeout& e) {
        throw DeviceError(where() + ": '" + command + "': " + e.what());
    }
}

std::string SerialLaser::queryBytes(const std::string& command, size_t count, std::chrono::milliseconds timeout) {
    try {
        transport_->discardInput();
        transport_->write(command + terminator_, options_.replyTimeout);
        std::string bytes = transport_->readBytes(count, timeout);
        transport_->readLine(terminator_, options_.replyTimeout, 4);
        return bytes;
    } catch (const LinkClosed&) {
        throw;
    } catch (const LinkTimeout& e) {
        throw DeviceError(where() + ": '" + command + "': " + e.what());
    }
}

std::string SerialLaser::where() const { return model_ + " on " + transport_->name(); }

void SerialLaser::send(const std::string& command) {
    try {
        transport_->write(command + terminator_, options_.replyTimeout);
    } catch (const LinkClosed&) {
        throw;
    } catch (const DeviceError& e) {
        throw DeviceError(where() + ": could not send '" + command + "': " + e.what());
    }
}

std::string SerialLaser::query(const std::string& command, const Accept& accept) {
    return query(command, accept, options_.replyTimeout);
}

std::string SerialLaser::query(const std::string& command, const Accept& accept, std::chrono::milliseconds timeout) {
    std::string last = "nothing";
    for (int attempt = 0; attempt < options_.attempts; ++attempt) {
        try {
            // Whatever is still buffered (garbage, a late reply to an earlier
            // try) cannot be the answer to this command.
            transport_->discardInput();
            transport_->write(command + terminator_, options_.replyTimeout);
            const std::string reply = trimmed(transport_->readLine(terminator_, timeout, kMaxReplyBytes));
            if (accept(reply)) return reply;
            last = "'" + printable(reply) + "'";
        } catch (const LinkClosed&) {
            throw;
        } catch (const LinkTimeout&) {
            last = "no complete reply within " + std::to_string(timeout.count()) + " ms";
        } catch (const DeviceError& e) {  // e.g. an over-long line
            last = e.what();
        }
    }
    throw DeviceError(where() + ": no valid reply to '" + command + "' after " + std::to_string(options_.attempts) +
                      " attempts (last: " + last + ")");
}

double SerialLaser::queryNumber(const std::string& command, double min, double max) {
    double value = 0;
    query(command, [&](const std::string& reply) { return parseNumber(reply, value) && value >= min && value <= max; });
    return value;
}

void SerialLaser::identify(const std::string& modelTag, const std::string& instrument) {
    identity_ = query("*IDN?", [](const std::string& reply) { return reply.find(',') != std::string::npos; });
    if (!containsNoCase(identity_, modelTag))
        throw DeviceError(where() + ": the instrument identifies as '" + printable(identity_) + "', not " + instrument +
                          " (check --laser-model)");
}

bool SerialLaser::operationComplete(std::chrono::milliseconds replyTimeout) {
    bool done = false;
    query("*OPC?", [&](const std::string& reply) { return parseOnOff(reply, done); }, replyTimeout);
    return done;
}

std::vector<std::string> SerialLaser::drainScpiErrors(const std::string& command) {
    std::vector<std::string> errors;
    for (int i = 0; i < kMaxQueueEntries; ++i) {
        int code = 0;
        std::string message;
        query(command, [&](const std::string& reply) { return parseScpiError(reply, code, message); });
        if (code == 0) break;
        errors.push_back(std::to_string(code) + ": " + message);
    }
    return errors;
}

void SerialLaser::setWavelengthNm(double targetNm) {
    if (!std::isfinite(targetNm) || !range_.contains(targetNm)) {
        throw InputError(model_ + ": wavelength " + (std::isfinite(targetNm) ? formatNm(targetNm) : "(not a number)") +
                         " is outside the laser's range " + formatNm(range_.min) + " to " + formatNm(range_.max));
    }
    // The instruments resolve 0.1 pm: the setting is sent with 4 decimals.
    const double sentNm = std::round(targetNm * 1e4) / 1e4;
    double reportedNm = 0;
    for (int attempt = 0; attempt < options_.attempts; ++attempt) {
        sendWavelength(sentNm);
        reportedNm = wavelengthNm();
        if (std::abs(reportedNm - sentNm) <= 2e-4) return;
    }
    std::string message = where() + ": asked for " + formatNm(sentNm) + ", the laser reports " + formatNm(reportedNm);
    const auto errors = errorQueue();
    for (size_t i = 0; i < errors.size(); ++i) message += (i ? "; " : " (errors: ") + errors[i];
    throw DeviceError(message + (errors.empty() ? "" : ")"));
}

void SerialLaser::setPowerMw(double targetMw) {
    if (!std::isfinite(targetMw) || targetMw < powerRange_.min || targetMw > powerRange_.max) {
        std::ostringstream message;
        message << model_ << ": power " << targetMw << " mW is outside the laser's range " << powerRange_.min << " to "
                << powerRange_.max << " mW";
        throw InputError(message.str());
    }
    const double sentMw = std::round(targetMw * 100) / 100;  // 0.01 mW steps
    double reportedMw = 0;
    for (int attempt = 0; attempt < options_.attempts; ++attempt) {
        sendPower(sentMw);
        if (!powerReadbackComparable()) return;
        reportedMw = powerMw();
        if (std::abs(reportedMw - sentMw) <= 0.01 + 0.01 * sentMw) return;
    }
    std::ostringstream message;
    message << where() << ": asked for " << sentMw << " mW, the laser reports " << reportedMw << " mW";
    const auto errors = errorQueue();
    for (size_t i = 0; i < errors.size(); ++i) message << (i ? "; " : " (errors: ") << errors[i];
    if (!errors.empty()) message << ")";
    throw DeviceError(message.str());
}

void SerialLaser::setOutput(bool on) {
    sendOutput(on);
    commandedOutput_ = on;
}

void SerialLaser::waitUntilSettled(std::chrono::milliseconds timeout) {
    using Clock = std::chrono::steady_clock;
    const auto deadline = Clock::now() + timeout;
    for (;;) {
        // A real 8164B holds its *OPC? reply until it is done: let a poll wait
        // for as long as there is time left.
        const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
        const bool stillBusy = busy(std::max(options_.replyTimeout, left));
        bool outputMatches = false;
        if (!stillBusy) outputMatches = outputOn() == commandedOutput_;
        if (!stillBusy && outputMatches) return;
        if (Clock::now() >= deadline) {
            throw DeviceError(where() + ": not settled within " + std::to_string(timeout.count()) + " ms (" +
                              (stillBusy ? std::string("still tuning")
                                         : std::string("output still ") + (commandedOutput_ ? "off" : "on")) +
                              ")");
        }
        std::this_thread::sleep_for(options_.pollInterval);
    }
}

}  // namespace laser_detail

}  // namespace ringalign::devices
