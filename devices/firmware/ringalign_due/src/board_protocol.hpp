#pragma once
// The controller board's protocol core (devices/firmware/PROTOCOL.md): line
// assembly with a bounded length, parser, command table, error codes with
// text, watchdog. Plain C++ with no heap, no exceptions and no Arduino headers,
// so the same code runs in the Due firmware and in the host's emulator, and is
// unit-tested and fuzzed on the host. Only BoardHardware touches pins.
#include <stddef.h>
#include <stdint.h>
#include <string.h>

namespace ringalign_fw {

constexpr int kMaxChannels = 16;
constexpr size_t kMaxRequestBytes = 160;  // a longer line is refused (E_TOO_LONG)
constexpr uint32_t kMaxSamples = 1024;    // 1024 x 4095 fits in 32 bits
constexpr uint32_t kMinWatchdogMs = 50, kMaxWatchdogMs = 600000;
// Triggered capture (ARM/FETCH/DISARM): one reading of both photodiodes per
// trigger edge, kept as 24 bits (12 per photodiode): 32 KB of the Due's 96 KB.
constexpr uint32_t kMaxCapturePoints = 8192;
constexpr uint32_t kMaxCaptureSamples = 16;    // conversions averaged per edge (they must fit between edges)
constexpr uint32_t kMaxFetchPoints = 256;      // per FETCH reply: 4 characters each, ~1 KB, ~90 ms at 115200
constexpr uint32_t kMaxCaptureTimeoutMs = 600000;
constexpr const char* kFirmwareVersion = "1.1.0";

enum ErrorCode : uint8_t {
    E_MALFORMED = 1,   // not ASCII words and numbers, or a bad tag
    E_UNKNOWN = 2,     // no such command
    E_ARGUMENTS = 3,   // wrong number of arguments
    E_RANGE = 4,       // channel, sample count, sweep step or watchdog time out of range
    E_LIMIT = 5,       // heater code above the configured limit: refused, nothing changed
    E_TOO_LONG = 6,    // request longer than kMaxRequestBytes
    E_WATCHDOG = 7,    // the watchdog set every heater to 0 V since the last request
    E_BUSY = 8,        // a capture is armed: the ADC belongs to the trigger until it ends
};

// Where a triggered capture stands (FETCH and DISARM report it by name).
enum CaptureState : uint8_t { CAPTURE_IDLE, CAPTURE_ARMED, CAPTURE_DONE, CAPTURE_TIMEOUT, CAPTURE_STOPPED };

inline const char* captureStateName(uint8_t state) {
    switch (state) {
        case CAPTURE_ARMED: return "armed";
        case CAPTURE_DONE: return "done";
        case CAPTURE_TIMEOUT: return "timeout";
        case CAPTURE_STOPPED: return "stopped";
        default: return "idle";
    }
}

// The capture's compact encoding: each point is 24 bits, drop << 12 | thru
// (mean ADC counts, rounded, 0..4095), as 4 characters of the base64
// alphabet, most significant first. Printable, no spaces: 4 bytes per point.
constexpr const char* kCaptureAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
inline int captureDigit(char c) {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
}
inline void encodeCapturePoint(uint32_t packed, char out[4]) {
    for (int i = 0; i < 4; ++i) out[i] = kCaptureAlphabet[(packed >> (18 - 6 * i)) & 63u];
}
// False for a character outside the alphabet.
inline bool decodeCapturePoint(const char in[4], uint16_t* drop, uint16_t* thru) {
    uint32_t v = 0;
    for (int i = 0; i < 4; ++i) {
        const int d = captureDigit(in[i]);
        if (d < 0) return false;
        v = (v << 6) | static_cast<uint32_t>(d);
    }
    *drop = static_cast<uint16_t>(v >> 12);
    *thru = static_cast<uint16_t>(v & 0xfffu);
    return true;
}

inline const char* errorText(uint8_t code) {
    switch (code) {
        case E_MALFORMED: return "malformed request";
        case E_UNKNOWN: return "unknown command";
        case E_ARGUMENTS: return "wrong number of arguments";
        case E_RANGE: return "value out of range";
        case E_LIMIT: return "code above the heater limit";
        case E_TOO_LONG: return "request too long";
        case E_WATCHDOG: return "watchdog tripped: heaters were set to 0 V";
        case E_BUSY: return "capture in progress";
        default: return "error";
    }
}

struct BoardConfig {
    const char* name = "ringalign-board";  // no spaces
    uint8_t channels = 8;
    uint8_t dacBits = 8;
    uint16_t dacFullScaleMv = 3000;  // MAX509 output at full code
    uint8_t adcBits = 12;
    uint16_t adcRefMv = 3300;
    uint16_t codeLimit = 255;        // highest code any heater may get (voltage limit)
    uint16_t settleUs = 200;         // after a heater change, before sampling
};

// The pin-level part: the Due sketch binds it to SPI/LDAC and analogRead, the
// emulator to the simulated chip.
class BoardHardware {
public:
    virtual ~BoardHardware() {}
    // All channels' codes, applied together (MAX509: load every DAC, then LDAC).
    virtual void applyCodes(const uint16_t* codes, int count) = 0;
    virtual void settle(uint16_t microseconds) = 0;
    // Sums of `samples` ADC conversions of the drop and the through photodiode.
    virtual void sampleAdc(uint32_t samples, uint32_t* dropSum, uint32_t* thruSum) = 0;
    // Milliseconds since power-up (wraps; only differences are used).
    virtual uint32_t nowMs() = 0;
};

class ReplySink {
public:
    virtual ~ReplySink() {}
    virtual void write(const char* bytes, size_t count) = 0;
};

class BoardProtocol {
public:
    BoardProtocol(const BoardConfig& config, BoardHardware& hardware, ReplySink& out)
        : config_(config), hardware_(hardware), out_(out) {
        if (config_.channels > kMaxChannels) config_.channels = kMaxChannels;
        const uint32_t fullCode = (1u << config_.dacBits) - 1;
        if (config_.codeLimit > fullCode) config_.codeLimit = static_cast<uint16_t>(fullCode);
        memset(codes_, 0, sizeof codes_);
        hardware_.applyCodes(codes_, config_.channels);  // power-up: every heater at 0 V
    }

    const BoardConfig& config() const { return config_; }
    const uint16_t* codes() const { return codes_; }
    uint32_t watchdogMs() const { return watchdogMs_; }
    bool watchdogTripped() const { return tripped_; }

    // One received byte. A complete line is answered before this returns.
    void feed(char c) {
        if (c == '\n') {
            if (overflow_) {
                replyTagFromBuffer();
                error(E_TOO_LONG);
            } else {
                line_[length_] = '\0';
                if (length_ > 0) handleLine();
            }
            // The host is alive, whatever it sent; counted from the end of the
            // reply so a long on-board sweep is not host silence.
            lastRequestMs_ = hardware_.nowMs();
            length_ = 0;
            overflow_ = false;
            return;
        }
        if (c == '\r') return;  // tolerated before LF
        if (length_ < kMaxRequestBytes) line_[length_++] = c;
        else overflow_ = true;
    }

    // Called often by the main loop: the watchdog.
    void tick() {
        if (captureState_ == CAPTURE_ARMED &&
            static_cast<uint32_t>(hardware_.nowMs() - armedAtMs_) >= captureTimeoutMs_)
            captureState_ = CAPTURE_TIMEOUT;  // the edges stopped coming (or never came)
        if (watchdogMs_ == 0 || tripped_) return;
        if (static_cast<uint32_t>(hardware_.nowMs() - lastRequestMs_) >= watchdogMs_) {
            zeroAll();
            if (captureState_ == CAPTURE_ARMED) captureState_ = CAPTURE_STOPPED;
            tripped_ = true;
        }
    }

    // One trigger edge: the firmware's interrupt handler (the emulator's
    // trigger line) calls it. While armed, samples both photodiodes and keeps
    // the reading; otherwise does nothing. Never called re-entrantly.
    void triggerEdge() {
        if (captureState_ != CAPTURE_ARMED) return;
        const uint32_t index = captured_;
        if (index >= captureTarget_) return;
        uint32_t drop = 0, thru = 0;
        hardware_.sampleAdc(captureSamples_, &drop, &thru);
        capture_[index] = (roundedMean(drop, captureSamples_) << 12) | roundedMean(thru, captureSamples_);
        captured_ = index + 1;  // published after the reading: FETCH only reads below it
        if (index + 1 >= captureTarget_) captureState_ = CAPTURE_DONE;
    }
    uint8_t captureState() const { return captureState_; }
    uint32_t capturedPoints() const { return captured_; }

private:
    struct Words {
        const char* word[kMaxChannels + 4];
        int count = 0;
    };

    static bool isDigits(const char* s) {
        if (!*s) return false;
        for (; *s; ++s)
            if (*s < '0' || *s > '9') return false;
        return true;
    }
    // Unsigned decimal, at most 9 digits: no signs, no hex, no overflow.
    static bool parseNumber(const char* s, uint32_t* value) {
        if (!isDigits(s) || strlen(s) > 9) return false;
        uint32_t v = 0;
        for (; *s; ++s) v = v * 10 + static_cast<uint32_t>(*s - '0');
        *value = v;
        return true;
    }

    void handleLine() {
        hasTag_ = false;
        for (size_t i = 0; i < length_; ++i) {
            const char c = line_[i];
            if (c < 32 || c > 126) {  // garbage: answer, never act
                replyTagFromBuffer();
                error(E_MALFORMED);
                return;
            }
        }
        Words w;
        char* p = line_;
        while (*p) {
            while (*p == ' ') *p++ = '\0';
            if (!*p) break;
            if (w.count == static_cast<int>(sizeof w.word / sizeof w.word[0])) {
                error(E_ARGUMENTS);
                return;
            }
            w.word[w.count++] = p;
            while (*p && *p != ' ') ++p;
        }
        if (w.count == 0) return;
        int first = 0;
        if (w.word[0][0] == '#') {
            if (!parseNumber(w.word[0] + 1, &tag_)) {
                error(E_MALFORMED);
                return;
            }
            hasTag_ = true;
            first = 1;
        }
        if (first >= w.count) {
            error(E_MALFORMED);
            return;
        }
        if (tripped_) {  // tell the host once that its heaters were switched off
            tripped_ = false;
            error(E_WATCHDOG);
            return;
        }
        dispatch(w.word + first, w.count - first);
    }

    void dispatch(const char* const* word, int count) {
        const char* cmd = word[0];
        const int args = count - 1;
        uint32_t v[kMaxChannels + 3];
        for (int i = 0; i < args && i < kMaxChannels + 3; ++i)
            if (!parseNumber(word[i + 1], &v[i])) {
                error(E_MALFORMED);
                return;
            }
        if (args > kMaxChannels + 2) {
            error(E_ARGUMENTS);
            return;
        }
        if (!strcmp(cmd, "ID")) {
            if (args != 0) return error(E_ARGUMENTS);
            beginOk();
            put(" ");
            put(config_.name);
            put(" fw=");
            put(kFirmwareVersion);
            putField("channels", config_.channels);
            putField("dac_bits", config_.dacBits);
            putField("dac_fs_mv", config_.dacFullScaleMv);
            putField("adc_bits", config_.adcBits);
            putField("adc_ref_mv", config_.adcRefMv);
            putField("code_limit", config_.codeLimit);
            putField("settle_us", config_.settleUs);
            putField("watchdog_ms", watchdogMs_);
            putField("max_request", static_cast<uint32_t>(kMaxRequestBytes));
            putField("capture_max", kMaxCapturePoints);
            end();
        } else if (!strcmp(cmd, "PING")) {
            if (args != 0) return error(E_ARGUMENTS);
            beginOk();
            end();
        } else if (!strcmp(cmd, "SET")) {
            if (args != 2) return error(E_ARGUMENTS);
            if (v[0] >= config_.channels) return error(E_RANGE);
            if (v[1] > config_.codeLimit) return error(E_LIMIT);
            codes_[v[0]] = static_cast<uint16_t>(v[1]);
            hardware_.applyCodes(codes_, config_.channels);
            beginOk();
            end();
        } else if (!strcmp(cmd, "SETALL")) {
            if (args != config_.channels) return error(E_ARGUMENTS);
            for (int i = 0; i < args; ++i)
                if (v[i] > config_.codeLimit) return error(E_LIMIT);  // all or nothing
            for (int i = 0; i < args; ++i) codes_[i] = static_cast<uint16_t>(v[i]);
            hardware_.applyCodes(codes_, config_.channels);
            beginOk();
            end();
        } else if (!strcmp(cmd, "SETREAD")) {  // SETALL then READ: one round trip per reading
            if (args != config_.channels + 1) return error(E_ARGUMENTS);
            if (captureState_ == CAPTURE_ARMED) return error(E_BUSY);
            const uint32_t n = v[config_.channels];
            if (n < 1 || n > kMaxSamples) return error(E_RANGE);
            for (int i = 0; i < config_.channels; ++i)
                if (v[i] > config_.codeLimit) return error(E_LIMIT);
            for (int i = 0; i < config_.channels; ++i) codes_[i] = static_cast<uint16_t>(v[i]);
            hardware_.applyCodes(codes_, config_.channels);
            hardware_.settle(config_.settleUs);
            replyReading(n);
        } else if (!strcmp(cmd, "GET")) {
            if (args != 0) return error(E_ARGUMENTS);
            beginOk();
            for (int i = 0; i < config_.channels; ++i) {
                put(" ");
                putUnsigned(codes_[i]);
            }
            end();
        } else if (!strcmp(cmd, "READ")) {
            if (args != 1) return error(E_ARGUMENTS);
            if (v[0] < 1 || v[0] > kMaxSamples) return error(E_RANGE);
            if (captureState_ == CAPTURE_ARMED) return error(E_BUSY);
            replyReading(v[0]);
        } else if (!strcmp(cmd, "SWEEP")) {
            if (args != 4 && args != 5) return error(E_ARGUMENTS);
            const uint32_t ch = v[0], from = v[1], to = v[2], n = v[3], stride = args == 5 ? v[4] : 1;
            if (ch >= config_.channels || n < 1 || n > kMaxSamples) return error(E_RANGE);
            if (stride < 1 || stride > 65535) return error(E_RANGE);
            if (from > config_.codeLimit || to > config_.codeLimit) return error(E_LIMIT);
            if (captureState_ == CAPTURE_ARMED) return error(E_BUSY);
            const int step = to >= from ? static_cast<int>(stride) : -static_cast<int>(stride);
            const uint32_t points = (to >= from ? to - from : from - to) / stride + 1;
            beginOk();
            put(" ");
            putUnsigned(points);
            for (uint32_t k = 0; k < points; ++k) {
                codes_[ch] = static_cast<uint16_t>(static_cast<int32_t>(from) + step * static_cast<int32_t>(k));
                hardware_.applyCodes(codes_, config_.channels);
                hardware_.settle(config_.settleUs);
                uint32_t drop = 0, thru = 0;
                hardware_.sampleAdc(n, &drop, &thru);
                put(" ");
                putMean(drop, n);
                put(",");
                putMean(thru, n);
            }
            end();
        } else if (!strcmp(cmd, "ARM")) {
            if (args != 3) return error(E_ARGUMENTS);
            if (v[0] < 1 || v[0] > kMaxCapturePoints || v[1] < 1 || v[1] > kMaxCaptureSamples || v[2] < 1 ||
                v[2] > kMaxCaptureTimeoutMs)
                return error(E_RANGE);
            captureState_ = CAPTURE_IDLE;  // no edge is taken while the capture is set up
            captured_ = 0;
            captureTarget_ = v[0];
            captureSamples_ = v[1];
            captureTimeoutMs_ = v[2];
            armedAtMs_ = hardware_.nowMs();
            captureState_ = CAPTURE_ARMED;
            beginOk();
            putField("points", captureTarget_);
            end();
        } else if (!strcmp(cmd, "FETCH")) {
            if (args != 2) return error(E_ARGUMENTS);
            const uint32_t captured = captured_;
            if (v[0] > captured || v[1] < 1 || v[1] > kMaxFetchPoints) return error(E_RANGE);
            const uint8_t state = captureState_;
            const uint32_t last = captured - v[0] > v[1] ? v[0] + v[1] : captured;
            beginOk();
            put(" ");
            put(captureStateName(state));
            put(" ");
            putUnsigned(captured);
            put(" ");
            putUnsigned(v[0]);
            if (last > v[0]) {
                put(" ");
                char digits[4];
                for (uint32_t k = v[0]; k < last; ++k) {
                    encodeCapturePoint(capture_[k], digits);
                    out_.write(digits, 4);
                }
            }
            end();
        } else if (!strcmp(cmd, "DISARM")) {
            if (args != 0) return error(E_ARGUMENTS);
            if (captureState_ == CAPTURE_ARMED) captureState_ = CAPTURE_STOPPED;
            beginOk();
            put(" ");
            put(captureStateName(captureState_));
            put(" ");
            putUnsigned(captured_);
            end();
        } else if (!strcmp(cmd, "SAFE")) {
            if (args != 0) return error(E_ARGUMENTS);
            zeroAll();
            beginOk();
            end();
        } else if (!strcmp(cmd, "WDOG")) {
            if (args != 1) return error(E_ARGUMENTS);
            if (v[0] != 0 && (v[0] < kMinWatchdogMs || v[0] > kMaxWatchdogMs)) return error(E_RANGE);
            watchdogMs_ = v[0];
            beginOk();
            putField("watchdog_ms", watchdogMs_);
            end();
        } else {
            error(E_UNKNOWN);
        }
    }

    // READ's reply: n conversions of each photodiode, averaged.
    void replyReading(uint32_t n) {
        uint32_t drop = 0, thru = 0;
        hardware_.sampleAdc(n, &drop, &thru);
        beginOk();
        put(" ");
        putMean(drop, n);
        put(" ");
        putMean(thru, n);
        end();
    }

    void zeroAll() {
        memset(codes_, 0, sizeof codes_);
        hardware_.applyCodes(codes_, config_.channels);
    }

    // The tag of a line we will not parse (garbage, too long), if it starts with one.
    void replyTagFromBuffer() {
        hasTag_ = false;
        if (length_ < 2 || line_[0] != '#') return;
        uint32_t v = 0;
        size_t i = 1;
        for (; i < length_ && i < 10 && line_[i] >= '0' && line_[i] <= '9'; ++i)
            v = v * 10 + static_cast<uint32_t>(line_[i] - '0');
        if (i > 1 && i < length_ && line_[i] == ' ') {
            tag_ = v;
            hasTag_ = true;
        }
    }

    void put(const char* s) { out_.write(s, strlen(s)); }
    void putUnsigned(uint32_t v) {
        char buf[12];
        int n = 0;
        do {
            buf[sizeof buf - 1 - n++] = static_cast<char>('0' + v % 10);
            v /= 10;
        } while (v);
        out_.write(buf + sizeof buf - n, static_cast<size_t>(n));
    }
    void putField(const char* key, uint32_t v) {
        put(" ");
        put(key);
        put("=");
        putUnsigned(v);
    }
    // sum / n rounded to whole counts, at most 12 bits (a capture point's field)
    static uint32_t roundedMean(uint32_t sum, uint32_t n) {
        const uint32_t mean = (sum + n / 2) / n;
        return mean > 0xfffu ? 0xfffu : mean;
    }
    // sum / n with two decimals, in integers (no float printing on the Due).
    void putMean(uint32_t sum, uint32_t n) {
        uint32_t whole = sum / n;
        uint32_t hundredths = static_cast<uint32_t>((static_cast<uint64_t>(sum % n) * 100 + n / 2) / n);
        if (hundredths >= 100) {
            ++whole;
            hundredths -= 100;
        }
        putUnsigned(whole);
        const char frac[3] = {'.', static_cast<char>('0' + hundredths / 10), static_cast<char>('0' + hundredths % 10)};
        out_.write(frac, 3);
    }
    void beginTag() {
        if (!hasTag_) return;
        put("#");
        putUnsigned(tag_);
        put(" ");
    }
    void beginOk() {
        beginTag();
        put("OK");
    }
    void end() { put("\n"); }
    void error(uint8_t code) {
        beginTag();
        put("ERR ");
        putUnsigned(code);
        put(" ");
        put(errorText(code));
        end();
    }

    BoardConfig config_;
    BoardHardware& hardware_;
    ReplySink& out_;
    uint16_t codes_[kMaxChannels];
    char line_[kMaxRequestBytes + 1];
    size_t length_ = 0;
    bool overflow_ = false;
    bool hasTag_ = false;
    uint32_t tag_ = 0;
    uint32_t watchdogMs_ = 0;  // 0: off until the host asks
    uint32_t lastRequestMs_ = 0;
    bool tripped_ = false;
    // The capture: the trigger's interrupt writes below, the main loop reads.
    volatile uint8_t captureState_ = CAPTURE_IDLE;
    volatile uint32_t captured_ = 0;
    uint32_t captureTarget_ = 0, captureSamples_ = 1, captureTimeoutMs_ = 0, armedAtMs_ = 0;
    uint32_t capture_[kMaxCapturePoints];
};

}  // namespace ringalign_fw
