// The traffic hook: a HardwareStation opened with an observer reports every
// line either way on both links, exactly as sent and received.
#include <gtest/gtest.h>

#include <mutex>
#include <regex>

#include "emulator.hpp"
#include "hardware_station.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

struct Recorder {
    std::mutex mutex;
    std::vector<TrafficLine> lines;
    TrafficObserver observer() {
        return [this](const TrafficLine& line) {
            std::lock_guard<std::mutex> lock(mutex);
            lines.push_back(line);
        };
    }
    std::vector<TrafficLine> take() {
        std::lock_guard<std::mutex> lock(mutex);
        return std::exchange(lines, {});
    }
};

EmulatorOptions fastEmulator() {
    EmulatorOptions o;
    o.chip = demoDie("A");
    o.laserModel = "santec-tsl570";
    o.laser.tuneTime = milliseconds(2);
    o.laser.ldOnTime = milliseconds(5);
    return o;
}

}  // namespace

TEST(Traffic, ObserverSeesEveryBoardAndLaserLineWithItsDirection) {
    Emulator emulator(fastEmulator());
    emulator.start();
    Recorder recorder;
    HardwareStationOptions options;
    options.detector = emulator.chipSpec().detector;
    options.traffic = recorder.observer();
    const auto before = system_clock::now();
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", options);

    // Connecting: the board's identify is the first line on its link, its reply the second.
    std::vector<TrafficLine> connecting = recorder.take();
    ASSERT_GE(connecting.size(), 4u);
    std::vector<TrafficLine> boardLines;
    for (const TrafficLine& t : connecting)
        if (t.role == "board") boardLines.push_back(t);
    ASSERT_GE(boardLines.size(), 2u);
    EXPECT_EQ(boardLines[0].direction, TrafficDirection::HostToDevice);
    EXPECT_TRUE(std::regex_match(boardLines[0].line, std::regex("#[0-9]+ ID"))) << boardLines[0].line;
    EXPECT_EQ(boardLines[1].direction, TrafficDirection::DeviceToHost);
    EXPECT_NE(boardLines[1].line.find(" OK "), std::string::npos) << boardLines[1].line;
    for (const TrafficLine& t : connecting) {
        EXPECT_GE(t.time, before);
        EXPECT_LE(t.time, system_clock::now());
    }

    // One read with a new setting: one SETREAD round trip, nothing else on either link.
    station->setCodes({1, 2, 3, 4, 5});
    station->read();
    std::vector<TrafficLine> read = recorder.take();
    ASSERT_EQ(read.size(), 2u);
    EXPECT_EQ(read[0].role, "board");
    EXPECT_EQ(read[0].direction, TrafficDirection::HostToDevice);
    std::smatch request;
    ASSERT_TRUE(std::regex_match(read[0].line, request, std::regex("#([0-9]+) SETREAD 1 2 3 4 5 16"))) << read[0].line;
    EXPECT_EQ(read[1].role, "board");
    EXPECT_EQ(read[1].direction, TrafficDirection::DeviceToHost);
    EXPECT_TRUE(std::regex_match(read[1].line, std::regex("#" + request[1].str() + " OK [0-9.]+ [0-9.]+")))
        << read[1].line;
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{1, 2, 3, 4, 5}));

    // Tuning the laser: the SCPI command as sent (CR stripped) and its replies.
    station->setWavelengthNm(1550.25);
    std::vector<TrafficLine> tune = recorder.take();
    ASSERT_FALSE(tune.empty());
    EXPECT_EQ(tune[0].role, "laser");
    EXPECT_EQ(tune[0].direction, TrafficDirection::HostToDevice);
    EXPECT_EQ(tune[0].line, ":WAV 1550.2500");
    bool sawLaserReply = false;
    for (const TrafficLine& t : tune) {
        EXPECT_EQ(t.role, "laser");
        EXPECT_EQ(t.line.find_first_of("\r\n"), std::string::npos);
        if (t.direction == TrafficDirection::DeviceToHost) sawLaserReply = true;
    }
    EXPECT_TRUE(sawLaserReply);
    EXPECT_EQ(tune.back().direction, TrafficDirection::DeviceToHost);  // every query answered

    // A whole-ring sweep: the ~4 KB reply arrives whole, as one line.
    const int last = std::min(station->limitCode(), 255);
    station->sweepRing(0, 0, last);
    std::vector<TrafficLine> sweep = recorder.take();
    ASSERT_GE(sweep.size(), 2u);
    EXPECT_NE(sweep[0].line.find(" SWEEP 0 0 " + std::to_string(last)), std::string::npos) << sweep[0].line;
    EXPECT_EQ(sweep[1].direction, TrafficDirection::DeviceToHost);
    EXPECT_NE(sweep[1].line.find(" OK " + std::to_string(last + 1) + " "), std::string::npos);
    EXPECT_GT(sweep[1].line.size(), static_cast<size_t>(last + 1) * 8);
}
