// `ringalign calibrate` through the emulator: the real serial path (ptys,
// paced at the links' baud rates, the board protocol, a laser's command set),
// its estimates against the emulated chip's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <unistd.h>

#include "../unit/calibration_test_support.hpp"
#include "cli_run.hpp"
#include "emulator.hpp"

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
