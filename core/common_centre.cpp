#include "common_centre.hpp"

#include <cmath>

#include "error.hpp"

namespace ringalign {

namespace {

void checkShifts(const FilterResponse& response, const std::vector<double>& up, const std::vector<double>& down,
                 double limitRad) {
    const size_t n = static_cast<size_t>(response.ringCount());
    if (up.size() != n || down.size() != n) throw InputError("common centring: one probe shift per ring");
    if (!(limitRad > 0)) throw InputError("common centring: needs a positive limit");
}

// log of the design's drop with every ring at e + k shift[i]
double logDropAt(const FilterResponse& response, const std::vector<double>& shiftRad, double e, double k) {
    std::vector<double> phase(shiftRad.size());
    for (size_t i = 0; i < phase.size(); ++i) phase[i] = e + k * shiftRad[i];
    return std::log(response.dropPower(phase.data()));
}

// The root of f nearest 0 on [-limit, limit] (f continuous), by a scan
// outward and bisection; NaN when f keeps one sign.
template <class F>
double rootNearestZero(const F& f, double limit) {
    constexpr int kSteps = 40;
    const double step = limit / kSteps;
    const double atZero = f(0.0);
    if (atZero == 0) return 0;
    for (int k = 1; k <= kSteps; ++k)
        for (double sign : {1.0, -1.0}) {
            double near = sign * (k - 1) * step, far = sign * k * step;
            double fNear = k == 1 ? atZero : f(near);
            if ((fNear < 0) == (f(far) < 0)) continue;
            for (int it = 0; it < 40; ++it) {
                const double mid = 0.5 * (near + far), fMid = f(mid);
                if ((fMid < 0) == (fNear < 0))
                    near = mid, fNear = fMid;
                else
                    far = mid;
            }
            return 0.5 * (near + far);
        }
    return std::nan("");
}

}  // namespace

double commonOffsetFromBalance(const FilterResponse& response, const std::vector<double>& upShiftRad,
                               const std::vector<double>& downShiftRad, double balance, double limitRad,
                               double probeScale) {
    checkShifts(response, upShiftRad, downShiftRad, limitRad);
    if (!std::isfinite(balance) || !(probeScale > 0)) throw InputError("common centring: needs a finite balance");
    // the design's balance less the one read: falls as the filter sits further up
    auto mismatch = [&](double e) {
        return logDropAt(response, upShiftRad, e, probeScale) - logDropAt(response, downShiftRad, e, probeScale) -
               balance;
    };
    const double e = rootNearestZero(mismatch, limitRad);
    if (std::isfinite(e)) return e;
    return mismatch(0) > 0 ? limitRad : -limitRad;  // beyond what the design gives within the limit
}

CommonOffset commonOffsetFromEdges(const FilterResponse& response, const std::vector<double>& upShiftRad,
                                   const std::vector<double>& downShiftRad, double upOverCentre, double downOverCentre,
                                   double limitRad) {
    checkShifts(response, upShiftRad, downShiftRad, limitRad);
    if (!(upOverCentre > 0) || !(downOverCentre > 0) || !std::isfinite(upOverCentre) || !std::isfinite(downOverCentre))
        throw InputError("common centring: the edge readings must be positive");
    const double balance = std::log(upOverCentre / downOverCentre);
    const double fall = std::log(upOverCentre) + std::log(downOverCentre);
    // for a scale k, the offset from the balance; then the fall the design gives there,
    // less the one read, which grows more negative as the probes reach further
    CommonOffset out;
    auto fallMismatch = [&](double logK) {
        const double k = std::exp(logK);
        out = {commonOffsetFromBalance(response, upShiftRad, downShiftRad, balance, limitRad, k), k};
        return logDropAt(response, upShiftRad, out.offsetRad, k) + logDropAt(response, downShiftRad, out.offsetRad, k) -
               2 * logDropAt(response, std::vector<double>(upShiftRad.size(), 0.0), out.offsetRad, 1) - fall;
    };
    const double limitLogK = std::log(4.0);
    const double logK = rootNearestZero(fallMismatch, limitLogK);
    if (std::isfinite(logK)) {
        fallMismatch(logK);
        out.explained = std::fabs(out.offsetRad) < limitRad;
        return out;
    }
    // the probes fell more (less) than any scale in range explains: the widest (narrowest)
    fallMismatch(fallMismatch(0) > 0 ? limitLogK : -limitLogK);
    return out;
}

}  // namespace ringalign
