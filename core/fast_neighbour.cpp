// The through pass's ring before the swept one (docs/fast-method.md#through-pass):
// its compensation for the swept heater's crosstalk, that crosstalk measured
// before the ring's coarse sweep (the ring before's through feature located
// between codes by the exact fit), and sweeps interpolated between its codes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "align_fast_detail.hpp"
#include "fast_run.hpp"

namespace ringalign::fast_detail {

// Along one ring the through is exactly a ratio of sinusoids in its phase
// (docs/fast-method.md#models), so a sweep across the feature locates it to a
// fraction of the sweep's step. The slope only scales the axis: a borrowed
// one still finds the extremum of the fitted shape.
double throughFeatureDrive(const std::vector<double>& drive, const std::vector<double>& thru, double slopeRad,
                           double sign, double* halfWidthRad) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const int n = static_cast<int>(drive.size());
    if (n < 6 || static_cast<int>(thru.size()) != n || !(slopeRad > 0)) return nan;
    std::vector<double> theta(n);
    for (int k = 0; k < n; ++k) theta[k] = slopeRad * drive[k];
    const SinusoidRatio fit = fitSinusoidRatio(theta, thru);
    if (!fit.ok) return nan;
    // a fit that does not follow the readings to well within the feature's depth located nothing
    const auto [low, high] = std::minmax_element(thru.begin(), thru.end());
    if (!(fit.rms < 0.1 * (*high - *low))) return nan;
    double phase = fit.extremePhaseRad(sign < 0);
    const double middle = 0.5 * (theta.front() + theta.back());
    phase += kTwoPi * std::round((middle - phase) / kTwoPi);
    // inside the sweep, with a reading beyond it on each side
    if (!(phase > theta[1] && phase < theta[n - 2])) return nan;
    if (halfWidthRad) {  // where the fit comes halfway back to its level half a period away
        const double extreme = fit.at(phase), far = fit.at(phase + M_PI);
        double in = 0, out = M_PI;
        for (int k = 0; k < 40; ++k) {
            const double mid = 0.5 * (in + out);
            const double v = fit.at(phase + mid);
            ((v - extreme) * (far - extreme) < 0.5 * (far - extreme) * (far - extreme) ? in : out) = mid;
        }
        *halfWidthRad = 0.5 * (in + out);
    }
    return phase / slopeRad;
}

double FastRun::featureDriveByFit(int ring, const Samples& samples, double* halfWidthRad) const {
    return throughFeatureDrive(samples.drive, thruOf(samples), slopeRad_[ring] > 0 ? slopeRad_[ring] : fallbackSlope(),
                               throughSign_[ring], halfWidthRad);
}

// The crosstalk of ring `ring`'s heater onto the ring before, from that
// ring's feature (at `reference` with `ring` at home, `halfWidthRad` wide)
// fitted with `ring` at two drives a period apart about home; `pair` the estimate so
// far, which places the sweeps. NaN when a feature is not found.
double FastRun::crosstalkOverPeriod(int ring, double reference, double halfWidthRad, double pair) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const int before = ring - 1;
    const double beforeSlope = slopeRad_[before] > 0 ? slopeRad_[before] : fallbackSlope();
    const double home = drive(codes_[ring]), top = drive(topSetting(ring));
    // A period of this ring: its own slope or one measured on another ring.
    // With none measured the specified range's middle can be half the
    // heater's period off; the range's ends are then nearer a period apart
    // (a heater's range holds a little more than one).
    std::vector<double> measuredSlopes;
    for (int k = 0; k < rings_; ++k)
        if (slopeRad_[k] > 0 && slopeBasis_[k] == V2piBasis::Measured) measuredSlopes.push_back(slopeRad_[k]);
    const double slope = slopeBasis_[ring] == V2piBasis::Measured && slopeRad_[ring] > 0 ? slopeRad_[ring]
                         : measuredSlopes.empty()                                       ? kTwoPi / top
                                                                                        : upperMedian(measuredSlopes);
    const double period = kTwoPi / slope;
    if (!(period <= top)) return nan;
    const double low = std::clamp(home - 0.5 * period, 0.0, top - period);
    const std::vector<double> held = codes_;
    const int topBefore = static_cast<int>(topSetting(before));
    const double fineHalfSpan = drive(topBefore) / std::max(1, opt_.through.coarseSamples - 1);
    const double fineSpacing = 2.0 * fineHalfSpan / std::max(1, opt_.through.fineSamples - 1);  // the fine sweep's
    // the fit needs the feature and its flanks: two half-widths either side, three readings at least
    const double halfSpan = std::clamp(2.0 * halfWidthRad / beforeSlope, 3.0 * fineSpacing, fineHalfSpan);
    // the ring before's feature with `ring` at drive s (applied: the drive its code gives)
    auto featureWith = [&](double s, double& applied) {
        codes_ = held;
        codes_[ring] = settingForDrive(s);
        applied = drive(codes_[ring]);
        // where the estimate puts it, the window wide enough for an estimate
        // off by half itself; failing that, for any crosstalk up to four times it
        const double shift = applied - home;
        for (const auto& [lowest, highest] : {std::pair{0.5 * pair, 1.5 * pair}, std::pair{0.0, 4.0 * pair}}) {
            const double a = reference - lowest * shift, b = reference - highest * shift;
            const double from = std::max(0.0, std::min(a, b) - halfSpan);
            const double to = std::min(drive(topBefore), std::max(a, b) + halfSpan);
            const int count = 1 + static_cast<int>(std::ceil((to - from) / fineSpacing));
            const double found = featureDriveByFit(before, sweepDrive(before, from, to, count, topBefore));
            if (!std::isnan(found)) return found;
        }
        return nan;
    };
    double lowApplied = 0, highApplied = 0;
    const double lowFeature = featureWith(low, lowApplied);
    const double highFeature = std::isnan(lowFeature) ? nan : featureWith(low + period, highApplied);
    codes_ = held;
    haveCurrent_ = false;
    if (std::isnan(highFeature) || !(highApplied - lowApplied > 0.5 * period)) return nan;
    const double x = (lowFeature - highFeature) / (highApplied - lowApplied);
    return x >= 0 && x < 1 ? x : nan;
}

// Ring `ring`'s heater shifts the ring before it two ways: its heat (the
// crosstalk, linear in drive) and its coupling, which pulls that ring's
// feature by an amount set by how far `ring` is from its own resonance. One
// period of `ring` apart that detuning is the same, so the pull cancels and
// the feature's shift between the two drives is the crosstalk alone. The
// ring before is swept across its feature at both (its own neighbour
// compensated as in its step); its fitted feature, not its vertex on the
// code grid, gives the shift, so the crosstalk comes to a small fraction of
// a code over a period. Called as `ring`'s step begins, before passStart_
// is `ring`'s; sets crosstalkEstimate_ for `ring`'s sweeps and returns where
// the ring before is tuned with `ring` at home, between codes (NaN: its
// rounded setting stands).
double FastRun::measureBeforeCrosstalk(int ring) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const int before = ring - 1;
    // pairs not measured: the median of those measured, else the guess
    double pair = crosstalkEstimate(ring, before);
    // the ring before's sweeps below compensate its own neighbour with its pair's estimate
    const double beforePair = crosstalkEstimate_;
    auto done = [&](double tuned) {
        crosstalkEstimate_ = pair;
        return tuned;
    };
    if (!opt_.through.measureNeighbourCrosstalk || !integer_ || !power_ || ring < 1 || lastFineRing_ != before)
        return done(nan);
    // the ring before's fine sweep was read at the settings applied now
    double halfWidthRad = 0;
    const double reference = featureDriveByFit(before, lastFine_, &halfWidthRad);
    if (std::isnan(reference) || !std::isnan(measuredCrosstalk_[ring])) return done(reference);
    // Taken as known to within half itself, the estimate leaves the ring
    // before at most this far off during the sweep: when that is within half
    // its feature's half-width, the estimate does.
    const double beforeSlope = slopeRad_[before] > 0 ? slopeRad_[before] : fallbackSlope();
    const double home = drive(codes_[ring]), top = drive(topSetting(ring));
    const double driftRad = 0.5 * pair * beforeSlope * std::max(home, top - home);
    if (!(driftRad > 0.5 * halfWidthRad)) return done(reference);
    crosstalkEstimate_ = beforePair;  // the ring before's sweeps compensate its own neighbour
    const double x = crosstalkOverPeriod(ring, reference, halfWidthRad, pair);
    if (std::isnan(x)) return done(reference);
    measuredCrosstalk_[ring] = pair = x;
    result_.neighbourCrosstalk.assign(measuredCrosstalk_.begin(), measuredCrosstalk_.end());
    return done(reference);
}

// Ring `ring`'s heater warms the ring before it (thermal crosstalk), which the
// pass has put on its feature: every setting of a sweep takes that ring's
// heater back by the estimated crosstalk times the same drive (heaters alike),
// so the chain before the swept ring stays tuned.
double FastRun::compensatedNeighbour(double setting) const {
    const double c = codeForDrive(compensatedNeighbourDrive(setting));
    return integer_ ? std::round(c) : c;
}

double FastRun::compensatedNeighbourDrive(double setting) const {
    const double shift = crosstalkEstimate_ * (drive(setting) - passStart_.ringDrive);
    return std::clamp(passStart_.neighbourDrive - shift, 0.0, passStart_.neighbourTopDrive);
}

// The largest through change one code of the ring before makes (around its
// compensated code, three readings), with ring `ring` at `ringCode`.
double FastRun::neighbourCodeStep(int ring, double ringCode) {
    const int before = ring - 1;
    const int topBefore = static_cast<int>(topSetting(before));
    if (topBefore < 2) return 0;
    const std::vector<double> held = codes_;
    const int centre = static_cast<int>(compensatedNeighbour(ringCode));
    const int low = std::clamp(centre - 1, 0, topBefore - 2);
    codes_[ring] = ringCode;
    const Samples s = sweepLine(before, low, low + 2, 1);
    codes_ = held;
    haveCurrent_ = false;
    double step = 0;
    for (size_t k = 1; k < s.reading.size(); ++k) step = std::max(step, std::fabs(s.reading[k].thru - s.reading[k - 1].thru));
    return step;
}

// A segment of ring `ring` read with the ring before at each whole code its
// compensation passes between (two or three): each swept setting's reading
// is interpolated linearly between the codes either side of its own
// compensation. A code's step of the ring before moves a narrow chain's
// through more than the swept ring's own feature; interpolated, the sweep
// has no steps. (The ring before's through optimum along the sweep does not
// measure the crosstalk: the swept ring's detuning pulls it.)
FastRun::Samples FastRun::interpolatedSegment(int ring, int code, int end, int step) {
    const int before = ring - 1;
    const double topBefore = topSetting(before);
    const std::vector<double> held = codes_;
    const double from = codeForDrive(compensatedNeighbourDrive(code)), to = codeForDrive(compensatedNeighbourDrive(end));
    const int low = static_cast<int>(std::clamp(std::floor(std::min(from, to)), 0.0, topBefore));
    const int high = static_cast<int>(std::clamp(std::ceil(std::max(from, to)), 0.0, topBefore));
    std::vector<Samples> lines;
    for (int c = low; c <= high; ++c) {
        codes_ = held;
        codes_[before] = c;
        lines.push_back(sweepLine(ring, code, end, step));
    }
    codes_ = held;
    const int m = static_cast<int>(lines.size());
    Samples out;
    for (size_t i = 0; i < lines[0].code.size(); ++i) {
        const double target = std::clamp(codeForDrive(compensatedNeighbourDrive(lines[0].code[i])),
                                         static_cast<double>(low), static_cast<double>(high));
        const int k = std::clamp(static_cast<int>(std::floor(target)) - low, 0, std::max(0, m - 2));
        Reading r = lines[k].reading[i];
        if (m >= 2) {
            const double w = std::clamp(target - (low + k), 0.0, 1.0);
            const Reading& a = lines[k].reading[i];
            const Reading& b = lines[k + 1].reading[i];
            r.thru = (1 - w) * a.thru + w * b.thru;
            r.drop = (1 - w) * a.drop + w * b.drop;
        }
        out.add(lines[0].code[i], lines[0].drive[i], r);
    }
    return out;
}

}  // namespace ringalign::fast_detail
