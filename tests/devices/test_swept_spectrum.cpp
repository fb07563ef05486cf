// Swept spectra through the emulator: each laser's sweep commands against its
// emulation, the board's triggered capture clocked by the emulated laser's
// trigger output, swept against stepped on the same chip, and a sweep cut
// short by a missing trigger cable.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <string>

#include "alignment.hpp"
#include "emulator.hpp"
#include "hardware_station.hpp"
#include "metrics.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace std::chrono;

namespace {

EmulatorOptions emulatorFor(const std::string& model, bool paced) {
    EmulatorOptions o;
    o.chip = demoDie("C");
    o.laserModel = model;
    o.pacedLinks = paced;
    o.laser.tuneTime = milliseconds(1);
    o.laser.ldOnTime = milliseconds(5);
    o.laser.sweepStartDelay = milliseconds(50);
    return o;
}

std::unique_ptr<HardwareStation> connect(const Emulator& emulator, const std::string& model, SpectrumSweep sweep) {
    HardwareStationOptions s;
    s.detector = emulator.chipSpec().detector;
    s.sweep = sweep;
    s.maxSpectrumPoints = 100000;
    LaserOptions laserOptions;
    laserOptions.pollInterval = milliseconds(1);
    return HardwareStation::open(emulator.boardPath(), emulator.laserPath(), model, s, {}, laserOptions);
}

class EachModel : public ::testing::TestWithParam<std::string> {};

}  // namespace

TEST_P(EachModel, SweepCommandsRunTheEmulatedLasersSweepAndItsLog) {
    const std::string model = GetParam();
    Emulator emulator(emulatorFor(model, true));
    emulator.start();
    auto laser = makeLaser(model, openTransport(emulator.laserPath(), laserLink(model).serial));
    laser->setOutput(true);
    laser->waitUntilSettled(milliseconds(2000));
    SweepPlan plan{1549.0, 1551.0, 0.01, 20.0};
    laser->configureSweep(plan);
    laser->startSweep();
    EXPECT_TRUE(laser->sweepRunning());
    const auto sweep = emulator.laserSweep();
    ASSERT_TRUE(sweep.has_value());
    EXPECT_DOUBLE_EQ(sweep->startNm, 1549.0);
    EXPECT_NEAR(sweep->stepNm, 0.01, 1e-12);
    EXPECT_DOUBLE_EQ(sweep->speedNmPerS, 20.0);
    EXPECT_EQ(sweep->edges, 201);
    const auto deadline = steady_clock::now() + seconds(3);
    while (laser->sweepRunning()) ASSERT_LT(steady_clock::now(), deadline) << "the sweep never ended";
    EXPECT_EQ(laser->loggedPoints(), 201);
    const std::vector<double> nm = laser->loggedWavelengthsNm({0, 100, 200});
    ASSERT_EQ(nm.size(), 3u);
    EXPECT_NEAR(nm[0], 1549.0, 1e-4);
    EXPECT_NEAR(nm[1], 1550.0, 1e-4);
    EXPECT_NEAR(nm[2], 1551.0, 1e-4);
    EXPECT_TRUE(laser->errorQueue().empty());
    // a speed the model does not take is refused before anything is sent
    plan.speedNmPerS = laser->sweepSpeedRange().max * 2;
    EXPECT_THROW(laser->configureSweep(plan), InputError);
}

TEST_P(EachModel, SweptAndSteppedSpectraOfTheSameChipAgree) {
    const std::string model = GetParam();
    Emulator emulator(emulatorFor(model, false));  // unpaced: the stepped spectrum is only the reference here
    emulator.start();
    auto station = connect(emulator, model, SpectrumSweep::Swept);
    station->setWavelengthNm(1550.6);
    ASSERT_FALSE(align(*station, AlignmentOptions{}).aborted);  // a passband to measure
    // the same 5 pm grid both ways
    const Spectrum a = station->measureSpectrum(1549.1, 1552.1, 601);
    station->setSpectrumSweep(SpectrumSweep::Stepped);
    const Spectrum b = station->measureSpectrum(1549.1, 1552.1, 601);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) ASSERT_NEAR(a.wavelengthNm[k], b.wavelengthNm[k], 1e-9);
    const PassbandMetrics ma = measurePassband(a, 1550.6), mb = measurePassband(b, 1550.6);
    ASSERT_TRUE(std::isfinite(ma.centerNm) && std::isfinite(mb.centerNm));
    EXPECT_NEAR(ma.centerNm, mb.centerNm, 0.01);
    EXPECT_NEAR(ma.insertionLossDb, mb.insertionLossDb, 0.3);
}

INSTANTIATE_TEST_SUITE_P(Lasers, EachModel, ::testing::Values("santec-tsl570", "keysight-8164b", "santec-tsl550"));

TEST(SweptSpectrum, WithoutTheTriggerCableIsAClearErrorNotAHang) {
    EmulatorOptions o = emulatorFor("santec-tsl570", true);
    o.faults.triggerCableMissing = true;
    Emulator emulator(o);
    emulator.start();
    auto station = connect(emulator, "santec-tsl570", SpectrumSweep::Swept);
    const auto start = steady_clock::now();
    try {
        station->measureSpectrum(1547.0, 1553.0, 1601);
        FAIL() << "a sweep without trigger pulses returned a spectrum";
    } catch (const DeviceError& e) {
        const std::string what = e.what();
        EXPECT_NE(what.find("trigger cable"), std::string::npos) << what;
        EXPECT_NE(what.find("took 0 of 1622"), std::string::npos) << what;  // 3.7 pm steps: 6 nm on the 0.1 pm grid
    }
    // the sweep itself takes 6 nm / 37 nm/s; the error comes soon after it ends
    EXPECT_LT(duration<double>(steady_clock::now() - start).count(), 3.0);
    // and the station still works: the board was disarmed
    EXPECT_NO_THROW(station->read());
}
