#include "calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "align_fast_detail.hpp"
#include "filter_response.hpp"

namespace ringalign::calibration_detail {

ReadingNoise readingNoise(const std::vector<Reading>& repeats) {
    ReadingNoise noise;
    const double m = static_cast<double>(repeats.size());
    if (repeats.size() < 2) return noise;
    double sd = 0, st = 0;
    for (const Reading& r : repeats) sd += r.drop, st += r.thru;
    sd /= m, st /= m;
    for (const Reading& r : repeats) {
        noise.drop += (r.drop - sd) * (r.drop - sd);
        noise.thru += (r.thru - st) * (r.thru - st);
    }
    noise.drop = std::sqrt(noise.drop / (m - 1));
    noise.thru = std::sqrt(noise.thru / (m - 1));
    return noise;
}

namespace {

// The parameter vector: delta (N), log slope (N), crosstalk off the diagonal
// (N (N - 1), row by row), log scale of each coupler (N + 1), log loss scale,
// log drop gain, log through gain.
struct Layout {
    int n;
    int delta() const { return 0; }
    int slope() const { return n; }
    int crosstalk() const { return 2 * n; }
    int kappa() const { return 2 * n + n * (n - 1); }
    int loss() const { return kappa() + n + 1; }
    int gains() const { return loss() + 1; }
    int size() const { return gains() + 2; }
    int crosstalkIndex(int i, int j) const { return crosstalk() + i * (n - 1) + (j < i ? j : j - 1); }
};

// A fit whose chi-square per degree of freedom is within this is explained
// by the noise: at the truth it is 0.8-2 on the chips traced (the codes'
// quantisation and the fit's own residual noise), far-off fits tens to thousands.
constexpr double kExplainedChiSquarePerDof = 3.0;

class Model {
public:
    // The same model on the readings of ring `ring`'s sweeps only.
    Model restrictedTo(int ring) const {
        Model m = *this;
        m.only_ = ring;
        return m;
    }
    // The same model on the readings whose swept ring's own phase moved at most
    // windowRad from the start (by the slopes in p); every other reading kept.
    Model windowed(const Eigen::VectorXd& p, double windowRad) const {
        Model m = *this;
        m.active_.assign(in_.observations.size(), true);
        for (size_t k = 0; k < in_.observations.size(); ++k) {
            const Observation& o = in_.observations[k];
            if (o.sweptRing < 0) continue;
            const int j = o.sweptRing;
            const double moved = std::exp(p[lay_.slope() + j]) * std::fabs(o.drive[j] - in_.startDrive[j]);
            m.active_[k] = moved <= windowRad;
        }
        return m;
    }
    Model(const FitInput& in) : in_(in), lay_{in.design.ringCount()} {
        const double maxDrop = std::max_element(in.observations.begin(), in.observations.end(),
                                                [](const Observation& a, const Observation& b) {
                                                    return a.reading.drop < b.reading.drop;
                                                })->reading.drop;
        const double maxThru = std::max_element(in.observations.begin(), in.observations.end(),
                                                [](const Observation& a, const Observation& b) {
                                                    return a.reading.thru < b.reading.thru;
                                                })->reading.thru;
        // a quantised, noiseless reading still has half a step of error: never weigh by zero
        sigmaDrop_ = std::max(in.noise.drop, 1e-4 * maxDrop);
        sigmaThru_ = std::max(in.noise.thru, 1e-4 * maxThru);
    }
    const Layout& layout() const { return lay_; }
    int residualCount() const { return 2 * static_cast<int>(in_.observations.size()); }
    // A cost the readings' own noise accounts for (kExplainedChiSquarePerDof);
    // on one heater's sweeps (restrictedTo) its slope and crosstalk column are the parameters.
    bool explains(double cost) const {
        int residuals = residualCount();
        if (only_ >= 0) {
            residuals = 0;
            for (const Observation& o : in_.observations) residuals += o.sweptRing == only_ ? 2 : 0;
        }
        const int parameters = only_ >= 0 ? lay_.n : lay_.size();
        return cost <= kExplainedChiSquarePerDof * std::max(1, residuals - parameters);
    }


    // Weighted residuals; false when the parameters leave the physical range.
    bool residuals(const Eigen::VectorXd& p, Eigen::VectorXd& r) const {
        const int n = lay_.n;
        FilterDesign d = in_.design;
        for (int k = 0; k <= n; ++k) {
            d.kappa[k] = in_.design.kappa[k] * std::exp(p[lay_.kappa() + k]);
            if (!(d.kappa[k] > 1e-4 && d.kappa[k] < 0.9999)) return false;
        }
        d.lossDbPerCm = in_.design.lossDbPerCm * std::exp(p[lay_.loss()]);
        // a loss so high that a round trip passes nothing is no chip either
        const double amplitude = d.roundTripAmplitude();
        if (!std::isfinite(d.lossDbPerCm) || !(amplitude > 0.0 && amplitude <= 1.0)) return false;
        const FilterResponse response(d);
        std::vector<double> own(n), phase(n), c(n), s(n);
        const double gDrop = std::exp(p[lay_.gains()]), gThru = std::exp(p[lay_.gains() + 1]);
        r.resize(residualCount());
        for (size_t k = 0; k < in_.observations.size(); ++k) {
            const Observation& o = in_.observations[k];
            if ((only_ >= 0 && o.sweptRing != only_) || (!active_.empty() && !active_[k])) {
                r[2 * k] = r[2 * k + 1] = 0;
                continue;
            }
            for (int j = 0; j < n; ++j) own[j] = std::exp(p[lay_.slope() + j]) * (o.drive[j] - in_.startDrive[j]);
            for (int i = 0; i < n; ++i) {
                double x = p[lay_.delta() + i] + own[i];
                for (int j = 0; j < n; ++j)
                    if (j != i) x += p[lay_.crosstalkIndex(i, j)] * own[j];
                phase[i] = x;
                c[i] = std::cos(x);
                s[i] = std::sin(x);
            }
            std::complex<double> d0, n0;
            response.denominator(c.data(), s.data(), d0, n0);
            const double den = std::norm(d0);
            r[2 * k] = (o.reading.drop - gDrop * response.dropNumerator() / den) / sigmaDrop_;
            r[2 * k + 1] = (o.reading.thru - gThru * std::norm(n0) / den) / sigmaThru_;
        }
        return r.allFinite();
    }

    // Holds a step within what the heaters are specified for: slopes in the
    // range fast searches, crosstalk as heat does it. A heater warms its
    // neighbours, never cools them, never by more than its own ring, and its
    // heat spreads from it along the row: no ring warms more than the one
    // between it and the heater. Without these a wrong slope is explained by
    // a far ring's crosstalk of 0.3-0.9 or a negative one (docs/calibration.md).
    void project(Eigen::VectorXd& p) const {
        const int n = lay_.n;
        for (int j = 0; j < n; ++j)
            p[lay_.slope() + j] = std::clamp(p[lay_.slope() + j], std::log(in_.minSlopeRad), std::log(in_.maxSlopeRad));
        for (int j = 0; j < n; ++j) {
            if (j > 0) clampCrosstalk(p, j - 1, j, 1.0);
            if (j + 1 < n) clampCrosstalk(p, j + 1, j, 1.0);
            for (int i = j + 2; i < n; ++i) clampCrosstalk(p, i, j, p[lay_.crosstalkIndex(i - 1, j)]);
            for (int i = j - 2; i >= 0; --i) clampCrosstalk(p, i, j, p[lay_.crosstalkIndex(i + 1, j)]);
        }
    }

    // Columns of the parameters `free` leaves out are zero (not computed).
    bool jacobian(const Eigen::VectorXd& p, const Eigen::VectorXd& r0, Eigen::MatrixXd& J,
                  const std::vector<bool>& free) const {
        J.setZero(r0.size(), p.size());
        Eigen::VectorXd q = p, r;
        for (int k = 0; k < p.size(); ++k) {
            if (!free[k]) continue;
            const double h = 1e-6 * std::max(1.0, std::fabs(p[k]));
            q[k] = p[k] + h;
            if (!residuals(q, r)) {
                q[k] = p[k] - h;
                if (!residuals(q, r)) return false;
                J.col(k) = (r0 - r) / h;
            } else {
                J.col(k) = (r - r0) / h;
            }
            q[k] = p[k];
        }
        return true;
    }

private:
    void clampCrosstalk(Eigen::VectorXd& p, int ring, int heater, double most) const {
        double& x = p[lay_.crosstalkIndex(ring, heater)];
        x = std::clamp(x, 0.0, std::max(0.0, most));
    }

    const FitInput& in_;
    Layout lay_;
    double sigmaDrop_ = 1, sigmaThru_ = 1;
    int only_ = -1;
    std::vector<bool> active_;  // empty: every reading
};

struct LmResult {
    Eigen::VectorXd p;
    double cost = std::numeric_limits<double>::infinity();
    Eigen::MatrixXd jtj;
};

// Levenberg-Marquardt on the free parameters (mask true), the others held.
LmResult levenbergMarquardt(const Model& model, Eigen::VectorXd p, const std::vector<bool>& free, int iterations) {
    LmResult out;
    Eigen::VectorXd r;
    if (!model.residuals(p, r)) return out;
    double cost = r.squaredNorm(), lambda = 1e-3;
    Eigen::MatrixXd J;
    for (int it = 0; it < iterations; ++it) {
        if (!model.jacobian(p, r, J, free)) break;
        Eigen::MatrixXd A = J.transpose() * J;
        const Eigen::VectorXd g = J.transpose() * r;
        bool improved = false;
        for (int tries = 0; tries < 12; ++tries) {
            Eigen::MatrixXd B = A;
            for (int k = 0; k < p.size(); ++k) B(k, k) = free[k] ? A(k, k) * (1 + lambda) + 1e-12 : 1.0;
            const Eigen::VectorXd step = B.ldlt().solve(-g);
            Eigen::VectorXd q = p + step;
            model.project(q);
            Eigen::VectorXd rq;
            if (step.allFinite() && model.residuals(q, rq) && rq.squaredNorm() < cost) {
                const double gain = cost - rq.squaredNorm();
                p = q;
                r = rq;
                cost = rq.squaredNorm();
                lambda = std::max(lambda / 3, 1e-9);
                improved = true;
                if (gain < 1e-10 * cost) it = iterations;  // converged
                break;
            }
            lambda *= 4;
        }
        if (!improved) break;
    }
    out.p = p;
    out.cost = cost;
    if (model.jacobian(p, r, J, free)) out.jtj = J.transpose() * J;
    return out;
}

// Each heater's full-scale phase and the crosstalk on its neighbours from its
// own sweeps, by a grid: the model's cost on those readings alone, every other
// parameter at its start. The grid's spacing keeps the phase at the top of
// the range within a tenth of a radian.
void gridStart(const Model& model, Eigen::VectorXd& p, const FitInput& in) {
    const Layout& lay = model.layout();
    const int n = lay.n;
    const int slopes = std::max(8, static_cast<int>(std::ceil((in.maxSlopeRad - in.minSlopeRad) / 0.1)));
    const double maxCrosstalk = 0.6, crosstalkStep = 0.05;
    const int xs = static_cast<int>(std::lround(maxCrosstalk / crosstalkStep)) + 1;
    Eigen::VectorXd r;
    for (int j = 0; j < n; ++j) {
        const Model own = model.restrictedTo(j);
        Eigen::VectorXd q = p, best = p;
        double bestCost = std::numeric_limits<double>::infinity();
        const int below = j > 0 ? xs : 1, above = j + 1 < n ? xs : 1;
        for (int a = 0; a < below; ++a)
            for (int b = 0; b < above; ++b) {
                if (j > 0) q[lay.crosstalkIndex(j - 1, j)] = a * crosstalkStep;
                if (j + 1 < n) q[lay.crosstalkIndex(j + 1, j)] = b * crosstalkStep;
                for (int k = 0; k < slopes; ++k) {
                    q[lay.slope() + j] = std::log(in.minSlopeRad + (in.maxSlopeRad - in.minSlopeRad) * k / (slopes - 1));
                    if (!own.residuals(q, r)) continue;
                    const double cost = r.squaredNorm();
                    if (cost < bestCost) bestCost = cost, best = q;
                }
            }
        p = best;
    }
}

// Each heater's full-scale phase from its own sweeps: along it, the through
// is a ratio of sinusoids and 1/drop a sinusoid of the ring's phase (exactly,
// the neighbours' crosstalk aside). useDrop picks which.
std::vector<double> slopesFromSweeps(const FitInput& in, bool useDrop) {
    const int n = in.design.ringCount();
    std::vector<double> slopes(n, 0.5 * (in.minSlopeRad + in.maxSlopeRad));
    for (int j = 0; j < n; ++j) {
        std::vector<double> drive, thru, drop;
        for (const Observation& o : in.observations)
            if (o.sweptRing == j) drive.push_back(o.drive[j]), thru.push_back(o.reading.thru), drop.push_back(o.reading.drop);
        if (useDrop) {
            const fast_detail::SlopedInverseSinusoid fit =
                fast_detail::fitInverseSinusoidAndSlope(drive, drop, in.minSlopeRad, in.maxSlopeRad);
            if (fit.fit.ok) slopes[j] = fit.slopeRad;
        } else {
            const fast_detail::SlopedSinusoidRatio fit =
                fast_detail::fitSinusoidRatioAndSlope(drive, thru, in.minSlopeRad, in.maxSlopeRad);
            if (fit.ratio.ok) slopes[j] = fit.slopeRad;
        }
    }
    return slopes;
}

// From one start: first the phases, slopes, gains and nearest-neighbour
// crosstalk with the couplings as designed, then everything.
LmResult fitFrom(const Model& model, Eigen::VectorXd p) {
    const Layout& lay = model.layout();
    const int n = lay.n;
    std::vector<bool> all(lay.size(), true), first(lay.size(), false);
    for (int k = 0; k < 2 * n; ++k) first[k] = true;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            if (std::abs(i - j) == 1) first[lay.crosstalkIndex(i, j)] = true;
    first[lay.gains()] = first[lay.gains() + 1] = true;
    LmResult fit = levenbergMarquardt(model, p, first, 30);
    if (!std::isfinite(fit.cost)) fit.p = p;
    return levenbergMarquardt(model, fit.p, all, 200);
}

// From a start whose slopes are already known well (fast's, measured with
// the neighbours held, or the best other start's): everything but the slopes,
// so the couplers and crosstalk settle around them instead of trading against
// them. A fit that leaves the physical range keeps the start (cost infinite).
LmResult fitAllButSlopes(const Model& model, const Eigen::VectorXd& start) {
    const Layout& lay = model.layout();
    std::vector<bool> held(lay.size(), true);
    for (int j = 0; j < lay.n; ++j) held[lay.slope() + j] = false;
    LmResult fit = levenbergMarquardt(model, start, held, 60);
    if (!std::isfinite(fit.cost)) fit.p = start;
    return fit;
}

// From one start, the readings near the start first and then ever further
// out along each sweep, so the fit follows the chip from where the filter is
// aligned (and the start is right) instead of meeting the far readings' local minima.
LmResult fitGrowing(const Model& model, Eigen::VectorXd p) {
    for (double window : {0.5, 1.0, 2.0, 4.0}) {
        const LmResult f = fitFrom(model.windowed(p, window), p);
        if (std::isfinite(f.cost)) p = f.p;
    }
    return fitFrom(model, p);
}

// Heater j's full-scale phase is a direction the joint fit cannot search:
// the readings far along its sweep wrap in phase as the slope changes, so the
// cost has a valley every per cent or so, and a slope a few per cent off
// is held there by its crosstalk column and the couplers' widths. Tried per
// heater: slopes over +-15 % of the current one in steps of 0.5 % (a far
// reading's phase, up to ~8 rad, moves by less than a line's half-width per
// step), each with the heater's crosstalk column fitted to its own sweeps
// from where it was and from none; the start with the lowest cost on those
// sweeps stands. A heater whose sweeps the fit already explains keeps its slope.
constexpr int kSlopeSearchSteps = 30;
constexpr double kSlopeSearchStepLog = 0.005;

Eigen::VectorXd searchSlopesPerHeater(const Model& model, Eigen::VectorXd p) {
    const Layout& lay = model.layout();
    const int n = lay.n;
    Eigen::VectorXd r;
    for (int j = 0; j < n; ++j) {
        const Model own = model.restrictedTo(j);
        std::vector<bool> block(lay.size(), false);
        block[lay.slope() + j] = true;
        for (int i = 0; i < n; ++i)
            if (i != j) block[lay.crosstalkIndex(i, j)] = true;
        const double centre = p[lay.slope() + j];
        Eigen::VectorXd best = p;
        double bestCost = own.residuals(p, r) ? r.squaredNorm() : std::numeric_limits<double>::infinity();
        if (own.explains(bestCost)) continue;  // its sweeps already read as the noise allows
        for (bool columnCleared : {false, true})
            for (int k = -kSlopeSearchSteps; k <= kSlopeSearchSteps; ++k) {
                Eigen::VectorXd q = p;
                q[lay.slope() + j] = centre + kSlopeSearchStepLog * k;
                for (int i = 0; i < n && columnCleared; ++i)
                    if (i != j) q[lay.crosstalkIndex(i, j)] = 0.0;
                own.project(q);
                const LmResult f = levenbergMarquardt(own, q, block, 30);
                if (f.cost < bestCost) bestCost = f.cost, best = f.p;
            }
        p = best;
    }
    return p;
}

// From the fit of everything but the slopes: rounds of the per-heater slope
// search and a joint fit of everything, for as long as a round lowers the
// cost and the readings are not yet explained.
LmResult searchSlopesFrom(const Model& model, LmResult fit) {
    if (!std::isfinite(fit.cost)) return fit;
    const std::vector<bool> all(model.layout().size(), true);
    for (int round = 0; round < 4 && !model.explains(fit.cost); ++round) {
        const LmResult next = levenbergMarquardt(model, searchSlopesPerHeater(model, fit.p), all, 400);
        if (!(next.cost < fit.cost)) break;
        const bool settled = next.cost > 0.999 * fit.cost;
        fit = next;
        if (settled) break;
    }
    return fit;
}

}  // namespace

FitOutput fitCalibration(const FitInput& in) {
    const Model model(in);
    const Layout& lay = model.layout();
    const int n = lay.n;
    Eigen::VectorXd p = Eigen::VectorXd::Zero(lay.size());
    // gains: the highest readings against the design's aligned drop and a full through
    double maxDrop = 0, maxThru = 0;
    for (const Observation& o : in.observations) maxDrop = std::max(maxDrop, o.reading.drop), maxThru = std::max(maxThru, o.reading.thru);
    p[lay.gains()] = std::log(std::max(maxDrop, 1e-12) / FilterResponse(in.design).alignedDropPower());
    p[lay.gains() + 1] = std::log(std::max(maxThru, 1e-12));
    auto withSlopes = [&](const std::vector<double>& slopes) {
        Eigen::VectorXd q = p;
        for (int j = 0; j < n; ++j) q[lay.slope() + j] = std::log(slopes[j]);
        return q;
    };
    // several starts, the fit that explains the readings best wins
    std::vector<Eigen::VectorXd> starts;
    if (!in.slopeGuessRad.empty()) starts.push_back(withSlopes(in.slopeGuessRad));
    starts.push_back(withSlopes(slopesFromSweeps(in, false)));
    starts.push_back(withSlopes(slopesFromSweeps(in, true)));
    Eigen::VectorXd grid = withSlopes(std::vector<double>(n, 0.5 * (in.minSlopeRad + in.maxSlopeRad)));
    gridStart(model, grid, in);
    starts.push_back(grid);
    LmResult fit;
    const std::vector<bool> all(lay.size(), true);
    if (!in.slopeGuessRad.empty()) {
        const LmResult held = fitAllButSlopes(model, starts.front());
        fit = searchSlopesFrom(model, held);
        if (!model.explains(fit.cost)) {  // the joint fit from there, without the search
            const LmResult joint = levenbergMarquardt(model, held.p, all, 200);
            if (joint.cost < fit.cost) fit = joint;
        }
    }
    // the other starts only while the readings are not yet explained
    for (const Eigen::VectorXd& start : starts) {
        if (model.explains(fit.cost)) break;
        LmResult f = fitFrom(model, start);
        if (f.cost < fit.cost) fit = f;
        f = fitGrowing(model, start);
        if (f.cost < fit.cost) fit = f;
    }
    // no slopes known beforehand: the search runs from the best fit's
    if (in.slopeGuessRad.empty() && std::isfinite(fit.cost) && !model.explains(fit.cost)) {
        const LmResult searched = searchSlopesFrom(model, fitAllButSlopes(model, fit.p));
        if (searched.cost < fit.cost) fit = searched;
    }

    FitOutput out;
    out.slopeRad.resize(n);
    out.slopeRelativeSigma.assign(n, std::numeric_limits<double>::quiet_NaN());
    out.crosstalk = Eigen::MatrixXd::Identity(n, n);
    out.crosstalkSigma = Eigen::MatrixXd::Zero(n, n);
    if (!std::isfinite(fit.cost)) {
        for (int j = 0; j < n; ++j) out.slopeRad[j] = std::exp(starts.front()[lay.slope() + j]);
        return out;
    }
    const int dof = std::max(1, model.residualCount() - lay.size());
    out.reducedChiSquare = fit.cost / dof;
    out.converged = true;
    // covariance, scaled up when the residuals exceed the measured noise
    // on the columns scaled to unit diagonal, so parameters of different units
    // condition alike; directions the readings do not constrain are dropped
    const Eigen::VectorXd scale = fit.jtj.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
    const Eigen::MatrixXd normal = scale.asDiagonal() * fit.jtj * scale.asDiagonal();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(normal);
    const double largest = eig.eigenvalues().maxCoeff();
    Eigen::VectorXd inverse = eig.eigenvalues();
    for (int k = 0; k < inverse.size(); ++k) inverse[k] = inverse[k] > 1e-10 * largest ? 1.0 / inverse[k] : 0.0;
    const Eigen::MatrixXd cov = scale.asDiagonal() * eig.eigenvectors() * inverse.asDiagonal() *
                                eig.eigenvectors().transpose() * scale.asDiagonal() *
                                std::max(1.0, out.reducedChiSquare);
    for (int j = 0; j < n; ++j) {
        out.slopeRad[j] = std::exp(fit.p[lay.slope() + j]);
        out.slopeRelativeSigma[j] = std::sqrt(std::max(0.0, cov(lay.slope() + j, lay.slope() + j)));
    }
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            if (i != j) {
                const int k = lay.crosstalkIndex(i, j);
                out.crosstalk(i, j) = fit.p[k];
                out.crosstalkSigma(i, j) = std::sqrt(std::max(0.0, cov(k, k)));
            }
    return out;
}

}  // namespace ringalign::calibration_detail
