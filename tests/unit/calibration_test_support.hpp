#pragma once
// Chips with a chosen thermal crosstalk, and heater codes that align them
// exactly (from the chip's own numbers): the calibration tests and benchmark
// start from a known-aligned filter, so what they see is the calibration's error.
#include <cmath>
#include <cstdint>
#include <vector>

#include <Eigen/Dense>

#include "chip.hpp"

namespace ringalign::test {

// A random chip of the design with nearest-neighbour crosstalk `nn` (nn^d at
// d rings apart; setNearestNeighbourCrosstalk); nn < 0: the chip's own.
inline ChipSpec crosstalkChip(std::uint64_t seed, const FilterDesign& design, double nn) {
    ChipSpec c = randomChip(seed, design);
    if (nn >= 0) setNearestNeighbourCrosstalk(c, nn);
    return c;
}

// Codes putting every ring on resonance at the wavelength, from the chip's own
// numbers; empty when no choice of periods (up to six rings) keeps every heater
// within its limit.
inline std::vector<double> trulyAlignedCodes(const ChipSpec& chip, double wavelengthNm) {
    const int n = chip.ringCount();
    const SimulatedChip sim(chip);
    const std::vector<double> zero(n, 0.0);
    const std::vector<double> phases = sim.ringPhasesRad(wavelengthNm, zero);
    Eigen::VectorXd a(n);
    for (int i = 0; i < n; ++i) a[i] = phases[i];
    const Eigen::MatrixXd inv = chip.crosstalk.inverse();
    const double top = chip.voltageLimitV;
    std::vector<double> best;
    double bestCost = 1e300;
    const int combos = static_cast<int>(std::pow(4, n));
    for (int m = 0; m < combos && n <= 6; ++m) {
        Eigen::VectorXd k(n);
        int x = m;
        for (int i = 0; i < n; ++i, x /= 4) k[i] = std::ceil(a[i] / (2 * M_PI)) - 1 + (x % 4) - 1;
        // X h = 2 pi k - a  (phases = a + X h = 2 pi k)
        const Eigen::VectorXd h = inv * (2 * M_PI * k - a);
        std::vector<double> codes(n);
        bool ok = true;
        double cost = 0;
        for (int j = 0; j < n && ok; ++j) {
            if (h[j] < 0) { ok = false; break; }
            const double v = chip.v2piV[j] * std::sqrt(h[j] / (2 * M_PI));
            if (v > top) { ok = false; break; }
            codes[j] = v / chip.vMax * chip.codeMax();
            cost += v * v;
        }
        if (ok && cost < bestCost) bestCost = cost, best = codes;
    }
    for (double& c : best) c = std::round(c);
    return best;
}

}  // namespace ringalign::test
