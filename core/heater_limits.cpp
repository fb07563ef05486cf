#include "heater_limits.hpp"

#include <cmath>
#include <cstdio>

namespace ringalign {

std::string HeaterLimit::message() const {
    // figures with the calibration's uncertainty, or approximate (fast's estimate on the way in)
    char fraction[64], volts[64];
    if (fullFsrUncertaintyV >= 0) {
        // the fraction is (limit / v2pi)^2: its relative error twice the v2pi's
        std::snprintf(fraction, sizeof fraction, "%.0f \u00b1 %.0f %%", 100.0 * fsrFractionLeft,
                      200.0 * fsrFractionLeft * fullFsrUncertaintyV / fullFsrV);
        std::snprintf(volts, sizeof volts, "%.2f \u00b1 %.2f V", fullFsrV, fullFsrUncertaintyV);
    } else {
        std::snprintf(fraction, sizeof fraction, "about %.0f %%", 100.0 * fsrFractionLeft);
        std::snprintf(volts, sizeof volts, "about %.2f V", fullFsrV);
    }
    const char* why = "";
    if (basis == V2piBasis::AtBound)
        why = " (uncertain: the run's estimate of this heater's efficiency lay at the end of the range it searched)";
    if (basis == V2piBasis::Borrowed)
        why = " (uncertain: this heater's efficiency was not measured, the other heaters' stands in)";
    char text[400];
    std::snprintf(text, sizeof text,
                  "ring %d: its resonance lies beyond the %.2f V limit (%s); within the limit its heater reaches "
                  "%s of an FSR, a whole FSR needs %s%s",
                  ring + 1, limitV, atLimit ? "left at the limit" : "left at 0 V, just past it", fraction, volts, why);
    return text;
}

nlohmann::json HeaterLimit::toJson() const {
    return {{"ring", ring + 1},
            {"limit_v", limitV},
            {"fsr_fraction_left", fsrFractionLeft},
            {"full_fsr_v", fullFsrV},
            {"full_fsr_uncertainty_v", fullFsrUncertaintyV >= 0 ? nlohmann::json(fullFsrUncertaintyV) : nlohmann::json(nullptr)},
            {"at", atLimit ? "limit" : "zero"},
            {"v2pi_basis", v2piBasisName(basis)}};
}

std::vector<HeaterLimit> heaterLimits(const HeaterLimitInputs& in) {
    std::vector<HeaterLimit> out;
    const std::vector<double>& v2piV = in.calibration.v2piV;
    const size_t n = v2piV.size();
    if (n == 0 || in.voltagesV.size() != n || !(in.limitV >= 0) || !(in.codeStepV > 0)) return out;
    // whole codes from v up to the limit (tiny slack for rounding, as the stations clamp)
    const auto codesBelow = [&](double v) { return std::floor((in.limitV - v) / in.codeStepV + 1e-9); };
    for (size_t i = 0; i < n; ++i) {
        if (!(v2piV[i] > 0)) continue;
        // phase grows with V^2: the limit leaves (limit / v2pi)^2 of an FSR
        const double fraction = std::pow(in.limitV / v2piV[i], 2);
        if (fraction >= 1.0) continue;
        // pressed against either end of the reachable range: the resonance is in the part cut off
        // (the top two codes within the limit, or the bottom two)
        const bool atLimit = codesBelow(in.voltagesV[i]) <= 1;
        const bool atZero = in.voltagesV[i] / in.codeStepV <= 1 + 1e-9;
        if (!atLimit && !atZero) continue;
        HeaterLimit l;
        l.ring = static_cast<int>(i);
        l.limitV = in.limitV;
        l.fsrFractionLeft = fraction;
        l.fullFsrV = v2piV[i];
        l.atLimit = atLimit;
        if (i < in.calibration.v2piBasis.size()) l.basis = in.calibration.v2piBasis[i];
        if (i < in.calibration.v2piUncertaintyV.size()) l.fullFsrUncertaintyV = in.calibration.v2piUncertaintyV[i];
        out.push_back(l);
    }
    return out;
}

}  // namespace ringalign
