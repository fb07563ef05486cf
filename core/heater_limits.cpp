#include "heater_limits.hpp"

#include <cmath>
#include <cstdio>

namespace ringalign {

std::string HeaterLimit::message() const {
    char text[256];
    std::snprintf(text, sizeof text,
                  "ring %d: its resonance lies beyond the %.2f V limit (%s); within the limit its heater reaches "
                  "%.0f %% of an FSR, a whole FSR needs %.2f V",
                  ring + 1, limitV, atLimit ? "left at the limit" : "left at 0 V, just past it", 100.0 * fsrFractionLeft,
                  fullFsrV);
    return text;
}

nlohmann::json HeaterLimit::toJson() const {
    return {{"ring", ring + 1},
            {"limit_v", limitV},
            {"fsr_fraction_left", fsrFractionLeft},
            {"full_fsr_v", fullFsrV},
            {"at", atLimit ? "limit" : "zero"}};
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
        out.push_back(l);
    }
    return out;
}

}  // namespace ringalign
