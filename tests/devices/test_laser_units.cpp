// The Keysight 8164B emulation's settings with SCPI unit suffixes: every
// suffix it takes, the default units, and the errors for the rest.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>

#include "laser_emulation.hpp"

using namespace ringalign::devices;

namespace {

std::unique_ptr<LaserEmulation> keysight() {
    LaserEmulationOptions options;
    options.tuneTime = std::chrono::milliseconds(0);
    options.ldOnTime = std::chrono::milliseconds(0);
    return makeLaserEmulation("keysight-8164b", options);
}

}  // namespace

TEST(LaserUnits, KeysightWavelengthTakesMetresByDefaultAndNmPmUmSuffixes) {
    auto laser = keysight();
    const struct {
        const char* command;
        double nm;
    } cases[] = {
        {":sour0:wav 1.5601E-6", 1560.1}, {":sour0:wav 1.5602E-6M", 1560.2}, {":sour0:wav 1560.3NM", 1560.3},
        {":sour0:wav 1560.4 nm", 1560.4}, {":sour0:wav 1560500PM", 1560.5}, {":sour0:wav 1.5606UM", 1560.6},
    };
    for (const auto& c : cases) {
        EXPECT_FALSE(laser->handle(c.command).has_value()) << c.command;
        EXPECT_NEAR(laser->wavelengthSettingNm(), c.nm, 1e-6) << c.command;
    }
    EXPECT_EQ(laser->handle(":system:error?").value(), "+0,\"No error\"");
}

TEST(LaserUnits, KeysightPowerTakesTheSetUnitByDefaultAndDbmWMwUwNwSuffixes) {
    auto laser = keysight();
    laser->handle(":sour0:pow 3");  // dBm at power-up
    EXPECT_EQ(laser->handle(":sour0:pow?").value(), "+3.00000000E+000");
    laser->handle(":sour0:pow:unit W");
    EXPECT_EQ(laser->handle(":sour0:pow?").value(), "+1.99526231E-003");
    const struct {
        const char* command;
        const char* watts;
    } cases[] = {
        {":sour0:pow 0.002", "+2.00000000E-003"},     {":sour0:pow 0dBm", "+1.00000000E-003"},
        {":sour0:pow 0.003W", "+3.00000000E-003"},    {":sour0:pow 4MW", "+4.00000000E-003"},
        {":sour0:pow 5000 uw", "+5.00000000E-003"}, {":sour0:pow 6000000NW", "+6.00000000E-003"},
    };
    for (const auto& c : cases) {
        EXPECT_FALSE(laser->handle(c.command).has_value()) << c.command;
        EXPECT_EQ(laser->handle(":sour0:pow?").value(), c.watts) << c.command;
    }
    EXPECT_EQ(laser->handle(":system:error?").value(), "+0,\"No error\"");
}

TEST(LaserUnits, KeysightRefusesOtherSuffixesNonNumbersAndParameterCounts) {
    auto laser = keysight();
    laser->handle(":sour0:wav 1560KM");
    laser->handle(":sour0:wav NM");
    laser->handle(":sour0:wav");
    laser->handle(":sour0:pow 1DB");
    laser->handle(":sour0:pow 2MA");  // mega-amps, not milliwatts
    laser->handle(":sour0:pow banana");
    laser->handle(":sour0:pow 1,2");
    laser->handle(":sour0:pow 30DBM");  // 1 W
    EXPECT_EQ(laser->wavelengthSettingNm(), 1550.0);
    EXPECT_EQ(laser->handle(":sour0:pow?").value(), "+0.00000000E+000");  // still 1 mW = 0 dBm
    for (const char* error : {"-131,\"Invalid suffix\"", "-148,\"Character data not allowed\"",
                              "-109,\"Missing parameter\"", "-131,\"Invalid suffix\"", "-131,\"Invalid suffix\"",
                              "-148,\"Character data not allowed\"", "-108,\"Parameter not allowed\"",
                              "-222,\"Data out of range\"", "+0,\"No error\""})
        EXPECT_EQ(laser->handle(":system:error?").value(), error);
}
