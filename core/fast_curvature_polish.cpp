// The curvature polish of `fast` (docs/fast-method.md#polish): on hardware
// with the design known, the grid's best point near the aligned filter is
// often several rings a code or two away at once, where no single-code step
// leads. The drop's slope and curvature along each ring (a code either way)
// and the design's curvature for how the rings pull on each other say where
// the continuous peak lies; the grid points nearest it, in the curvature's
// own metric, are read in turn.
#include <algorithm>
#include <cmath>
#include <functional>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>

#include "fast_run.hpp"

namespace ringalign::fast_detail {

std::vector<std::vector<double>> nearestGridPoints(const Eigen::MatrixXd& metric, const Eigen::VectorXd& centre,
                                                   int count) {
    const int n = static_cast<int>(centre.size());
    if (n == 0 || count <= 0 || !centre.allFinite() || !metric.allFinite()) return {};
    const Eigen::LLT<Eigen::MatrixXd> llt(metric);
    if (llt.info() != Eigen::Success) return {};
    const Eigen::MatrixXd r = llt.matrixU();  // metric = r^T r
    struct Found {
        double cost;
        std::vector<double> point;
    };
    std::vector<Found> found;  // the best so far, nearest first, at most `count`
    std::vector<double> point(n);
    auto bound = [&] { return static_cast<int>(found.size()) < count ? INFINITY : found.back().cost; };
    // Depth first from the last coordinate: with the later ones chosen, the
    // cost is a parabola in this one about `c`; integers outward from it
    // until the parabola alone exceeds the count-th best cost found.
    std::function<void(int, double)> search = [&](int i, double cost) {
        if (i < 0) {
            const auto at = std::upper_bound(found.begin(), found.end(), cost,
                                             [](double v, const Found& f) { return v < f.cost; });
            found.insert(at, {cost, point});
            if (static_cast<int>(found.size()) > count) found.pop_back();
            return;
        }
        double shift = 0;
        for (int j = i + 1; j < n; ++j) shift += r(i, j) * (point[j] - centre[j]);
        const double c = centre[i] - shift / r(i, i);
        for (const double direction : {1.0, -1.0}) {
            for (double v = direction > 0 ? std::ceil(c) : std::ceil(c) - 1;; v += direction) {
                const double d = r(i, i) * (v - c);
                if (cost + d * d >= bound()) break;
                point[i] = v;
                search(i - 1, cost + d * d);
            }
        }
    };
    search(n - 1, 0.0);
    std::vector<std::vector<double>> points;
    for (const Found& f : found) points.push_back(f.point);
    return points;
}

void FastRun::curvaturePolish() {
    if (designLogCurvature_.rows() != rings_ || rings_ == 0) return;  // no design: nothing to predict with
    // The design's curvature normalised by its diagonal: how the rings pull
    // on each other, which a chip's coupler errors barely move. The diagonal
    // itself (a ring's line width against its code step, which the heater's
    // slope sets) is measured.
    const Eigen::VectorXd designScale = designLogCurvature_.diagonal().cwiseAbs().cwiseSqrt();
    const Eigen::MatrixXd pull = normalisedByDiagonal(designLogCurvature_);
    // a rippled design's aligned state can be a saddle along the common mode
    const double rise = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(pull).eigenvalues().maxCoeff();
    const double minDamping = std::max(0.0, rise + 1e-3);

    std::vector<double> best = codes_;
    Reading bestReading = currentReading(true);
    auto keepIfHigher = [&](const std::vector<double>& applied, const Reading& r) {
        if (r.drop > bestReading.drop) {
            best = applied;
            bestReading = r;
        }
    };
    for (int pass = 0; pass < opt_.polish.maxPasses; ++pass) {
        const std::vector<double> here = best;
        const double centreLog = std::log(std::max(bestReading.drop, 1e-300));
        // the log drop's slope and curvature along each ring, per code
        Eigen::VectorXd slope(rings_), scale(rings_);
        for (int ring = 0; ring < rings_; ++ring) {
            double logDrop[2] = {centreLog, centreLog};
            bool read[2] = {false, false};
            for (int side = 0; side < 2; ++side) {
                std::vector<double> trial = here;
                trial[ring] += side == 0 ? -1.0 : 1.0;
                if (trial[ring] < 0 || trial[ring] > codeMax_) continue;
                std::vector<double> applied;
                const Reading r = recallOrRead(trial, &applied);
                if (applied[ring] == here[ring]) continue;  // held at the station's limit
                read[side] = true;
                logDrop[side] = std::log(std::max(r.drop, 1e-300));
                keepIfHigher(applied, r);
            }
            double curvature = logDrop[0] + logDrop[1] - 2 * centreLog;
            if (!(read[0] && read[1]) || !(curvature < 0)) {
                const double expected = designScale[ring] * codeStepRad(ring, here[ring]);
                curvature = -expected * expected;  // the design's, at the slope the run knows
            }
            scale[ring] = std::sqrt(-curvature);
            slope[ring] = read[0] && read[1] ? 0.5 * (logDrop[1] - logDrop[0])
                                             : (read[1] ? logDrop[1] - centreLog : centreLog - logDrop[0]);
        }
        // log drop ~ L + g^T d + 1/2 d^T C d in codes d, C = S P S, peak at
        // -C^-1 g. A flat passband's C is nearly singular along the common
        // mode, where a slope's noise would send the step anywhere: a trust
        // region, C - mu S^2, keeps every ring within the radius.
        const Eigen::MatrixXd curvature = scale.asDiagonal() * pull * scale.asDiagonal();
        const Eigen::MatrixXd damping = scale.cwiseAbs2().asDiagonal();
        auto peakFor = [&](double mu) -> Eigen::VectorXd { return -(curvature - mu * damping).ldlt().solve(slope); };
        auto within = [&](double mu) { return peakFor(mu).cwiseAbs().maxCoeff() <= opt_.polish.curvatureRadiusCodes; };
        double mu = minDamping;
        if (!within(mu)) {
            double lo = mu, hi = mu + 1;
            while (!within(hi) && hi < 1e6) hi *= 4;
            for (int k = 0; k < 40; ++k) {
                const double m = 0.5 * (lo + hi);
                (within(m) ? hi : lo) = m;
            }
            mu = hi;
        }
        for (const std::vector<double>& offset :
             nearestGridPoints(-(curvature - mu * damping), peakFor(mu), opt_.polish.curvatureCandidates)) {
            std::vector<double> trial = here;
            for (int ring = 0; ring < rings_; ++ring) trial[ring] = std::clamp(here[ring] + offset[ring], 0.0, codeMax_);
            if (trial == here || trial == best) continue;
            std::vector<double> applied;
            const Reading r = recallOrRead(trial, &applied);
            keepIfHigher(applied, r);
        }
        if (best == here) break;
    }
    applyWithReading(best, bestReading);
}

}  // namespace ringalign::fast_detail
