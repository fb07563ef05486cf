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
    const size_t n = in.fullScalePhaseRad.size();
    if (n == 0 || in.codes.size() != n || !(in.fullScaleV > 0) || !(in.codeMax > 0) || !(in.limitV >= 0)) return out;
    const double limitV = std::min(in.limitV, in.fullScaleV);
    // the highest code within the limit, as the stations clamp
    const double limitCode = std::floor(limitV / in.fullScaleV * in.codeMax + 1e-9);
    for (size_t i = 0; i < n; ++i) {
        const double fullScale = in.fullScalePhaseRad[i];
        if (!(fullScale > 0)) continue;
        // phase grows with V^2: the limit leaves (limit / full scale)^2 of the full-scale phase
        const double fraction = fullScale * std::pow(limitV / in.fullScaleV, 2) / (2.0 * M_PI);
        if (fraction >= 1.0) continue;
        // pressed against either end of the reachable range: the resonance is in the part cut off
        const bool atLimit = in.codes[i] >= limitCode - 1;
        const bool atZero = in.codes[i] <= 1;
        if (!atLimit && !atZero) continue;
        HeaterLimit l;
        l.ring = static_cast<int>(i);
        l.limitV = limitV;
        l.fsrFractionLeft = fraction;
        l.fullFsrV = in.fullScaleV * std::sqrt(2.0 * M_PI / fullScale);
        l.atLimit = atLimit;
        out.push_back(l);
    }
    return out;
}

}  // namespace ringalign
