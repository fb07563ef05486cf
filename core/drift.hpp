#pragma once
// Drift of a simulated chip: its temperature against time, from a profile
// given on the command line (`--drift ramp:K_PER_S | sine:AMPLITUDE_K:PERIOD_S
// | walk:K_PER_SQRT_S | step:K[:AT_S]`), and optionally the laser's wavelength
// drifting at a constant rate. The chip turns a temperature change into ring
// phases with each ring's thermo-optic coefficient (chip.hpp).
#include <cstdint>
#include <random>
#include <string>

namespace ringalign {

struct DriftProfile {
    enum class Kind { None, Ramp, Sine, Walk, Step };
    Kind kind = Kind::None;
    double rateKPerS = 0;         // ramp
    double amplitudeK = 0;        // sine: T = A sin(2 pi t / period)
    double periodS = 0;
    double walkKPerSqrtS = 0;     // random walk: std of T grows as this times sqrt(t)
    double stepK = 0;             // step of stepK at stepAtS
    double stepAtS = 1.0;
    double laserDriftNmPerS = 0;  // the laser's wavelength, drifting linearly

    bool none() const { return kind == Kind::None && laserDriftNmPerS == 0; }
    // The profile as the command line spells it ("ramp:1", "none").
    std::string text() const;
};

// Parses the command-line form; throws InputError saying what is wrong and
// what the forms are. "" and "none" are no drift.
DriftProfile parseDriftProfile(const std::string& text);

// The chip's temperature change from the start, T(t) - T(0), kelvin. Time
// only moves forward; the random walk is drawn from the seed, one Gaussian
// increment per advance, so a run is reproducible.
class ChipTemperature {
public:
    explicit ChipTemperature(DriftProfile profile = {}, std::uint64_t seed = 1);

    // Moves time to tS (not before the current time) and returns the change.
    double advanceTo(double tS);
    double changeK() const { return changeK_; }
    double timeS() const { return timeS_; }
    // The laser's wavelength change at the current time, nm.
    double laserShiftNm() const { return profile_.laserDriftNmPerS * timeS_; }
    const DriftProfile& profile() const { return profile_; }

private:
    DriftProfile profile_;
    std::mt19937_64 rng_;
    std::normal_distribution<double> gauss_{0.0, 1.0};
    double timeS_ = 0;
    double changeK_ = 0;
    double walkK_ = 0;
};

}  // namespace ringalign
