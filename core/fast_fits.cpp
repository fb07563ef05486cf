// The exact one-ring models `fast` fits (align_fast_detail.hpp,
// docs/fast-method.md#models): 1/drop as a sinusoid, the through port as a
// ratio of sinusoids, and either with an unknown heater slope.
#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "align_fast_detail.hpp"
#include "filter_response.hpp"

namespace ringalign {

namespace fast_detail {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kGoldenRatio = 0.6180339887498949;
}  // namespace

double InverseSinusoid::inverseAt(double thetaRad) const {
    return a + b * std::cos(thetaRad) + c * std::sin(thetaRad);
}

double InverseSinusoid::bestPhaseRad() const { return wrapPhase(std::atan2(c, b) + M_PI); }

double InverseSinusoid::contrast() const {
    const double r = std::hypot(b, c);
    return (a + r) / (a - r);
}

double InverseSinusoid::halfWidthRad() const {
    // a - r cos(delta) = 2 (a - r): the inverse doubles
    const double r = std::hypot(b, c);
    if (!(r > 0)) return M_PI;
    return std::acos(std::clamp(2.0 - a / r, -1.0, 1.0));
}

InverseSinusoid fitInverseSinusoid(const std::vector<double>& thetaRad, const std::vector<double>& drop) {
    InverseSinusoid fit;
    const int m = static_cast<int>(thetaRad.size());
    if (m < 3 || static_cast<int>(drop.size()) != m) return fit;
    Eigen::MatrixXd basis(m, 3);
    Eigen::VectorXd d(m);
    for (int k = 0; k < m; ++k) {
        basis(k, 0) = 1.0;
        basis(k, 1) = std::cos(thetaRad[k]);
        basis(k, 2) = std::sin(thetaRad[k]);
        d(k) = drop[k];
    }
    // Linear start: drop^2 (model - 1/drop) has the drop's own noise, so the
    // readings in the peak count and those buried in noise do not.
    const Eigen::MatrixXd weighted = d.array().square().matrix().asDiagonal() * basis;
    Eigen::Vector3d p = weighted.colPivHouseholderQr().solve(d);
    if (!p.allFinite()) return fit;

    // Gauss-Newton on drop - 1/model, halving steps that leave the model non-positive
    // at a reading or do not lower the residual.
    auto residual = [&](const Eigen::Vector3d& q, Eigen::VectorXd& r) {
        const Eigen::VectorXd model = basis * q;
        if ((model.array() <= 0).any()) return std::numeric_limits<double>::infinity();
        r = d - model.cwiseInverse();
        return r.squaredNorm();
    };
    Eigen::VectorXd r(m);
    double cost = residual(p, r);
    for (int iteration = 0; iteration < 20 && std::isfinite(cost); ++iteration) {
        const Eigen::VectorXd model = basis * p;
        const Eigen::MatrixXd jacobian = model.array().square().inverse().matrix().asDiagonal() * basis;
        // r = d - 1/model;  d(1/model)/dp = -basis/model^2, so the step solves jacobian * step = -r
        Eigen::Vector3d step = jacobian.colPivHouseholderQr().solve(-r);
        if (!step.allFinite()) break;
        bool accepted = false;
        for (int halving = 0; halving < 30; ++halving) {
            Eigen::VectorXd trialR(m);
            const Eigen::Vector3d trial = p + step;
            const double trialCost = residual(trial, trialR);
            if (trialCost <= cost) {
                const double gain = cost - trialCost;
                p = trial;
                r = trialR;
                cost = trialCost;
                accepted = gain > 1e-14 * cost;
                break;
            }
            step *= 0.5;
        }
        if (!accepted) break;
    }
    fit.a = p(0);
    fit.b = p(1);
    fit.c = p(2);
    fit.ok = std::isfinite(cost) && fit.a > std::hypot(fit.b, fit.c);
    return fit;
}

double SinusoidRatio::at(double thetaRad) const {
    const double cs = std::cos(thetaRad), sn = std::sin(thetaRad);
    return (p0 + p1 * cs + p2 * sn) / (1.0 + q1 * cs + q2 * sn);
}

double SinusoidRatio::extremePhaseRad(bool wantMaximum) const {
    // d/dtheta of N/D vanishes where N'D - N D' = 0, which is itself
    // alpha + beta cos + gamma sin = 0 (the second harmonics cancel): two roots.
    const double alpha = p2 * q1 - p1 * q2;
    const double beta = p2 - p0 * q2;
    const double gamma = p0 * q1 - p1;
    const double amplitude = std::hypot(beta, gamma);
    double best = 0, bestValue = 0;
    bool have = false;
    auto consider = [&](double theta) {
        const double v = at(theta) * (wantMaximum ? 1.0 : -1.0);
        if (!have || v > bestValue) {
            best = theta;
            bestValue = v;
            have = true;
        }
    };
    if (amplitude > 0 && std::fabs(alpha) <= amplitude) {
        const double base = std::atan2(gamma, beta);
        const double spread = std::acos(-alpha / amplitude);
        consider(base + spread);
        consider(base - spread);
    } else {
        for (int k = 0; k < 64; ++k) consider(kTwoPi * k / 64);  // flat or degenerate: any sample
    }
    return wrapPhase(best);
}

namespace {

// The linearised ratio fit, each row divided by the previous denominator.
bool solveRatio(const std::vector<double>& theta, const std::vector<double>& thru, const Eigen::VectorXd& rowWeight,
                Eigen::Matrix<double, 5, 1>& p) {
    const int m = static_cast<int>(theta.size());
    Eigen::MatrixXd a(m, 5);
    Eigen::VectorXd rhs(m);
    for (int k = 0; k < m; ++k) {
        const double cs = std::cos(theta[k]), sn = std::sin(theta[k]), w = rowWeight(k);
        a.row(k) << w, w * cs, w * sn, -w * thru[k] * cs, -w * thru[k] * sn;
        rhs(k) = w * thru[k];
    }
    p = a.colPivHouseholderQr().solve(rhs);
    return p.allFinite();
}

SinusoidRatio toRatio(const Eigen::Matrix<double, 5, 1>& p) {
    SinusoidRatio r;
    r.p0 = p(0);
    r.p1 = p(1);
    r.p2 = p(2);
    r.q1 = p(3);
    r.q2 = p(4);
    return r;
}

double ratioCost(const SinusoidRatio& r, const std::vector<double>& theta, const std::vector<double>& thru) {
    double sum = 0;
    for (size_t k = 0; k < theta.size(); ++k) {
        const double e = thru[k] - r.at(theta[k]);
        sum += e * e;
    }
    return sum;
}

SinusoidRatio fitRatio(const std::vector<double>& theta, const std::vector<double>& thru, int iterations) {
    SinusoidRatio fit;
    const int m = static_cast<int>(theta.size());
    if (m < 5 || static_cast<int>(thru.size()) != m) return fit;
    Eigen::VectorXd weight = Eigen::VectorXd::Ones(m);
    Eigen::Matrix<double, 5, 1> p;
    for (int iteration = 0; iteration < iterations; ++iteration) {
        if (!solveRatio(theta, thru, weight, p)) return fit;
        // denominator positive everywhere: |(q1, q2)| < 1
        if (std::hypot(p(3), p(4)) >= 1.0) break;
        for (int k = 0; k < m; ++k) weight(k) = 1.0 / (1.0 + p(3) * std::cos(theta[k]) + p(4) * std::sin(theta[k]));
    }
    fit = toRatio(p);
    fit.ok = p.allFinite() && std::hypot(fit.q1, fit.q2) < 1.0;
    fit.rms = std::sqrt(ratioCost(fit, theta, thru) / m);
    return fit;
}

}  // namespace

SinusoidRatio fitSinusoidRatio(const std::vector<double>& thetaRad, const std::vector<double>& thru) {
    return fitRatio(thetaRad, thru, 4);
}

namespace {

// The slope in [minSlope, maxSlope] with the least cost(slope): a scan fine
// enough that the phase at the largest drive moves < 0.1 rad per step, then
// golden section in the best step's bracket. NaN when no slope fits.
template <typename Cost>
double bestSlope(double maxDrive, double minSlope, double maxSlope, Cost cost) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!(maxDrive > 0) || !(maxSlope > minSlope) || !(minSlope > 0)) return nan;
    const int steps = std::max(2, static_cast<int>(std::ceil((maxSlope - minSlope) * maxDrive / 0.1)));
    double best = nan, bestCost = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= steps; ++k) {
        const double slope = minSlope + (maxSlope - minSlope) * k / steps;
        const double c = cost(slope);
        if (c < bestCost) {
            bestCost = c;
            best = slope;
        }
    }
    if (!std::isfinite(bestCost)) return nan;
    const double width = (maxSlope - minSlope) / steps;
    double lo = std::max(minSlope, best - width), hi = std::min(maxSlope, best + width);
    double x1 = hi - kGoldenRatio * (hi - lo), x2 = lo + kGoldenRatio * (hi - lo);
    double f1 = cost(x1), f2 = cost(x2);
    for (int iteration = 0; iteration < 40 && hi - lo > 1e-7 * best; ++iteration) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - kGoldenRatio * (hi - lo);
            f1 = cost(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + kGoldenRatio * (hi - lo);
            f2 = cost(x2);
        }
    }
    if (std::min(f1, f2) <= bestCost) best = f1 < f2 ? x1 : x2;
    return best;
}

double largestMagnitude(const std::vector<double>& values) {
    double m = 0;
    for (double v : values) m = std::max(m, std::fabs(v));
    return m;
}

}  // namespace

SlopedSinusoidRatio fitSinusoidRatioAndSlope(const std::vector<double>& drive, const std::vector<double>& thru,
                                             double minSlopeRad, double maxSlopeRad) {
    SlopedSinusoidRatio best;
    if (drive.size() < 6 || thru.size() != drive.size()) return best;
    std::vector<double> theta(drive.size());
    auto fitAt = [&](double slope, int iterations) {
        for (size_t k = 0; k < drive.size(); ++k) theta[k] = slope * drive[k];
        return fitRatio(theta, thru, iterations);
    };
    const double slope = bestSlope(largestMagnitude(drive), minSlopeRad, maxSlopeRad, [&](double k) {
        const SinusoidRatio r = fitAt(k, 3);
        return r.ok ? r.rms : std::numeric_limits<double>::infinity();
    });
    if (!std::isfinite(slope)) return best;
    best.slopeRad = slope;
    best.ratio = fitAt(slope, 6);
    return best;
}

SlopedInverseSinusoid fitInverseSinusoidAndSlope(const std::vector<double>& drive, const std::vector<double>& drop,
                                                 double minSlopeRad, double maxSlopeRad) {
    SlopedInverseSinusoid best;
    if (drive.size() < 4 || drop.size() != drive.size()) return best;
    std::vector<double> theta(drive.size());
    auto fitAt = [&](double slope) {
        for (size_t k = 0; k < drive.size(); ++k) theta[k] = slope * drive[k];
        return fitInverseSinusoid(theta, drop);
    };
    const double slope = bestSlope(largestMagnitude(drive), minSlopeRad, maxSlopeRad, [&](double k) {
        const InverseSinusoid f = fitAt(k);
        if (!f.ok) return std::numeric_limits<double>::infinity();
        double cost = 0;
        for (size_t i = 0; i < drive.size(); ++i) {
            const double e = drop[i] - f.dropAt(theta[i]);
            cost += e * e;
        }
        return cost;
    });
    if (!std::isfinite(slope)) return best;
    best.slopeRad = slope;
    best.fit = fitAt(slope);
    return best;
}

}  // namespace fast_detail

}  // namespace ringalign
