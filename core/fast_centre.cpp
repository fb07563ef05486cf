// The passband centring of `fast` with continuous settings
// (docs/fast-method.md#centring). The drop is an even function of the
// rings' phases (the filter's polynomials have real coefficients), so along
// the common mode, every ring by the same phase c, the aligned filter reads
// the same a half-width either side. On a flat passband that balance locates
// the centre where the top itself is too flat for any local model: a
// Butterworth's drop varies only as c^(2N) there.
#include <cmath>

#include "fast_run.hpp"

namespace ringalign::fast_detail {

std::vector<double> FastRun::commonShift(double offsetRad) const {
    std::vector<double> request = codes_;
    for (int i = 0; i < rings_; ++i) request[i] = settingAtOffset(i, codes_[i], offsetRad);
    return request;
}

double FastRun::centrePassband() {
    beginStage("centre");
    const std::vector<double> centre = codes_;
    const Reading here = currentReading(true);
    const FastOptions::Centre& o = opt_.centre;
    // Log-balance of the drop a distance `width` either side of centre + c.
    double meanDrop = 0;
    auto balance = [&](double c, double width) {
        const double up = readAt(commonShift(c + width)).drop, down = readAt(commonShift(c - width)).drop;
        meanDrop = 0.5 * (up + down);
        return std::log(std::max(up, 1e-300)) - std::log(std::max(down, 1e-300));
    };
    // Probe on the band edges, where the drop is steep: start at the widest
    // ring's half-width and widen or narrow until the edges read between
    // edgeDropLow and edgeDropHigh of the centre.
    double width = *std::max_element(halfWidthRad_.begin(), halfWidthRad_.end());
    if (!(width > 0)) width = o.fallbackWidthRad;
    double g0 = 0;
    for (int k = 0; k < o.maxWidthSteps; ++k) {
        g0 = balance(0, width);
        const double ratio = meanDrop / here.drop;
        if (ratio > o.edgeDropHigh && width < M_PI / 2)
            width *= o.widthFactor;
        else if (ratio < o.edgeDropLow)
            width /= o.widthFactor;
        else
            break;
    }
    // Secant on the balance; the brighter side is where the centre lies.
    double c0 = 0, c1 = std::copysign(o.firstShiftFraction * width, g0);
    for (int k = 0; k < o.maxSecantSteps && std::isfinite(c1); ++k) {
        const double g1 = balance(c1, width);
        if (g1 == g0) break;
        const double next = c1 - g1 * (c1 - c0) / (g1 - g0);
        c0 = c1;
        g0 = g1;
        c1 = std::clamp(next, -width, width);
        if (std::fabs(c1 - c0) < opt_.cycles.convergedPhaseRad) break;
    }
    // Keep it unless it reads clearly worse (Centre::flatTopTolerance).
    std::vector<double> applied;
    const Reading r = std::isfinite(c1) ? readAt(commonShift(c1), &applied) : here;
    const bool kept = std::isfinite(c1) && r.drop >= here.drop * (1.0 - o.flatTopTolerance);
    applyWithReading(kept ? applied : centre, kept ? r : here);
    endStage();
    return kept ? c1 : 0.0;
}

}  // namespace ringalign::fast_detail
