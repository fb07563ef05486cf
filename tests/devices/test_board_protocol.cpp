// The board's protocol core (shared by the Due firmware and the emulator), on
// the host. The pin-level part is a recorder: the only piece that cannot run here.
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "ringalign_due/src/board_protocol.hpp"

using namespace ringalign_fw;

namespace {

struct RecordingPins : BoardHardware {
    std::vector<std::vector<uint16_t>> applied;  // every DAC update (one LDAC each)
    uint32_t clockMs = 0;
    uint32_t dropCount = 1000, thruCount = 3000;  // per sample
    uint32_t sampled = 0;
    void applyCodes(const uint16_t* codes, int count) override { applied.emplace_back(codes, codes + count); }
    void settle(uint16_t) override {}
    void sampleAdc(uint32_t samples, uint32_t* dropSum, uint32_t* thruSum) override {
        sampled += samples;
        // drop depends on ring 0's code so a sweep is visible in the reply
        const uint32_t d = dropCount + (applied.empty() ? 0 : applied.back()[0]);
        *dropSum = d * samples + samples / 3;  // a fraction, to check the decimals
        *thruSum = thruCount * samples;
    }
    uint32_t nowMs() override { return clockMs; }
};

struct Collect : ReplySink {
    std::string text;
    void write(const char* bytes, size_t count) override { text.append(bytes, count); }
};

struct Board {
    BoardConfig config;
    RecordingPins pins;
    Collect out;
    BoardProtocol protocol;
    explicit Board(uint16_t codeLimit = 200)
        : config(makeConfig(codeLimit)), protocol(config, pins, out) {}
    static BoardConfig makeConfig(uint16_t codeLimit) {
        BoardConfig c;
        c.channels = 5;
        c.codeLimit = codeLimit;
        return c;
    }
    std::string send(const std::string& bytes) {
        out.text.clear();
        for (char c : bytes) protocol.feed(c);
        return out.text;
    }
    std::vector<uint16_t> codes() const { return {protocol.codes(), protocol.codes() + 5}; }
};

}  // namespace

TEST(BoardProtocol, PowersUpWithEveryHeaterAtZero) {
    Board b;
    ASSERT_EQ(b.pins.applied.size(), 1u);
    EXPECT_EQ(b.pins.applied[0], std::vector<uint16_t>(5, 0));
}

TEST(BoardProtocol, IdentifiesItselfWithTagEchoed) {
    Board b;
    EXPECT_EQ(b.send("#17 ID\n"),
              "#17 OK ringalign-board fw=1.1.0 channels=5 dac_bits=8 dac_fs_mv=3000 adc_bits=12 adc_ref_mv=3300 "
              "code_limit=200 settle_us=200 watchdog_ms=0 max_request=160 capture_max=8192\n");
    EXPECT_EQ(b.send("PING\r\n"), "OK\n");  // untagged for a human at a terminal
}

TEST(BoardProtocol, SetOneAndSetAllTogether) {
    Board b;
    EXPECT_EQ(b.send("#1 SET 2 150\n"), "#1 OK\n");
    EXPECT_EQ(b.codes(), (std::vector<uint16_t>{0, 0, 150, 0, 0}));
    const size_t before = b.pins.applied.size();
    EXPECT_EQ(b.send("#2 SETALL 10 20 30 40 50\n"), "#2 OK\n");
    ASSERT_EQ(b.pins.applied.size(), before + 1) << "SETALL must be one simultaneous update";
    EXPECT_EQ(b.pins.applied.back(), (std::vector<uint16_t>{10, 20, 30, 40, 50}));
    EXPECT_EQ(b.send("#3 GET\n"), "#3 OK 10 20 30 40 50\n");
}

TEST(BoardProtocol, CodesAboveTheLimitAreRefusedAndNothingChanges) {
    Board b(200);
    b.send("#1 SETALL 1 2 3 4 5\n");
    const size_t before = b.pins.applied.size();
    EXPECT_EQ(b.send("#2 SET 0 201\n"), "#2 ERR 5 code above the heater limit\n");
    EXPECT_EQ(b.send("#3 SETALL 1 2 3 4 255\n"), "#3 ERR 5 code above the heater limit\n");
    EXPECT_EQ(b.send("#4 SWEEP 1 0 255 4\n"), "#4 ERR 5 code above the heater limit\n");
    EXPECT_EQ(b.pins.applied.size(), before);
    EXPECT_EQ(b.codes(), (std::vector<uint16_t>{1, 2, 3, 4, 5}));
    EXPECT_EQ(b.send("#5 SET 0 200\n"), "#5 OK\n");
}

TEST(BoardProtocol, ConfiguredLimitNeverExceedsTheDacRange) {
    Board b(4000);  // more than 8 bits can hold
    EXPECT_NE(b.send("ID\n").find("code_limit=255"), std::string::npos);
    EXPECT_EQ(b.send("SET 0 256\n"), "ERR 5 code above the heater limit\n");
}

TEST(BoardProtocol, SetReadAppliesEveryCodeThenReads) {
    Board b(200);
    const size_t before = b.pins.applied.size();
    EXPECT_EQ(b.send("#5 SETREAD 7 1 2 3 4 4\n"), "#5 OK 1007.25 3000.00\n");  // drop follows ring 0's new code
    EXPECT_EQ(b.pins.applied.size(), before + 1);
    EXPECT_EQ(b.codes(), (std::vector<uint16_t>{7, 1, 2, 3, 4}));
    EXPECT_EQ(b.send("#6 SETREAD 7 1 2 3 201 4\n"), "#6 ERR 5 code above the heater limit\n");
    EXPECT_EQ(b.send("#7 SETREAD 7 1 2 3 4\n"), "#7 ERR 3 wrong number of arguments\n");
    EXPECT_EQ(b.send("#8 SETREAD 7 1 2 3 4 0\n"), "#8 ERR 4 value out of range\n");
    EXPECT_EQ(b.codes(), (std::vector<uint16_t>{7, 1, 2, 3, 4}));
}

TEST(BoardProtocol, ReadAveragesTheRequestedSamples) {
    Board b;
    b.pins.dropCount = 1000;
    EXPECT_EQ(b.send("#9 READ 16\n"), "#9 OK 1000.31 3000.00\n");  // (16*1000+5)/16
    EXPECT_EQ(b.pins.sampled, 16u);
    EXPECT_EQ(b.send("#10 READ 0\n"), "#10 ERR 4 value out of range\n");
    EXPECT_EQ(b.send("#11 READ 1025\n"), "#11 ERR 4 value out of range\n");
}

TEST(BoardProtocol, SweepReturnsEveryReadingInOneReplyAndLeavesTheLastCode) {
    Board b;
    b.send("SETALL 0 7 0 0 0\n");
    const std::string reply = b.send("#4 SWEEP 0 10 13 2\n");
    EXPECT_EQ(reply, "#4 OK 4 1010.00,3000.00 1011.00,3000.00 1012.00,3000.00 1013.00,3000.00\n");
    EXPECT_EQ(b.codes(), (std::vector<uint16_t>{13, 7, 0, 0, 0}));
    const std::string down = b.send("#5 SWEEP 0 3 1 1\n");
    EXPECT_EQ(down, "#5 OK 3 1003.00,3000.00 1002.00,3000.00 1001.00,3000.00\n");
    EXPECT_EQ(b.codes()[0], 1);
}

TEST(BoardProtocol, SweepWithAStepStopsAtTheLastCodeNotBeyondTheEnd) {
    Board b;
    EXPECT_EQ(b.send("#6 SWEEP 0 10 20 1 4\n"), "#6 OK 3 1010.00,3000.00 1014.00,3000.00 1018.00,3000.00\n");
    EXPECT_EQ(b.codes()[0], 18);
    EXPECT_EQ(b.send("#7 SWEEP 0 18 9 1 3\n"), "#7 OK 4 1018.00,3000.00 1015.00,3000.00 1012.00,3000.00 1009.00,3000.00\n");
    EXPECT_EQ(b.codes()[0], 9);
    const size_t before = b.pins.applied.size();
    EXPECT_EQ(b.send("#8 SWEEP 0 0 10 1 0\n"), "#8 ERR 4 value out of range\n");
    EXPECT_EQ(b.send("#9 SWEEP 0 0 10 1 2 3\n"), "#9 ERR 3 wrong number of arguments\n");
    EXPECT_EQ(b.pins.applied.size(), before);
    EXPECT_EQ(b.codes()[0], 9);
}

TEST(BoardProtocol, MalformedInputIsAnsweredNeverActedOn) {
    Board b;
    const size_t before = b.pins.applied.size();
    const std::vector<std::pair<std::string, std::string>> cases{
        {"#1 SET 1 -5\n", "#1 ERR 1 malformed request\n"},
        {"#2 SET 1 0x10\n", "#2 ERR 1 malformed request\n"},
        {"#3 SET one two\n", "#3 ERR 1 malformed request\n"},
        {"#4 set 1 5\n", "#4 ERR 2 unknown command\n"},
        {"#5 SET 1\n", "#5 ERR 3 wrong number of arguments\n"},
        {"#6 SET 9 5\n", "#6 ERR 4 value out of range\n"},
        {"#7 SET 1 5\x01\xff\n", "#7 ERR 1 malformed request\n"},
        {"#x SET 1 5\n", "ERR 1 malformed request\n"},
        {"#8\n", "#8 ERR 1 malformed request\n"},
        {"#9 SET 1 9999999999\n", "#9 ERR 1 malformed request\n"},
        {"#10 SETALL 1 2 3\n", "#10 ERR 3 wrong number of arguments\n"},
        {"#11 " + std::string(300, 'A') + "\n", "#11 ERR 6 request too long\n"},
    };
    for (const auto& [request, reply] : cases) EXPECT_EQ(b.send(request), reply) << request;
    EXPECT_EQ(b.pins.applied.size(), before);
    EXPECT_EQ(b.codes(), std::vector<uint16_t>(5, 0));
    EXPECT_EQ(b.send("\n\n"), "") << "empty lines resynchronise silently";
    EXPECT_EQ(b.send("#12 SET 1 5\n"), "#12 OK\n") << "the board recovers after garbage";
}

TEST(BoardProtocol, WatchdogZeroesHeatersAfterHostSilenceAndSaysSoOnce) {
    Board b;
    EXPECT_EQ(b.send("#1 WDOG 100\n"), "#1 OK watchdog_ms=100\n");
    b.send("#2 SETALL 50 60 70 80 90\n");
    b.pins.clockMs += 99;
    b.protocol.tick();
    EXPECT_EQ(b.codes()[0], 50) << "not silent long enough yet";
    b.send("#3 PING\n");  // feeds it
    b.pins.clockMs += 99;
    b.protocol.tick();
    EXPECT_EQ(b.codes()[0], 50);
    b.pins.clockMs += 2;
    b.protocol.tick();
    EXPECT_EQ(b.codes(), std::vector<uint16_t>(5, 0));
    EXPECT_EQ(b.pins.applied.back(), std::vector<uint16_t>(5, 0));
    EXPECT_EQ(b.send("#4 SET 0 9\n"), "#4 ERR 7 watchdog tripped: heaters were set to 0 V\n");
    EXPECT_EQ(b.codes()[0], 0) << "the request after a trip is not acted on";
    EXPECT_EQ(b.send("#5 SET 0 9\n"), "#5 OK\n");
    EXPECT_EQ(b.send("#6 WDOG 10\n"), "#6 ERR 4 value out of range\n");
    EXPECT_EQ(b.send("#7 WDOG 0\n"), "#7 OK watchdog_ms=0\n");
    b.pins.clockMs += 100000;
    b.protocol.tick();
    EXPECT_EQ(b.codes()[0], 9) << "off means off";
}

TEST(BoardProtocol, SafeSetsEveryHeaterToZero) {
    Board b;
    b.send("SETALL 5 5 5 5 5\n");
    EXPECT_EQ(b.send("#3 SAFE\n"), "#3 OK\n");
    EXPECT_EQ(b.pins.applied.back(), std::vector<uint16_t>(5, 0));
}

TEST(BoardProtocol, RandomBytesNeverDriveAHeaterPastItsLimit) {
    Board b(100);
    std::mt19937 rng(42);
    const std::string alphabet = "#0123456789 SETALWEPDGRCHIN\n\n\r\x01\xff";
    for (int i = 0; i < 200000; ++i) b.protocol.feed(alphabet[rng() % alphabet.size()]);
    size_t accepted = 0;
    for (const auto& update : b.pins.applied)
        for (uint16_t code : update) {
            EXPECT_LE(code, 100);
            accepted += code > 0;
        }
    EXPECT_GT(b.out.text.size(), 0u);
    // every reply line is OK or ERR, optionally tagged
    size_t start = 0;
    while (start < b.out.text.size()) {
        const size_t end = b.out.text.find('\n', start);
        ASSERT_NE(end, std::string::npos);
        std::string line = b.out.text.substr(start, end - start);
        if (line[0] == '#') line = line.substr(line.find(' ') + 1);
        EXPECT_TRUE(line.rfind("OK", 0) == 0 || line.rfind("ERR ", 0) == 0) << line;
        start = end + 1;
    }
}

// ---- Triggered capture (ARM / FETCH / DISARM) ----

namespace {
std::vector<std::pair<uint16_t, uint16_t>> decodeData(const std::string& data) {
    std::vector<std::pair<uint16_t, uint16_t>> points;
    for (size_t k = 0; k + 4 <= data.size(); k += 4) {
        uint16_t d = 0, t = 0;
        EXPECT_TRUE(decodeCapturePoint(data.data() + k, &d, &t));
        points.emplace_back(d, t);
    }
    return points;
}
}  // namespace

TEST(BoardProtocolCapture, TakesOneReadingPerTriggerEdgeOnlyWhileArmed) {
    Board b;
    b.protocol.triggerEdge();  // not armed: ignored
    EXPECT_EQ(b.send("#1 ARM 3 4 1000\n"), "#1 OK points=3\n");
    EXPECT_EQ(b.send("#2 FETCH 0 256\n"), "#2 OK armed 0 0\n");
    const uint32_t before = b.pins.sampled;
    b.protocol.triggerEdge();
    b.protocol.triggerEdge();
    EXPECT_EQ(b.pins.sampled - before, 8u) << "4 conversions per edge";
    std::string reply = b.send("#3 FETCH 0 256\n");
    ASSERT_EQ(reply.rfind("#3 OK armed 2 0 ", 0), 0u) << reply;
    // drop = 1000 per sample (+ a third of a count), thru 3000: rounded means
    const auto points = decodeData(reply.substr(16, reply.size() - 17));
    ASSERT_EQ(points.size(), 2u);
    EXPECT_EQ(points[0], std::make_pair(uint16_t(1000), uint16_t(3000)));
    b.protocol.triggerEdge();
    b.protocol.triggerEdge();  // past the armed count: ignored
    reply = b.send("#4 FETCH 2 256\n");
    EXPECT_EQ(reply.rfind("#4 OK done 3 2 ", 0), 0u) << reply;
    EXPECT_EQ(reply.size(), std::string("#4 OK done 3 2 ").size() + 4 + 1);
    EXPECT_EQ(b.protocol.capturedPoints(), 3u);
}

TEST(BoardProtocolCapture, FetchesInChunksAndRefusesWhatIsNotThere) {
    Board b;
    b.send("ARM 600 1 1000\n");
    for (int k = 0; k < 600; ++k) b.protocol.triggerEdge();
    std::string reply = b.send("FETCH 0 256\n");
    EXPECT_EQ(reply.size(), std::string("OK done 600 0 ").size() + 4 * 256 + 1);
    reply = b.send("FETCH 512 256\n");
    EXPECT_EQ(reply.size(), std::string("OK done 600 512 ").size() + 4 * 88 + 1);
    EXPECT_EQ(b.send("FETCH 601 10\n"), "ERR 4 value out of range\n");
    EXPECT_EQ(b.send("FETCH 0 257\n"), "ERR 4 value out of range\n");
    EXPECT_EQ(b.send("ARM 8193 1 1000\n"), "ERR 4 value out of range\n");
    EXPECT_EQ(b.send("ARM 10 17 1000\n"), "ERR 4 value out of range\n");
    EXPECT_EQ(b.send("ARM 10 1 0\n"), "ERR 4 value out of range\n");
    EXPECT_EQ(b.send("ARM 10 1\n"), "ERR 3 wrong number of arguments\n");
}

TEST(BoardProtocolCapture, TheAdcIsBusyWhileArmedAndTheTimeoutEndsTheCapture) {
    Board b;
    b.send("ARM 10 1 500\n");
    EXPECT_EQ(b.send("READ 4\n"), "ERR 8 capture in progress\n");
    EXPECT_EQ(b.send("SWEEP 0 0 10 4\n"), "ERR 8 capture in progress\n");
    EXPECT_EQ(b.send("SETREAD 1 2 3 4 5 4\n"), "ERR 8 capture in progress\n");
    EXPECT_EQ(b.send("SET 0 5\n"), "OK\n");  // heaters may still be set
    b.protocol.triggerEdge();
    b.pins.clockMs += 500;  // no more edges: the capture times out
    b.protocol.tick();
    b.protocol.triggerEdge();
    EXPECT_EQ(b.send("FETCH 1 10\n"), "OK timeout 1 1\n");
    EXPECT_EQ(b.send("READ 1\n").rfind("OK ", 0), 0u);
    b.send("ARM 10 1 500\n");
    EXPECT_EQ(b.send("DISARM\n"), "OK stopped 0\n");
    EXPECT_EQ(b.send("READ 1\n").rfind("OK ", 0), 0u);
}

TEST(BoardProtocolCapture, TheEncodingRoundTripsEveryTwelveBitPair) {
    for (uint32_t drop : {0u, 1u, 2047u, 4095u})
        for (uint32_t thru : {0u, 63u, 64u, 4095u}) {
            char text[4];
            encodeCapturePoint(drop << 12 | thru, text);
            for (char c : text) EXPECT_TRUE(c > 32 && c < 127 && c != '#');
            uint16_t d = 0, t = 0;
            ASSERT_TRUE(decodeCapturePoint(text, &d, &t));
            EXPECT_EQ(d, drop);
            EXPECT_EQ(t, thru);
        }
    uint16_t d, t;
    EXPECT_FALSE(decodeCapturePoint("AB C", &d, &t));
}
