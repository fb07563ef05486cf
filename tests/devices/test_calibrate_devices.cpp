// `ringalign calibrate` through the emulator: the real serial path (ptys,
// paced at the links' baud rates, the board protocol, a laser's command set),
// its estimates against the emulated chip's truth.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include "../unit/calibration_test_support.hpp"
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
    const std::string command = std::string(RINGALIGN_BINARY) + " calibrate --target 1550 --json --design tworing --board " +
                                o.boardLink + " --laser " + o.laserLink + " --laser-model " + o.laserModel;
    std::FILE* pipe = ::popen(command.c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    std::string out;
    char buffer[4096];
    for (size_t n; (n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0;) out.append(buffer, n);
    const int status = ::pclose(pipe);
    ASSERT_TRUE(WIFEXITED(status));
    ASSERT_EQ(WEXITSTATUS(status), 0) << out;
    const auto json = nlohmann::json::parse(out);
    EXPECT_FALSE(json.contains("chip")) << "hardware does not know its chip";
    const nlohmann::json& c = json.at("calibration");
    for (int i = 0; i < 2; ++i) {
        EXPECT_NEAR(c["v2pi_v"][i].get<double>() / o.chip.v2piV[i], 1.0, 0.03) << "ring " << i;
        EXPECT_NEAR(c["crosstalk"][i][1 - i].get<double>(), o.chip.crosstalk(i, 1 - i), 0.01) << "ring " << i;
    }
    EXPECT_LE(json.at("reads").get<long>(), 160);
}
