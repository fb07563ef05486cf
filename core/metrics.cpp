#include "metrics.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <vector>

namespace ringalign {

namespace {

struct Run {
    size_t first, last;  // samples at or above the level
};

// Interpolated wavelength where the drop crosses `level` between samples a and b.
double crossing(const Spectrum& s, size_t a, size_t b, double level) {
    const double da = s.dropDb[a], db = s.dropDb[b];
    if (da == db) return 0.5 * (s.wavelengthNm[a] + s.wavelengthNm[b]);
    const double f = (level - da) / (db - da);
    return s.wavelengthNm[a] + f * (s.wavelengthNm[b] - s.wavelengthNm[a]);
}

// Edges of the band at `level` around sample `peak`: NaN where the band runs
// off the end of the spectrum.
void bandEdges(const Spectrum& s, size_t peak, double level, double& left, double& right) {
    left = right = PassbandMetrics::none;
    size_t i = peak;
    while (i > 0 && s.dropDb[i - 1] >= level) --i;
    if (i > 0) left = crossing(s, i - 1, i, level);
    size_t j = peak;
    while (j + 1 < s.size() && s.dropDb[j + 1] >= level) ++j;
    if (j + 1 < s.size()) right = crossing(s, j, j + 1, level);
}

double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
    auto it = std::lower_bound(x.begin(), x.end(), at);
    if (it == x.begin()) return y.front();
    if (it == x.end()) return y.back();
    const size_t b = static_cast<size_t>(it - x.begin()), a = b - 1;
    const double f = (at - x[a]) / (x[b] - x[a]);
    return y[a] + f * (y[b] - y[a]);
}

std::vector<Run> runsAbove(const Spectrum& s, double level) {
    std::vector<Run> runs;
    for (size_t i = 0; i < s.size(); ++i) {
        if (s.dropDb[i] < level) continue;
        if (!runs.empty() && runs.back().last + 1 == i)
            runs.back().last = i;
        else
            runs.push_back({i, i});
    }
    // merge runs split by noise or ripple: a gap narrower than the wider run
    std::vector<Run> merged;
    for (const Run& r : runs) {
        if (!merged.empty()) {
            Run& m = merged.back();
            const double gap = s.wavelengthNm[r.first] - s.wavelengthNm[m.last];
            const double width = std::max(s.wavelengthNm[m.last] - s.wavelengthNm[m.first],
                                          s.wavelengthNm[r.last] - s.wavelengthNm[r.first]);
            if (gap <= width) {
                m.last = r.last;
                continue;
            }
        }
        merged.push_back(r);
    }
    return merged;
}

double runCentre(const Spectrum& s, const Run& r) {
    return 0.5 * (s.wavelengthNm[r.first] + s.wavelengthNm[r.last]);
}

size_t runPeak(const Spectrum& s, const Run& r) {
    size_t best = r.first;
    for (size_t i = r.first; i <= r.last; ++i)
        if (s.dropDb[i] > s.dropDb[best]) best = i;
    return best;
}

}  // namespace

PassbandMetrics measurePassband(const Spectrum& s, double referenceNm) {
    PassbandMetrics m;
    if (s.size() < 3) return m;
    const double globalPeak = *std::max_element(s.dropDb.begin(), s.dropDb.end());
    const std::vector<Run> runs = runsAbove(s, globalPeak - 3.0);
    size_t chosen = 0;
    // without a reference, the passband nearest the middle of the sweep
    if (!std::isfinite(referenceNm)) referenceNm = 0.5 * (s.wavelengthNm.front() + s.wavelengthNm.back());
    {
        double bestDistance = 1e300;
        for (size_t k = 0; k < runs.size(); ++k) {
            const double lo = s.wavelengthNm[runs[k].first], hi = s.wavelengthNm[runs[k].last];
            const double distance = referenceNm < lo ? lo - referenceNm : referenceNm > hi ? referenceNm - hi : 0.0;
            if (distance < bestDistance) {
                bestDistance = distance;
                chosen = k;
            }
        }
    }
    const size_t peak = runPeak(s, runs[chosen]);
    const double peakDb = s.dropDb[peak];
    m.insertionLossDb = peakDb;

    double left3, right3, left1, right1;
    bandEdges(s, peak, peakDb - 3.0, left3, right3);
    bandEdges(s, peak, peakDb - 1.0, left1, right1);
    m.bw3dbNm = right3 - left3;
    m.bw1dbNm = right1 - left1;
    m.centerNm = 0.5 * (left3 + right3);
    m.edge1dbLowNm = left1;
    m.edge1dbHighNm = right1;
    m.edge3dbLowNm = left3;
    m.edge3dbHighNm = right3;

    if (std::isfinite(left1) && std::isfinite(right1)) {
        // ripple: between the outermost local maxima inside the 1 dB band, so
        // that the band's own roll-off towards its edges is not counted
        size_t first = 0, last = 0;
        bool any = false;
        for (size_t i = 1; i + 1 < s.size(); ++i) {
            if (!(s.wavelengthNm[i] > left1 && s.wavelengthNm[i] < right1)) continue;
            if (s.dropDb[i] >= s.dropDb[i - 1] && s.dropDb[i] >= s.dropDb[i + 1]) {
                if (!any) first = i;
                last = i;
                any = true;
            }
        }
        double lo = peakDb;
        for (size_t i = first; any && i <= last; ++i) lo = std::min(lo, s.dropDb[i]);
        m.rippleDb = peakDb - lo;
    }
    if (std::isfinite(m.centerNm)) {
        const double thruMax = *std::max_element(s.thruDb.begin(), s.thruDb.end());
        m.thruExtinctionDb = thruMax - interpolate(s.wavelengthNm, s.thruDb, m.centerNm);
    }

    // neighbouring passbands: runs within 1 dB of this peak, well clear of it
    const double here = runCentre(s, runs[chosen]);
    const double clearance = std::isfinite(m.bw3dbNm) ? 2.0 * m.bw3dbNm : 0.0;
    double leftFsr = PassbandMetrics::none, rightFsr = PassbandMetrics::none;
    for (size_t k = 0; k < runs.size(); ++k) {
        if (k == chosen || s.dropDb[runPeak(s, runs[k])] < peakDb - 1.0) continue;
        const double d = runCentre(s, runs[k]) - here;
        if (std::fabs(d) <= clearance) continue;
        if (d < 0 && !(std::fabs(d) >= leftFsr)) leftFsr = -d;
        if (d > 0 && !(d >= rightFsr)) rightFsr = d;
    }
    if (std::isfinite(leftFsr) && std::isfinite(rightFsr))
        m.fsrNm = 0.5 * (leftFsr + rightFsr);
    else if (std::isfinite(leftFsr))
        m.fsrNm = leftFsr;
    else
        m.fsrNm = rightFsr;
    return m;
}

nlohmann::json metricsJson(const PassbandMetrics& m) {
    auto value = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
    nlohmann::json j;
    j["center_nm"] = value(m.centerNm);
    j["insertion_loss_db"] = value(m.insertionLossDb);
    j["fsr_nm"] = value(m.fsrNm);
    j["bw_1db_nm"] = value(m.bw1dbNm);
    j["bw_3db_nm"] = value(m.bw3dbNm);
    j["ripple_db"] = value(m.rippleDb);
    j["thru_extinction_db"] = value(m.thruExtinctionDb);
    return j;
}

std::string metricsToJson(const PassbandMetrics& m, int indent) { return metricsJson(m).dump(indent); }

}  // namespace ringalign
