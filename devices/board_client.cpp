#include "board_client.hpp"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>

#include "error.hpp"
#include "ringalign_due/src/board_protocol.hpp"  // the capture encoding, shared with the firmware

namespace ringalign::devices {

namespace {

using Clock = std::chrono::steady_clock;
constexpr int kWatchdogTripped = 7;  // PROTOCOL.md error codes
constexpr int kMalformed = 1;

std::vector<std::string> splitWords(const std::string& text) {
    std::vector<std::string> words;
    size_t i = 0;
    while (i < text.size()) {
        while (i < text.size() && text[i] == ' ') ++i;
        const size_t start = i;
        while (i < text.size() && text[i] != ' ') ++i;
        if (i > start) words.push_back(text.substr(start, i - start));
    }
    return words;
}

bool parseUnsigned(const std::string& s, std::uint32_t& value) {
    if (s.empty() || s.size() > 9) return false;
    std::uint32_t v = 0;
    for (char c : s) {
        if (c < '0' || c > '9') return false;
        v = v * 10 + static_cast<std::uint32_t>(c - '0');
    }
    value = v;
    return true;
}

// ADC counts with an optional fraction: digits[.digits]
bool parseCounts(const std::string& s, double& value) {
    if (s.empty() || s.size() > 16) return false;
    int dots = 0;
    for (char c : s) {
        if (c == '.') ++dots;
        else if (c < '0' || c > '9') return false;
    }
    if (dots > 1 || s.front() == '.' || s.back() == '.') return false;
    value = std::strtod(s.c_str(), nullptr);
    return std::isfinite(value);
}

bool hasField(const std::vector<std::string>& words, const std::string& key) {
    for (size_t i = 1; i < words.size(); ++i)
        if (words[i].rfind(key + "=", 0) == 0) return true;
    return false;
}

int field(const std::vector<std::string>& words, const std::string& key) {
    for (size_t i = 1; i < words.size(); ++i)
        if (words[i].rfind(key + "=", 0) == 0) {
            std::uint32_t v = 0;
            if (!parseUnsigned(words[i].substr(key.size() + 1), v))
                throw DeviceError("board identification: field '" + key + "' is not a number");
            return static_cast<int>(v);
        }
    throw DeviceError("board identification: field '" + key + "' missing");
}

}  // namespace

bool parseBoardReply(const std::string& rawLine, BoardReply& reply, std::string& why) {
    reply = BoardReply{};
    std::string line = rawLine;
    if (!line.empty() && line.back() == '\n') line.pop_back();
    if (!line.empty() && line.back() == '\r') line.pop_back();
    for (unsigned char c : line)
        if (c < 32 || c > 126) {
            why = "non-ASCII bytes";
            return false;
        }
    std::vector<std::string> words = splitWords(line);
    size_t first = 0;
    if (!words.empty() && words[0][0] == '#') {
        if (!parseUnsigned(words[0].substr(1), reply.tag)) {
            why = "bad tag";
            return false;
        }
        reply.tagged = true;
        first = 1;
    }
    if (first >= words.size()) {
        why = "empty reply";
        return false;
    }
    if (words[first] == "OK") {
        reply.ok = true;
        reply.words.assign(words.begin() + static_cast<long>(first) + 1, words.end());
        return true;
    }
    if (words[first] == "ERR") {
        std::uint32_t code = 0;
        if (first + 1 >= words.size() || !parseUnsigned(words[first + 1], code) || code == 0 || code > 99) {
            why = "ERR without a code";
            return false;
        }
        reply.errorCode = static_cast<int>(code);
        for (size_t i = first + 2; i < words.size(); ++i) reply.errorText += (reply.errorText.empty() ? "" : " ") + words[i];
        return true;
    }
    why = "neither OK nor ERR";
    return false;
}

BoardInfo parseIdentifyReply(const BoardReply& reply) {
    const auto& w = reply.words;
    if (!reply.ok || w.size() < 2 || w[1].rfind("fw=", 0) != 0)
        throw DeviceError("board identification: not a RingAlign board reply");
    BoardInfo info;
    info.name = w[0];
    info.firmwareVersion = w[1].substr(3);
    info.channels = field(w, "channels");
    info.dacBits = field(w, "dac_bits");
    info.dacFullScaleV = field(w, "dac_fs_mv") / 1000.0;
    info.adcBits = field(w, "adc_bits");
    info.adcRefV = field(w, "adc_ref_mv") / 1000.0;
    info.codeLimit = field(w, "code_limit");
    info.settleUs = field(w, "settle_us");
    info.watchdogMs = field(w, "watchdog_ms");
    info.maxRequestBytes = field(w, "max_request");
    info.captureMaxPoints = hasField(w, "capture_max") ? field(w, "capture_max") : 0;  // firmware 1.0 had none
    if (info.channels < 1 || info.channels > 64) throw DeviceError("board identification: implausible channel count");
    if (info.dacBits < 1 || info.dacBits > 16 || info.adcBits < 1 || info.adcBits > 24)
        throw DeviceError("board identification: implausible DAC/ADC resolution");
    if (info.codeLimit > (1 << info.dacBits) - 1)
        throw DeviceError("board identification: code limit beyond the DAC range");
    if (!(info.adcRefV > 0) || !(info.dacFullScaleV > 0))
        throw DeviceError("board identification: zero DAC or ADC full scale");
    return info;
}

Reading parseReadReply(const BoardReply& reply) {
    Reading r;
    if (!reply.ok || reply.words.size() != 2 || !parseCounts(reply.words[0], r.drop) ||
        !parseCounts(reply.words[1], r.thru))
        throw DeviceError("board READ reply is not two readings");
    return r;
}

std::vector<Reading> parseSweepReply(const BoardReply& reply, int expectedCount) {
    std::uint32_t count = 0;
    if (!reply.ok || reply.words.empty() || !parseUnsigned(reply.words[0], count))
        throw DeviceError("board SWEEP reply has no reading count");
    if (static_cast<int>(count) != expectedCount || reply.words.size() != count + 1)
        throw DeviceError("board SWEEP reply holds " + std::to_string(reply.words.size() - 1) + " readings, expected " +
                          std::to_string(expectedCount));
    std::vector<Reading> out(count);
    for (std::uint32_t i = 0; i < count; ++i) {
        const std::string& pair = reply.words[i + 1];
        const auto comma = pair.find(',');
        if (comma == std::string::npos || !parseCounts(pair.substr(0, comma), out[i].drop) ||
            !parseCounts(pair.substr(comma + 1), out[i].thru))
            throw DeviceError("board SWEEP reply: reading " + std::to_string(i) + " is not drop,thru");
    }
    return out;
}

CaptureChunk parseFetchReply(const BoardReply& reply) {
    const auto& w = reply.words;
    std::uint32_t captured = 0, first = 0;
    if (!reply.ok || w.size() < 3 || w.size() > 4 || !parseUnsigned(w[1], captured) || !parseUnsigned(w[2], first))
        throw DeviceError("board FETCH reply is not '<state> <captured> <first> [data]'");
    static const char* const states[] = {"idle", "armed", "done", "timeout", "stopped"};
    if (std::find(std::begin(states), std::end(states), w[0]) == std::end(states))
        throw DeviceError("board FETCH reply: unknown capture state '" + printableBytes(w[0]) + "'");
    CaptureChunk chunk;
    chunk.state = w[0];
    chunk.captured = static_cast<int>(captured);
    chunk.first = static_cast<int>(first);
    if (w.size() == 4) {
        const std::string& data = w[3];
        if (data.size() % 4 != 0 || first + data.size() / 4 > captured)
            throw DeviceError("board FETCH reply: " + std::to_string(data.size()) +
                              " data characters do not make whole points up to the captured count");
        for (size_t k = 0; k < data.size(); k += 4) {
            std::uint16_t drop = 0, thru = 0;
            if (!ringalign_fw::decodeCapturePoint(data.data() + k, &drop, &thru))
                throw DeviceError("board FETCH reply: point " + std::to_string(first + k / 4) + " is not encoded");
            chunk.readings.push_back({static_cast<double>(drop), static_cast<double>(thru)});
        }
    }
    return chunk;
}

BoardClient::BoardClient(std::unique_ptr<Transport> transport, const BoardOptions& options)
    : transport_(std::move(transport)), options_(options) {
    if (!transport_) throw DeviceError("board: no link");
    if (options_.attempts < 1) options_.attempts = 1;
    if (options_.samplesPerRead < 1 || options_.samplesPerRead > 1024)
        throw InputError("board: samples per read must be between 1 and 1024");
    // Tags start somewhere new each session, so a late reply from an earlier one cannot match.
    nextTag_ = static_cast<std::uint32_t>(Clock::now().time_since_epoch().count() / 1000 % 100000000) + 1;
    transport_->discardInput();
    BoardReply reply;
    try {
        reply = request("ID");
    } catch (const DeviceError& e) {
        if (std::string(e.what()).find("watchdog tripped") == std::string::npos) throw;
        reply = request("ID");  // the trip happened before we connected: acknowledged
    }
    info_ = parseIdentifyReply(reply);
}

double BoardClient::countsToVolts(double counts) const {
    return counts * info_.adcRefV / (std::ldexp(1.0, info_.adcBits) - 1.0);
}

BoardReply BoardClient::request(const std::string& command, std::chrono::milliseconds extraTime,
                                size_t maxReplyBytes) {
    std::string lastProblem = "no reply";
    for (int attempt = 0; attempt < options_.attempts; ++attempt) {
        const std::uint32_t tag = nextTag_;
        nextTag_ = nextTag_ >= 999999999u ? 1 : nextTag_ + 1;
        if (attempt > 0) transport_->discardInput();  // resynchronise after garbage or a partial line
        const auto timeout = options_.replyTimeout + extraTime;
        transport_->write("#" + std::to_string(tag) + " " + command + "\n", options_.replyTimeout);
        ++roundTrips_;
        const auto deadline = Clock::now() + timeout;
        try {
            for (;;) {
                const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(deadline - Clock::now());
                if (left.count() <= 0) throw LinkTimeout(transport_->name() + ": no reply within " +
                                                         std::to_string(timeout.count()) + " ms");
                const std::string line = transport_->readLine('\n', left, maxReplyBytes);
                BoardReply reply;
                std::string why;
                if (!parseBoardReply(line, reply, why)) {
                    lastProblem = "garbage (" + why + "): \"" + printableBytes(line, 80) + "\"";
                    continue;  // its own line, or our reply corrupted: keep listening until the deadline
                }
                if (!reply.tagged || reply.tag != tag) {
                    lastProblem = "reply to another request: \"" + printableBytes(line, 80) + "\"";
                    continue;
                }
                if (reply.ok) return reply;
                if (reply.errorCode == kMalformed) {  // our request was corrupted on the way: send again
                    lastProblem = "board says: " + reply.errorText;
                    break;
                }
                if (reply.errorCode == kWatchdogTripped)
                    throw DeviceError("board on " + transport_->name() + ": watchdog tripped (the host was silent); "
                                      "heaters were set to 0 V");
                throw DeviceError("board on " + transport_->name() + " refused '" + command + "': ERR " +
                                  std::to_string(reply.errorCode) + " " + reply.errorText);
            }
        } catch (const LinkClosed&) {
            throw;
        } catch (const LinkTimeout& e) {
            lastProblem = e.what();
        } catch (const DeviceError& e) {
            const std::string what = e.what();
            if (what.find("longer than") == std::string::npos) throw;  // the board's own refusal
            lastProblem = what;
        }
    }
    throw DeviceError("board on " + transport_->name() + ": no valid reply to '" + command + "' after " +
                      std::to_string(options_.attempts) + " attempts (last: " + lastProblem + ")");
}

void BoardClient::checkCode(int channel, int code) const {
    if (channel < 0 || channel >= info_.channels)
        throw InputError("board: heater " + std::to_string(channel) + " does not exist (board has " +
                         std::to_string(info_.channels) + ")");
    if (code < 0 || code > info_.codeLimit)
        throw InputError("board: code " + std::to_string(code) + " for heater " + std::to_string(channel) +
                         " is outside 0.." + std::to_string(info_.codeLimit) + " (the heater limit)");
}

void BoardClient::setCode(int channel, int code) {
    checkCode(channel, code);
    request("SET " + std::to_string(channel) + " " + std::to_string(code));
}

std::string BoardClient::codeList(const std::vector<int>& codes) const {
    if (static_cast<int>(codes.size()) != info_.channels)
        throw InputError("board: " + std::to_string(codes.size()) + " codes for " + std::to_string(info_.channels) +
                         " heaters");
    std::string list;
    for (size_t i = 0; i < codes.size(); ++i) {
        checkCode(static_cast<int>(i), codes[i]);
        list += " " + std::to_string(codes[i]);
    }
    return list;
}

void BoardClient::setCodes(const std::vector<int>& codes) { request("SETALL" + codeList(codes)); }

Reading BoardClient::setCodesAndRead(const std::vector<int>& codes) {
    const std::string command = "SETREAD" + codeList(codes) + " " + std::to_string(options_.samplesPerRead);
    const Reading counts = parseReadReply(request(command));
    return {countsToVolts(counts.drop), countsToVolts(counts.thru)};
}

std::vector<int> BoardClient::codes() {
    const BoardReply reply = request("GET");
    if (static_cast<int>(reply.words.size()) != info_.channels) throw DeviceError("board GET reply: wrong count");
    std::vector<int> out;
    for (const auto& w : reply.words) {
        std::uint32_t v = 0;
        if (!parseUnsigned(w, v)) throw DeviceError("board GET reply: not a code: " + printableBytes(w));
        out.push_back(static_cast<int>(v));
    }
    return out;
}

Reading BoardClient::read() {
    const Reading counts = parseReadReply(request("READ " + std::to_string(options_.samplesPerRead)));
    return {countsToVolts(counts.drop), countsToVolts(counts.thru)};
}

std::vector<Reading> BoardClient::sweep(int channel, int from, int to, int step) {
    checkCode(channel, from);
    checkCode(channel, to);
    if (step < 1) throw InputError("board: sweep step must be at least 1");
    const int count = std::abs(to - from) / step + 1;
    // The board's own time: settling plus conversions (~10 us each on the Due), per step.
    const auto boardTime = std::chrono::milliseconds(
        static_cast<long>(count * (info_.settleUs + 20.0 * options_.samplesPerRead) / 1000.0) + 1);
    const BoardReply reply = request("SWEEP " + std::to_string(channel) + " " + std::to_string(from) + " " +
                                         std::to_string(to) + " " + std::to_string(options_.samplesPerRead) +
                                         (step == 1 ? "" : " " + std::to_string(step)),
                                     boardTime, 64 + 32 * static_cast<size_t>(count));
    std::vector<Reading> readings = parseSweepReply(reply, count);
    for (Reading& r : readings) r = {countsToVolts(r.drop), countsToVolts(r.thru)};
    return readings;
}

void BoardClient::armCapture(int points, int samples, std::chrono::milliseconds timeout) {
    if (info_.captureMaxPoints == 0)
        throw DeviceError("board on " + transport_->name() + " (fw " + info_.firmwareVersion +
                          ") has no triggered capture: flash firmware 1.1 or measure stepped");
    if (points < 1 || points > info_.captureMaxPoints)
        throw InputError("board: a capture holds 1.." + std::to_string(info_.captureMaxPoints) + " points, not " +
                         std::to_string(points));
    if (samples < 1 || samples > 16) throw InputError("board: 1..16 samples per trigger edge");
    const long ms = std::max<long>(1, static_cast<long>(timeout.count()));
    request("ARM " + std::to_string(points) + " " + std::to_string(samples) + " " + std::to_string(ms));
}

CaptureChunk BoardClient::fetchCapture(int first, int maxPoints) {
    maxPoints = std::clamp(maxPoints, 1, 256);
    CaptureChunk chunk = parseFetchReply(
        request("FETCH " + std::to_string(first) + " " + std::to_string(maxPoints), {}, 64 + 4 * maxPoints));
    if (chunk.first != first) throw DeviceError("board FETCH reply starts at another point");
    for (Reading& r : chunk.readings) r = {countsToVolts(r.drop), countsToVolts(r.thru)};
    return chunk;
}

void BoardClient::disarmCapture() { request("DISARM"); }

void BoardClient::safe() { request("SAFE"); }

void BoardClient::setWatchdogMs(int ms) {
    if (ms != 0 && (ms < 50 || ms > 600000)) throw InputError("board: watchdog time must be 0 (off) or 50..600000 ms");
    request("WDOG " + std::to_string(ms));
    info_.watchdogMs = ms;
}

void BoardClient::ping() { request("PING"); }

}  // namespace ringalign::devices
