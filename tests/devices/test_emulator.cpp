// The virtual station over real ptys: the board protocol served by the
// firmware's own core, the laser's command set, one chip behind both.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <thread>

#include "board_client.hpp"
#include "emulator.hpp"
#include "hardware_station.hpp"
#include "metrics.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

EmulatorOptions demoOptions(const std::string& model = "santec-tsl570") {
    EmulatorOptions o;
    o.chip = demoDie("A");
    o.laserModel = model;
    o.laser.tuneTime = milliseconds(2);
    o.laser.ldOnTime = milliseconds(5);
    return o;
}

HardwareStationOptions stationOptions(const Emulator& emulator) {
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;  // calibrated for this chip
    return s;
}

// A station on the running emulator's ports (the TSL-570), its laser at 1550 nm.
std::unique_ptr<HardwareStation> stationAt1550(const Emulator& emulator) {
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570",
                                         stationOptions(emulator));
    station->setWavelengthNm(1550.0);
    return station;
}

// One through reading's tolerance: averaged noise (16 samples) and one ADC step.
double thruToleranceV(const Emulator& emulator) {
    const SimulatedChip truth(emulator.chipSpec());
    return truth.thruNoiseSigmaV() / 4 + emulator.chipSpec().detector.adcFullScaleV / 4095;
}

}  // namespace

TEST(Emulator, BoardIdentifiesAsTheChipsHardware) {
    Emulator emulator(demoOptions());
    emulator.start();
    BoardClient board(openTransport(emulator.boardPath(), SerialSettings{}));
    const ChipSpec& chip = emulator.chipSpec();
    EXPECT_EQ(board.info().channels, chip.ringCount());
    EXPECT_EQ(board.info().dacBits, chip.dacBits);
    EXPECT_EQ(board.info().adcBits, chip.detector.adcBits);
    EXPECT_NEAR(board.info().dacFullScaleV, chip.vMax, 1e-3);
    EXPECT_EQ(board.info().codeLimit, emulator.codeLimit());
    board.setCodes({10, 20, 30, 40, 50});
    EXPECT_EQ(board.codes(), (std::vector<int>{10, 20, 30, 40, 50}));
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{10, 20, 30, 40, 50}));
}

TEST(Emulator, ReadingsFollowTheChipsPhysics) {
    Emulator emulator(demoOptions());
    emulator.start();
    auto station = stationAt1550(emulator);
    SimulatedChip truth(emulator.chipSpec());
    // at several heater settings the board's reading matches the chip's ideal reading within noise + 1 LSB
    const double lsb = emulator.chipSpec().detector.adcFullScaleV / 4095;
    const double sigma = truth.dropNoiseSigmaV() / std::sqrt(16.0);
    for (const std::vector<double>& codes : {std::vector<double>{0, 0, 0, 0, 0}, {120, 80, 200, 10, 60}}) {
        station->setCodes(codes);
        const Reading r = station->read();
        const Reading ideal = truth.idealReading(1550.0, codes);
        EXPECT_NEAR(r.drop, ideal.drop, 6 * sigma + lsb);
        EXPECT_NEAR(r.thru, ideal.thru, 6 * truth.thruNoiseSigmaV() / 4 + lsb);
    }
    // moving the laser changes what the board reads
    station->setCodes({0, 0, 0, 0, 0});
    const Reading at1550 = station->read();
    station->setWavelengthNm(1551.0);
    const Reading at1551 = station->read();
    const Reading ideal1551 = truth.idealReading(1551.0, {0, 0, 0, 0, 0});
    EXPECT_NEAR(at1551.thru, ideal1551.thru, 6 * truth.thruNoiseSigmaV() / 4 + lsb);
    EXPECT_NE(at1550.thru, at1551.thru);
}

TEST(Emulator, OnBoardSweepIsOneRoundTripAndMatchesStepwiseReads) {
    Emulator emulator(demoOptions());
    emulator.start();
    auto station = stationAt1550(emulator);
    const long before = station->board().roundTrips();
    const long readsBefore = station->readCount();
    const auto sweep = station->sweepRing(0, 0, 255);
    EXPECT_EQ(station->board().roundTrips() - before, 1);
    EXPECT_EQ(station->readCount() - readsBefore, 256);
    ASSERT_EQ(sweep.size(), 256u);
    EXPECT_EQ(station->codes()[0], 255);
    EXPECT_EQ(emulator.heaterCodes()[0], 255);
    SimulatedChip truth(emulator.chipSpec());
    const double thruSigma = thruToleranceV(emulator);
    for (int code : {0, 64, 128, 200, 255}) {
        const Reading ideal = truth.idealReading(1550.0, {double(code), 0, 0, 0, 0});
        EXPECT_NEAR(sweep[code].thru, ideal.thru, 6 * thruSigma) << "code " << code;
    }
}

TEST(Emulator, SweepWithAStepIsOneRoundTripAndRecordsTheCodesSwept) {
    Emulator emulator(demoOptions());
    emulator.start();
    auto station = stationAt1550(emulator);
    std::vector<double> recordedCodes;
    station->setReadObserver([&](const std::string&, const std::vector<double>& codes, const Reading&) {
        recordedCodes.push_back(codes[2]);
    });
    station->setCodes({10, 20, 30, 40, 50});  // travels with the sweep: applied first
    const long before = station->board().roundTrips();
    const auto sweep = station->sweepRing(2, 250, 0, 25);
    EXPECT_EQ(station->board().roundTrips() - before, 2);  // SETALL, then SWEEP
    ASSERT_EQ(sweep.size(), 11u);
    EXPECT_EQ(recordedCodes, (std::vector<double>{250, 225, 200, 175, 150, 125, 100, 75, 50, 25, 0}));
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{10, 20, 0, 40, 50}));
    SimulatedChip truth(emulator.chipSpec());
    const double thruSigma = thruToleranceV(emulator);
    for (size_t k = 0; k < sweep.size(); ++k) {
        const Reading ideal = truth.idealReading(1550.0, {10, 20, recordedCodes[k], 40, 50});
        EXPECT_NEAR(sweep[k].thru, ideal.thru, 6 * thruSigma) << "code " << recordedCodes[k];
    }
}

TEST(Emulator, HeatersNeverExceedTheVoltageLimit) {
    EmulatorOptions o = demoOptions();
    o.chip.voltageLimitV = 2.0;  // the board is configured for 2 V
    Emulator emulator(o);
    emulator.start();
    HardwareStationOptions s = stationOptions(emulator);
    s.voltageLimitV = 1.5;  // and the station for less
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "santec-tsl570", s);
    const int limit = static_cast<int>(std::floor(1.5 / emulator.chipSpec().vMax * 255));
    EXPECT_EQ(station->limitCode(), limit);
    station->setCodes({255, 1e9, -5, std::nan(""), 100});
    station->applyPending();
    for (int c : emulator.heaterCodes()) EXPECT_LE(c, limit);
    EXPECT_EQ(emulator.heaterCodes()[0], limit);
    EXPECT_LE(station->voltageLimitV(), 1.5);
    station->sweepRing(1, 0, 255);  // beyond the limit: clamped step by step
    for (int c : emulator.heaterCodes()) EXPECT_LE(c, limit);
    // the board itself refuses a code beyond its own 2 V limit (a client that does not clamp)
    station.reset();
    auto raw = openTransport(emulator.boardPath(), SerialSettings{});
    raw->write("#1 SET 0 255\n", milliseconds(200));
    EXPECT_EQ(raw->readLine('\n', milliseconds(1000)), "#1 ERR 5 code above the heater limit\n");
    for (int c : emulator.heaterCodes()) EXPECT_LE(c, emulator.codeLimit());
}

TEST(Emulator, MeasuredSpectrumMatchesTheChipsThroughResponse) {
    Emulator emulator(demoOptions("keysight-8164b"));
    emulator.start();
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), "keysight-8164b",
                                         stationOptions(emulator));
    // the chip's own computed spectrum at the same (zero) heater codes is the reference
    SimulatedChip truth(emulator.chipSpec());
    const Spectrum computed = truth.spectrum(1549, 1551, 41, {0, 0, 0, 0, 0});
    const Spectrum measured = station->measureSpectrum(1549, 1551, 41);
    ASSERT_EQ(measured.size(), 41u);
    double maxThruError = 0;
    for (size_t i = 0; i < measured.size(); ++i)
        if (computed.thruDb[i] > -10) maxThruError = std::max(maxThruError, std::abs(measured.thruDb[i] - computed.thruDb[i]));
    EXPECT_LT(maxThruError, 0.5);
}

TEST(Emulator, WatchdogSwitchesHeatersOffWhenTheHostFallsSilent) {
    Emulator emulator(demoOptions());
    emulator.start();
    BoardClient board(openTransport(emulator.boardPath(), SerialSettings{}));
    board.setCodes({100, 100, 100, 100, 100});
    board.setWatchdogMs(100);
    std::this_thread::sleep_for(milliseconds(250));
    EXPECT_EQ(emulator.heaterCodes(), std::vector<int>(5, 0));
    try {
        board.ping();
        FAIL() << "the first request after a trip must report it";
    } catch (const DeviceError& e) {
        EXPECT_NE(std::string(e.what()).find("watchdog"), std::string::npos) << e.what();
    }
    board.ping();  // and then the board works again
}

TEST(Emulator, EmulateCommandRefusesBadArgumentsWithExitTwo) {
    const std::string me = RINGALIGN_BINARY;
    // links of this process alone, so another run's files cannot stand in for them
    const std::string board = ::testing::TempDir() + "/" + std::to_string(::getpid()) + ".refused-board";
    const std::string laser = ::testing::TempDir() + "/" + std::to_string(::getpid()) + ".refused-laser";
    std::remove(board.c_str());
    std::remove(laser.c_str());
    const std::string links = " --board " + board + " --laser " + laser;
    for (const std::string args : {std::string(" emulate"), " emulate --board " + board, links + " --chip Q",
                                   links + " --laser-model hp-8168", links + " --latency-ms -1",
                                   links + " --voltage-limit 9"}) {
        const std::string command = me + (args.rfind(" emulate", 0) == 0 ? args : " emulate" + args);
        const int status = std::system((command + " >/dev/null 2>&1").c_str());
        ASSERT_TRUE(WIFEXITED(status)) << args;
        EXPECT_EQ(WEXITSTATUS(status), 2) << args;
    }
    EXPECT_NE(::access(board.c_str(), F_OK), 0) << "no link left behind";
    EXPECT_NE(::access(laser.c_str(), F_OK), 0) << "no link left behind";
}
