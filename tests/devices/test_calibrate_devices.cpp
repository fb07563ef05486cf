// `ringalign calibrate` through the emulator: the real serial path (ptys,
// paced at the links' baud rates, the board protocol, a laser's command set),
// its estimates against the emulated chip's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <thread>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "../unit/calibration_test_support.hpp"
#include "cli_run.hpp"
#include "emulator.hpp"
#include "hardware_station.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

TEST(CalibrateDevices, CalibrateCommandThroughTheEmulator) {
    EmulatorOptions o;
    o.chip = test::crosstalkChip(31, loadDesign("tworing"), 0.25);
    o.laserModel = "santec-tsl570";
    o.laser.tuneTime = milliseconds(1);
    o.laser.ldOnTime = milliseconds(2);
    const std::string tag = std::to_string(::getpid());
    o.boardLink = "/tmp/ringalign-calibrate-board-" + tag;
    o.laserLink = "/tmp/ringalign-calibrate-laser-" + tag;
    Emulator emulator(o);
    emulator.start();
    const test::CommandResult r = test::runRingalign("calibrate --target 1550 --json --design tworing --board " +
                                                     o.boardLink + " --laser " + o.laserLink + " --laser-model " +
                                                     o.laserModel);
    ASSERT_EQ(r.exitCode, 0) << r.err << r.out;
    const std::string& out = r.out;
    const auto json = nlohmann::json::parse(out);
    EXPECT_FALSE(json.contains("chip")) << "hardware does not know its chip";
    const nlohmann::json& c = json.at("calibration");
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(c["v2pi_v"][i].get<double>() / o.chip.v2piV[i], 1.0, 0.03) << "ring " << i;
        EXPECT_NEAR(c["crosstalk"][i][1 - i].get<double>(), o.chip.crosstalk(i, 1 - i), 0.01) << "ring " << i;
    }
    EXPECT_LE(json.at("reads").get<long>(), 160);
}

// A host-side fit longer than the board's watchdog (a slow PC, an unoptimised
// build) keeps the heaters where they are: the board is pinged meanwhile. The
// same silence outside it trips the watchdog, so the first half can fail.
TEST(CalibrateDevices, TheBoardIsKeptAliveWhileTheHostFits) {
    EmulatorOptions o;
    o.chip = test::crosstalkChip(31, loadDesign("tworing"), 0.25);
    o.laser.tuneTime = milliseconds(1);
    o.laser.ldOnTime = milliseconds(2);
    Emulator emulator(o);
    emulator.start();
    HardwareStationOptions s;
    s.watchdogMs = 0;  // the laser's connect at 9600 baud outlasts 100 ms: the short watchdog comes after
    auto station = HardwareStation::open(emulator.boardPath(), emulator.laserPath(), o.laserModel, s);
    station->board().setWatchdogMs(100);
    station->setCodes({120, 80});
    station->whileNotReading([] { std::this_thread::sleep_for(milliseconds(400)); });
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{120, 80})) << "the settings were sent first and held";
    EXPECT_NO_THROW(station->read());
    // work that fails stops the pings and says why
    EXPECT_THROW(station->whileNotReading([] { throw std::runtime_error("fit failed"); }), std::runtime_error);
    EXPECT_NO_THROW(station->read());

    std::this_thread::sleep_for(milliseconds(400));  // silent, not inside whileNotReading
    EXPECT_EQ(emulator.heaterCodes(), (std::vector<int>{0, 0}));
    EXPECT_THROW(station->read(), DeviceError);
}
