// Drift of the simulated chip: the profiles, their parsing, and the rings'
// thermo-optic response through the station's simulated time.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "chip.hpp"
#include "chip_station.hpp"
#include "drift.hpp"
#include "error.hpp"

using namespace ringalign;

namespace {

std::string parseError(const std::string& text) {
    try {
        parseDriftProfile(text);
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Drift, ParsesEveryForm) {
    EXPECT_TRUE(parseDriftProfile("").none());
    EXPECT_TRUE(parseDriftProfile("none").none());
    const DriftProfile ramp = parseDriftProfile("ramp:1.5");
    EXPECT_EQ(ramp.kind, DriftProfile::Kind::Ramp);
    EXPECT_DOUBLE_EQ(ramp.rateKPerS, 1.5);
    const DriftProfile sine = parseDriftProfile("sine:5:10");
    EXPECT_EQ(sine.kind, DriftProfile::Kind::Sine);
    EXPECT_DOUBLE_EQ(sine.amplitudeK, 5);
    EXPECT_DOUBLE_EQ(sine.periodS, 10);
    EXPECT_DOUBLE_EQ(parseDriftProfile("walk:0.2").walkKPerSqrtS, 0.2);
    const DriftProfile step = parseDriftProfile("step:-1");
    EXPECT_DOUBLE_EQ(step.stepK, -1);
    EXPECT_DOUBLE_EQ(step.stepAtS, 1.0);
    EXPECT_DOUBLE_EQ(parseDriftProfile("step:1:2.5").stepAtS, 2.5);
    EXPECT_EQ(parseDriftProfile(ramp.text()).rateKPerS, 1.5);
}

TEST(Drift, BadProfilesSayWhatIsWrong) {
    EXPECT_NE(parseError("ramp").find("'ramp' takes 1 number"), std::string::npos) << parseError("ramp");
    EXPECT_NE(parseError("ramp:fast").find("rate (K/s) 'fast' is not a number"), std::string::npos);
    EXPECT_NE(parseError("sine:5").find("'sine' takes 2 numbers"), std::string::npos);
    EXPECT_NE(parseError("sine:5:0").find("period must be positive"), std::string::npos);
    EXPECT_NE(parseError("walk:-1").find("zero or positive"), std::string::npos);
    EXPECT_NE(parseError("step:1:2:3").find("'step' takes 1 or 2 numbers"), std::string::npos);
    EXPECT_NE(parseError("ramp:1:").find("'ramp' takes 1 number"), std::string::npos);
    EXPECT_NE(parseError("wobble:1").find("unknown profile 'wobble'"), std::string::npos);
    EXPECT_NE(parseError("ramp:nan").find("not a number"), std::string::npos);
}

TEST(Drift, TemperatureFollowsTheProfile) {
    ChipTemperature ramp(parseDriftProfile("ramp:2"));
    EXPECT_DOUBLE_EQ(ramp.advanceTo(1.5), 3.0);
    EXPECT_DOUBLE_EQ(ramp.advanceTo(1.0), 3.0) << "time never runs back";
    ChipTemperature sine(parseDriftProfile("sine:5:10"));
    EXPECT_NEAR(sine.advanceTo(2.5), 5.0, 1e-12);
    EXPECT_NEAR(sine.advanceTo(7.5), -5.0, 1e-12);
    ChipTemperature step(parseDriftProfile("step:1:2"));
    EXPECT_EQ(step.advanceTo(1.999), 0.0);
    EXPECT_EQ(step.advanceTo(2.0), 1.0);
    DriftProfile laser;
    laser.laserDriftNmPerS = 0.01;
    ChipTemperature l(laser);
    l.advanceTo(3);
    EXPECT_NEAR(l.laserShiftNm(), 0.03, 1e-15);
    EXPECT_EQ(l.changeK(), 0.0);
}

TEST(Drift, RandomWalkSpreadsAsSqrtTimeAndIsReproducible) {
    // 400 walks of 100 steps of 0.01 s: the spread at 1 s is the strength (within sampling error)
    const DriftProfile walk = parseDriftProfile("walk:0.3");
    double sumSquares = 0;
    for (int w = 0; w < 400; ++w) {
        ChipTemperature t(walk, 1000 + w);
        for (int k = 1; k <= 100; ++k) t.advanceTo(0.01 * k);
        sumSquares += t.changeK() * t.changeK();
    }
    EXPECT_NEAR(std::sqrt(sumSquares / 400), 0.3, 0.3 * 0.12);
    ChipTemperature a(walk, 7), b(walk, 7);
    for (int k = 1; k <= 10; ++k) EXPECT_EQ(a.advanceTo(0.1 * k), b.advanceTo(0.1 * k));
}

TEST(Drift, RingsMoveWithTheirOwnThermoOpticCoefficients) {
    const ChipSpec c = demoDie("C");
    ASSERT_EQ(c.thermoOpticNmPerK.size(), 5u);
    const double mean = std::accumulate(c.thermoOpticNmPerK.begin(), c.thermoOpticNmPerK.end(), 0.0) / 5;
    double lo = 1, hi = 0;
    for (double k : c.thermoOpticNmPerK) {
        EXPECT_NEAR(k, kThermoOpticNmPerK, kThermoOpticNmPerK * kThermoOpticSpread + 1e-15);
        lo = std::min(lo, k);
        hi = std::max(hi, k);
    }
    EXPECT_GT(hi - lo, 0.002 * mean) << "a spread from ring to ring";
    EXPECT_EQ(demoDie("C").thermoOpticNmPerK, c.thermoOpticNmPerK) << "drawn reproducibly";

    // One kelvin moves every ring's phase by 2 pi shift / FSR.
    SimulatedChip chip(c);
    const std::vector<double> codes(5, 40.0);
    const std::vector<double> cold = chip.extraPhaseRad(codes);
    chip.setTemperatureChangeK(1.0);
    const std::vector<double> warm = chip.extraPhaseRad(codes);
    for (int i = 0; i < 5; ++i)
        EXPECT_NEAR(warm[i] - cold[i], 2 * M_PI * c.thermoOpticNmPerK[i] / c.design.fsrEstimateNm(), 1e-12);

    // the passband of the aligned filter moves with it: about 0.08 nm per kelvin
    ChipSpec aligned = c;
    for (double& p : aligned.phaseOffsetRad) p = -c.design.roundTripPhaseRad(1550.6);
    const std::vector<double> off(5, 0.0);
    SimulatedChip warmAligned(aligned);
    warmAligned.setTemperatureChangeK(1.0);
    const Spectrum s0 = SimulatedChip(aligned).spectrum(1550.0, 1551.2, 12001, off);
    const Spectrum s1 = warmAligned.spectrum(1550.0, 1551.2, 12001, off);
    auto argmax = [](const Spectrum& s) {
        return s.wavelengthNm[std::max_element(s.dropDb.begin(), s.dropDb.end()) - s.dropDb.begin()];
    };
    EXPECT_NEAR(argmax(s1) - argmax(s0), mean, 0.01);
    EXPECT_NEAR(argmax(s0), 1550.6, 0.05);
}

TEST(Drift, ChipFilesKeepTheirCoefficientsAndOldFilesGetReproducibleOnes) {
    ChipSpec c = randomChip(3, loadDesign("paper5"));
    const ChipSpec back = chipFromJson(chipToJson(c));
    EXPECT_EQ(back.thermoOpticNmPerK, c.thermoOpticNmPerK);
    c.thermoOpticNmPerK.clear();
    EXPECT_EQ(defaultThermoOpticNmPerK(c), defaultThermoOpticNmPerK(c));
    EXPECT_EQ(defaultThermoOpticNmPerK(c).size(), 5u);
    c.thermoOpticNmPerK = {0.08, 0.08};
    EXPECT_THROW(c.validate(), InputError);
}

TEST(Drift, StationTimeAdvancesPerReadAndWhenIdle) {
    ChipStation station(demoDie("C"), 1550.6);
    station.setReadTimeS(500e-6);
    station.setDrift(parseDriftProfile("ramp:1"));
    double observed = 0;
    station.setTimeObserver([&](double dt) { observed += dt; });
    for (int k = 0; k < 10; ++k) station.read();
    EXPECT_NEAR(station.timeS(), 0.005, 1e-12);
    station.idleS(0.01);
    EXPECT_NEAR(station.timeS(), 0.015, 1e-12);
    EXPECT_NEAR(observed, 0.015, 1e-12);
    EXPECT_NEAR(station.temperatureChangeK(), 0.015, 1e-12);
    EXPECT_NEAR(station.simulatedChip()->temperatureChangeK(), 0.015, 1e-12);
}

TEST(Drift, AWarmerChipFallsOffItsAlignment) {
    // aligned by hand: offsets cancelled at the target, heaters off
    ChipSpec c = demoDie("C");
    const double target = 1550.6;
    for (double& p : c.phaseOffsetRad) p = -c.design.roundTripPhaseRad(target);
    ChipStation station(c, target);
    EXPECT_LT(station.dropShortfallDb(), 1e-9);
    station.setDrift(parseDriftProfile("step:2:0"));
    station.read();
    EXPECT_GT(station.dropShortfallDb(), 1.0) << "2 K is 0.16 nm, about the 1 dB band";
}

TEST(Drift, LaserDriftMovesTheReadingWavelength) {
    ChipStation station(demoDie("C"), 1550.6);
    DriftProfile p;
    p.laserDriftNmPerS = 0.1;
    station.setDrift(p);
    station.setReadTimeS(0.01);
    for (int k = 0; k < 100; ++k) station.read();
    EXPECT_NEAR(station.emittedWavelengthNm(), 1550.7, 1e-9);
    EXPECT_DOUBLE_EQ(station.wavelengthNm(), 1550.6);
}
