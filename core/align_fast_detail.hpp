#pragma once
// Building blocks of the `fast` method (align_fast.cpp), exposed for unit tests.
// Everything here works on one ring at a time, the others held: along ring i's
// round-trip phase theta,
//   1/drop  = A + B cos(theta) + C sin(theta)                 (exactly)
//   through = (p0 + p1 cos + p2 sin) / (1 + q1 cos + q2 sin)  (exactly)
// because the filter's denominator and through numerator are multilinear in
// z_i = exp(-j phi_i) (filter_response.hpp).
#include <vector>

namespace ringalign::fast_detail {

// 1/drop = a + b cos(theta) + c sin(theta).
struct InverseSinusoid {
    double a = 0, b = 0, c = 0;
    bool ok = false;  // a fit was possible and the model is positive everywhere (a > |(b, c)|)

    double inverseAt(double thetaRad) const;
    double dropAt(double thetaRad) const { return 1.0 / inverseAt(thetaRad); }
    // The phase of the highest drop, in (-pi, pi].
    double bestPhaseRad() const;
    // Highest over lowest drop along this ring: how sharp the peak is.
    double contrast() const;
    // Half the width, in phase, over which the drop stays above half its
    // peak along this ring: the ring's loaded linewidth with the others where
    // they are (pi when the drop never falls to half).
    double halfWidthRad() const;
};

// Least squares in the drop itself (the detector's noise is additive on the
// drop, not on 1/drop): a noise-weighted linear start, then Gauss-Newton on
// drop - 1/(a + b cos + c sin). Needs at least three distinct phases.
InverseSinusoid fitInverseSinusoid(const std::vector<double>& thetaRad, const std::vector<double>& drop);

// through = (p0 + p1 cos + p2 sin) / (1 + q1 cos + q2 sin).
struct SinusoidRatio {
    double p0 = 0, p1 = 0, p2 = 0, q1 = 0, q2 = 0;
    double rms = 0;   // root-mean-square residual of the fit, in the reading's units
    bool ok = false;  // at least five samples, solvable, denominator positive everywhere

    double at(double thetaRad) const;
    // The phase of the lowest (wantMaximum false) or highest value, in (-pi, pi].
    double extremePhaseRad(bool wantMaximum) const;
};

// Sanathanan-Koerner iterations (linearised ratio, reweighted by the last
// denominator), then Gauss-Newton on the true residual. Needs five samples.
SinusoidRatio fitSinusoidRatio(const std::vector<double>& thetaRad, const std::vector<double>& thru);

// The same when the phase is slopeRad * drive with an unknown slope (a heater
// whose efficiency is not known): the slope that fits best within
// [minSlopeRad, maxSlopeRad], by a scan and golden-section refinement.
struct SlopedSinusoidRatio {
    double slopeRad = 0;
    SinusoidRatio ratio;
};
SlopedSinusoidRatio fitSinusoidRatioAndSlope(const std::vector<double>& drive, const std::vector<double>& thru,
                                             double minSlopeRad, double maxSlopeRad);

// The drop's sinusoid when the slope is unknown: the slope within
// [minSlopeRad, maxSlopeRad] whose fit leaves the least squared drop residual.
struct SlopedInverseSinusoid {
    double slopeRad = 0;
    InverseSinusoid fit;
};
SlopedInverseSinusoid fitInverseSinusoidAndSlope(const std::vector<double>& drive, const std::vector<double>& drop,
                                                 double minSlopeRad, double maxSlopeRad);

}  // namespace ringalign::fast_detail
