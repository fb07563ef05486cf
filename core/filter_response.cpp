#include "filter_response.hpp"

#include <cmath>

#include "error.hpp"
#include "fast_trig.hpp"

namespace ringalign {

FilterResponse::FilterResponse(const FilterDesign& design)
    : FilterResponse(design, std::vector<double>(design.kappa.size() > 0 ? design.kappa.size() - 1 : 0,
                                                 design.roundTripAmplitude())) {}

FilterResponse::FilterResponse(const FilterDesign& design, const std::vector<double>& ringAmplitude)
    : design_(design), ringCount_(design.ringCount()), amplitude_(ringAmplitude) {
    design_.validate();
    if (static_cast<int>(amplitude_.size()) != ringCount_)
        throw InputError("ring amplitude list has " + std::to_string(amplitude_.size()) + " entries for " +
                         std::to_string(ringCount_) + " rings");
    for (double a : amplitude_)
        if (!(a > 0.0 && a <= 1.0)) throw InputError("ring round-trip amplitude must be in (0, 1]");
    t_.resize(design_.kappa.size());
    double kappaProduct = 1.0, amplitudeProduct = 1.0;
    for (size_t k = 0; k < design_.kappa.size(); ++k) {
        const double kappa = design_.kappa[k];
        t_[k] = std::sqrt(1.0 - kappa * kappa);
        kappaProduct *= kappa;
    }
    for (double a : amplitude_) amplitudeProduct *= a;
    dropNumerator_ = kappaProduct * kappaProduct * amplitudeProduct;
    dropFieldScale_ = kappaProduct * std::sqrt(amplitudeProduct);
}

namespace {
constexpr int kStackRings = 64;
}

// The inner loop of every study: built twice, and the AVX2+FMA build is picked
// at load time where the processor has it (GCC function multi-versioning).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_ADDRESS__)
#define RINGALIGN_HOT_CLONES __attribute__((target_clones("arch=x86-64-v3", "default")))
#else
#define RINGALIGN_HOT_CLONES
#endif

RINGALIGN_HOT_CLONES double FilterResponse::dropPower(const double* phasesRad) const {
    if (ringCount_ > kStackRings) return std::norm(fields(phasesRad).drop);  // rare: no stack buffers
    double c[kStackRings], s[kStackRings];
    sinCosBatch(phasesRad, s, c, ringCount_);
    std::complex<double> d0, n0;
    denominator(c, s, d0, n0);
    return dropNumerator_ / std::norm(d0);
}

FilterFields FilterResponse::fields(const double* phasesRad) const {
    std::vector<double> c(ringCount_), s(ringCount_);
    double phaseSum = 0.0;
    for (int i = 0; i < ringCount_; ++i) {
        sinCos(phasesRad[i], s[i], c[i]);
        phaseSum += phasesRad[i];
    }
    std::complex<double> d0, n0;
    denominator(c.data(), s.data(), d0, n0);
    // prod(-j kappa_l) over N+1 couplers: (-j)^(N+1)
    static const std::complex<double> minusJPowers[4] = {{1, 0}, {0, -1}, {-1, 0}, {0, 1}};
    const std::complex<double> numerator = minusJPowers[(ringCount_ + 1) % 4] * dropFieldScale_ *
                                           std::polar(1.0, -phaseSum / 2.0);
    return {numerator / d0, n0 / d0};
}

double FilterResponse::thruPower(const double* phasesRad) const { return std::norm(fields(phasesRad).thru); }

double FilterResponse::alignedDropPower() const {
    const std::vector<double> zero(ringCount_, 0.0);
    return dropPower(zero.data());
}

double FilterResponse::halfDropDetuningRad(const std::vector<double>& direction) const {
    const double peak = alignedDropPower();
    std::vector<double> phase(ringCount_, 0.0);
    double lo = 0, hi = M_PI;
    for (int k = 0; k < 50; ++k) {
        const double mid = 0.5 * (lo + hi);
        for (int i = 0; i < ringCount_; ++i) phase[i] = mid * direction[i];
        (dropPower(phase.data()) > 0.5 * peak ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

double FilterResponse::alignedHalfWidthRad(int ring) const {
    std::vector<double> direction(ringCount_, 0.0);
    direction[ring] = 1.0;
    return halfDropDetuningRad(direction);
}

double FilterResponse::alignedCommonHalfWidthRad() const {
    return halfDropDetuningRad(std::vector<double>(ringCount_, 1.0));
}

double FilterResponse::alignedDropCurvature(int i, int j) const {
    // small against every line (half-widths from about 0.01 rad), large against rounding
    const double h = 1e-4;
    auto at = [&](double di, double dj) {
        std::vector<double> phase(ringCount_, 0.0);
        phase[i] += di;
        phase[j] += dj;
        return dropPower(phase.data());
    };
    if (i == j) return (at(h, 0) - 2 * alignedDropPower() + at(-h, 0)) / (h * h);
    return (at(h, h) - at(h, -h) - at(-h, h) + at(-h, -h)) / (4 * h * h);
}

double FilterResponse::passFeatureHalfWidthRad(int ring) const {
    std::vector<double> phase(ringCount_, M_PI);
    for (int k = 0; k < ring; ++k) phase[k] = 0;
    auto thru = [&](double theta) {
        phase[ring] = theta;
        return thruPower(phase.data());
    };
    const double centre = thru(0), far = thru(M_PI), half = 0.5 * (centre + far);
    if (!(std::fabs(centre - far) > 0)) return M_PI;
    double lo = 0, hi = M_PI;
    for (int k = 0; k < 50; ++k) {
        const double mid = 0.5 * (lo + hi);
        ((thru(mid) - half) * (centre - half) > 0 ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
}

double wrapPhase(double phaseRad) {
    double w = std::remainder(phaseRad, 2.0 * M_PI);  // in [-pi, pi]
    if (w <= -M_PI) w += 2.0 * M_PI;
    return w;
}

double wrappedPhaseNorm(const std::vector<double>& phasesRad) {
    double sum = 0.0;
    for (double p : phasesRad) {
        const double w = wrapPhase(p);
        sum += w * w;
    }
    return std::sqrt(sum);
}

Eigen::MatrixXd alignedLogDropCurvature(const FilterResponse& response) {
    const int n = response.ringCount();
    const double peak = response.alignedDropPower();
    Eigen::MatrixXd h(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) h(i, j) = response.alignedDropCurvature(i, j) / peak;
    return h;
}

Eigen::MatrixXd normalisedByDiagonal(const Eigen::MatrixXd& h) {
    const Eigen::VectorXd scale = h.diagonal().cwiseAbs().cwiseSqrt();
    return scale.cwiseInverse().asDiagonal() * h * scale.cwiseInverse().asDiagonal();
}

}  // namespace ringalign
