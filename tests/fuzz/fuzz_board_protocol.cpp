// libFuzzer: arbitrary bytes into the board's protocol core (the firmware's
// parser), with time passing and trigger edges between the bytes. Invariants:
// no heater ever above the configured limit, exactly one well-formed reply
// line per request, nothing read out of bounds, the capture never past its count.
#include <cstdint>
#include <cstdlib>
#include <string>

#include "ringalign_due/src/board_protocol.hpp"

namespace {

constexpr uint16_t kLimit = 180;

struct CheckedPins : ringalign_fw::BoardHardware {
    uint32_t clock = 0;
    void applyCodes(const uint16_t* codes, int count) override {
        for (int i = 0; i < count; ++i)
            if (codes[i] > kLimit) std::abort();  // a heater past its limit
    }
    void settle(uint16_t) override {}
    void sampleAdc(uint32_t samples, uint32_t* dropSum, uint32_t* thruSum) override {
        if (samples < 1 || samples > ringalign_fw::kMaxSamples) std::abort();
        *dropSum = 4095 * samples;  // the largest sums the ADC can give
        *thruSum = 17 * samples + 3;
    }
    uint32_t nowMs() override { return clock; }
};

struct Lines : ringalign_fw::ReplySink {
    std::string text;
    void write(const char* bytes, size_t count) override { text.append(bytes, count); }
};

bool wellFormed(const std::string& line) {
    std::string rest = line;
    if (!rest.empty() && rest[0] == '#') {
        const size_t space = rest.find(' ');
        if (space == std::string::npos || space < 2 || space > 10) return false;
        rest = rest.substr(space + 1);
    }
    return rest == "OK" || rest.rfind("OK ", 0) == 0 || rest.rfind("ERR ", 0) == 0;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    ringalign_fw::BoardConfig config;
    config.channels = 5;
    config.codeLimit = kLimit;
    CheckedPins pins;
    Lines out;
    ringalign_fw::BoardProtocol protocol(config, pins, out);
    size_t lineFeeds = 0;
    for (size_t i = 0; i < size; ++i) {
        const char c = static_cast<char>(data[i]);
        if (c == '\x1d') {  // a byte the protocol never sees: time passes (exercises the watchdog)
            pins.clock += 37;
            protocol.tick();
            continue;
        }
        if (c == '\x1e') {  // nor this one: a trigger edge (exercises the capture)
            protocol.triggerEdge();
            continue;
        }
        protocol.feed(c);
        lineFeeds += c == '\n';
    }
    for (int i = 0; i < 5; ++i)
        if (protocol.codes()[i] > kLimit) std::abort();
    if (protocol.capturedPoints() > ringalign_fw::kMaxCapturePoints) std::abort();
    size_t replies = 0, start = 0;
    while (start < out.text.size()) {
        const size_t end = out.text.find('\n', start);
        if (end == std::string::npos) std::abort();  // a reply without its terminator
        if (!wellFormed(out.text.substr(start, end - start))) std::abort();
        ++replies;
        start = end + 1;
    }
    if (replies > lineFeeds) std::abort();  // never more than one reply per request
    return 0;
}
