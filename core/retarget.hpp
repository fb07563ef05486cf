#pragma once
// Re-targeting: an aligned filter moved to another target wavelength within
// its FSR from what a session holds (its final codes and calibration). Every
// ring's phase changes by 2 pi dlambda / FSR (the design's group index gives
// the FSR); the heaters' own phases that make it are that through the inverse
// crosstalk matrix (the identity when the crosstalk is unknown), each heater's
// phase 2 pi (V / v2pi)^2. A short polish follows: per ring, three readings
// across the predicted setting fix the exact sinusoid of 1/drop along the
// ring's phase, and the ring moves to its peak.
#include <vector>

#include "alignment.hpp"
#include "calibration.hpp"
#include "filter_design.hpp"

namespace ringalign {

struct RetargetOptions {
    std::vector<double> startCodes;  // aligned at fromTargetNm
    Calibration calibration;         // v2pi (and crosstalk, if measured)
    double fromTargetNm = 0, toTargetNm = 0;
    FilterDesign design;             // its group index and ring length give the FSR
    double fullScaleV = 0;           // heater volts at the top code
    int polishPasses = 2;            // over every ring, 3 readings per ring each
    int centreRounds = 3;            // edge balances of 2 readings each, then the passband centred; 0: none
};

// The settings that predict alignment at the new target (no reading): for
// each ring the period (whole 2 pi) that keeps every heater within [0, limit codes];
// when no choice does, the one nearest the range, clamped into it (the run then
// falls short, and its limits name the rings held at an end).
std::vector<double> predictRetargetCodes(const RetargetOptions& options, double codeMax, double codeLimit);

// Predicts, applies, polishes and centres; result.codes applied on return. InputError on bad options.
AlignmentResult retarget(Objective& objective, const RetargetOptions& options);

}  // namespace ringalign
