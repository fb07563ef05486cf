// Stage 3 of `fast`, the joint Newton step (docs/fast-method.md#joint-step):
// near the optimum a quadratic model of 1/drop in all rings at once takes out
// the coupling between rings and the crosstalk that make ring-by-ring cycles
// crawl.
#include <Eigen/Dense>

#include "fast_run.hpp"
#include "filter_response.hpp"

namespace ringalign::fast_detail {

namespace {

// Readings around the centre: displacement (phase, per ring) and 1/drop.
struct ModelRows {
    std::vector<Eigen::VectorXd> displacement;
    std::vector<double> value;
};

// f = c + g.d + 1/2 d'Hd with all of c, g, H unknown. False when degenerate.
bool fitFullModel(const ModelRows& rows, int n, Eigen::VectorXd& g, Eigen::MatrixXd& hess) {
    const int terms = 1 + n + n * (n + 1) / 2;
    Eigen::MatrixXd design(static_cast<int>(rows.value.size()), terms);
    for (int row = 0; row < design.rows(); ++row) {
        const Eigen::VectorXd& d = rows.displacement[row];
        int col = 0;
        design(row, col++) = 1.0;
        for (int i = 0; i < n; ++i) design(row, col++) = d(i);
        for (int i = 0; i < n; ++i)
            for (int j = i; j < n; ++j) design(row, col++) = (i == j ? 0.5 : 1.0) * d(i) * d(j);
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < terms) return false;
    const Eigen::VectorXd q = qr.solve(Eigen::Map<const Eigen::VectorXd>(rows.value.data(), rows.value.size()));
    g = q.segment(1, n);
    hess.resize(n, n);
    int col = 1 + n;
    for (int i = 0; i < n; ++i)
        for (int j = i; j < n; ++j) hess(i, j) = hess(j, i) = q(col++);
    return true;
}

// The cross terms kept from the last full fit (a chord method: they hardly
// change near the optimum); gradient and diagonal measured again.
bool fitChordModel(const ModelRows& rows, int n, Eigen::VectorXd& g, Eigen::MatrixXd& hess) {
    const int terms = 1 + 2 * n;
    Eigen::MatrixXd design(static_cast<int>(rows.value.size()), terms);
    Eigen::VectorXd rhs(design.rows());
    for (int row = 0; row < design.rows(); ++row) {
        const Eigen::VectorXd& d = rows.displacement[row];
        const double cross = 0.5 * (d.dot(hess * d) - d.dot(hess.diagonal().cwiseProduct(d)));
        design(row, 0) = 1.0;
        for (int i = 0; i < n; ++i) {
            design(row, 1 + i) = d(i);
            design(row, 1 + n + i) = 0.5 * d(i) * d(i);
        }
        rhs(row) = rows.value[row] - cross;
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
    if (qr.rank() < terms) return false;
    const Eigen::VectorXd q = qr.solve(rhs);
    g = q.segment(1, n);
    for (int i = 0; i < n; ++i) hess(i, i) = q(1 + n + i);
    return true;
}

// Probe offsets: +-h along each ring; for the full fit also each pair, both
// ways (+-(h, h): cancels the third-order error, worth it on noisy readings)
// or one way (exact readings and probes far inside the linewidth).
std::vector<Eigen::VectorXd> probeOffsets(const std::vector<double>& h, bool pairs, bool symmetricPairs) {
    const int n = static_cast<int>(h.size());
    std::vector<Eigen::VectorXd> offsets;
    for (int i = 0; i < n; ++i)
        for (double sign : {1.0, -1.0}) {
            offsets.push_back(Eigen::VectorXd::Zero(n));
            offsets.back()(i) = sign * h[i];
        }
    if (!pairs) return offsets;
    for (int i = 0; i < n; ++i)
        for (int j = i + 1; j < n; ++j)
            for (double sign : {1.0, -1.0}) {
                if (sign < 0 && !symmetricPairs) continue;
                offsets.push_back(Eigen::VectorXd::Zero(n));
                offsets.back()(i) = sign * h[i];
                offsets.back()(j) = sign * h[j];
            }
    return offsets;
}

}  // namespace

// Noisy readings: one probe size, set by the noise. Exact ones: a small
// fraction of each ring's own half-width, so the model's cubic error stays
// small on any design.
std::vector<double> FastRun::jointProbesRad() const {
    std::vector<double> h(rings_, power_ ? opt_.joint.probeUnknownSlopeRad : opt_.joint.probeKnownSlopeRad);
    const double fraction = power_ ? opt_.joint.noisyProbeFractionOfHalfWidth : opt_.joint.probeFractionOfHalfWidth;
    for (int i = 0; i < rings_; ++i)
        if (halfWidthRad_[i] > 0) h[i] = std::min(h[i], fraction * halfWidthRad_[i]);
    return h;
}

// The Newton move, false when the model shows no maximum of the drop. With
// continuous settings, when the model's curvature along the common mode
// (every ring by the same phase: the wavelength) is a small fraction of the
// rings' own, the passband is flat: the drop hardly changes along it, its
// curvature there is the model's error, and the move leaves it out;
// centrePassband() finds it from the band edges instead.
bool FastRun::jointMove(const Eigen::MatrixXd& hess, const Eigen::VectorXd& g, Eigen::VectorXd& move) {
    const int n = rings_;
    const Eigen::LLT<Eigen::MatrixXd> full(hess);
    const double commonCurvature = hess.sum() / n / hess.diagonal().mean();
    const bool flat = !power_ && n >= 2 && (full.info() != Eigen::Success || commonCurvature < opt_.centre.flatCommonCurvature);
    if (!flat) {
        if (full.info() != Eigen::Success) return false;
        move = -full.solve(g);
        return true;
    }
    flatPassband_ = true;
    // an orthonormal basis of the differential subspace (orthogonal to 1)
    const Eigen::MatrixXd common = Eigen::VectorXd::Ones(n) / std::sqrt(static_cast<double>(n));
    const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(common).householderQ();
    const Eigen::MatrixXd basis = q.rightCols(n - 1);
    const Eigen::LLT<Eigen::MatrixXd> llt(basis.transpose() * hess * basis);
    if (llt.info() != Eigen::Success) return false;
    move = -basis * llt.solve(basis.transpose() * g);
    return true;
}

// Tries the move; while it reads worse than the centre, shortens it. Exact
// readings: halve it. Noisy ones: damp it (Levenberg, H + lambda I), which
// shortens it most along the flat directions, where a model fitted to noisy
// readings is least sure. Returns the largest ring move taken (phase), 0 if
// none was, NaN if the move is unusable.
double FastRun::tryJointMove(const std::vector<double>& centre, const Reading& here, const Eigen::MatrixXd& hess,
                             const Eigen::VectorXd& g, Eigen::VectorXd move) {
    const int n = rings_;
    const double meanCurvature = hess.diagonal().mean();
    for (int attempt = 0; attempt < 3; ++attempt) {
        if (attempt > 0 && power_) {
            const double lambda = (attempt == 1 ? 0.1 : 1.0) * meanCurvature;
            move = -(hess + lambda * Eigen::MatrixXd::Identity(n, n)).llt().solve(g);
        } else if (attempt > 0) {
            move *= 0.5;
        }
        const double largest = move.cwiseAbs().maxCoeff();
        if (!std::isfinite(largest)) return std::numeric_limits<double>::quiet_NaN();
        if (largest > opt_.joint.maxStepRad) move *= opt_.joint.maxStepRad / largest;
        std::vector<double> request = centre;
        for (int i = 0; i < n; ++i) request[i] = settingAtOffset(i, centre[i], move(i));
        if (request == centre) return 0;  // rounds to no change: nothing left for Newton to do
        std::vector<double> applied;
        const Reading r = readAt(request, &applied);
        if (r.drop > here.drop) {
            codes_ = applied;
            current_ = r;
            haveCurrent_ = true;
            currentPredicted_ = false;
            return move.cwiseAbs().maxCoeff();
        }
    }
    return 0;
}

// Newton steps on 1/drop in phase y_i = K_i s_i (linear in drive, crosstalk
// included). The first step fits the full quadratic model to readings at the
// centre, along each ring and along each pair; later ones the chord model.
// All fits use the settings actually applied, so rounding and clamping are
// accounted for. Returns false when the model is unusable.
bool FastRun::jointStage(bool keepModel) {
    const int n = rings_;
    if (!keepModel) haveJointHessian_ = false;
    Eigen::MatrixXd& hess = jointHessian_;
    bool& haveHessian = haveJointHessian_;
    for (int step = 0; step < opt_.joint.maxSteps; ++step) {
        const std::vector<double> centre = codes_;
        const Reading here = currentReading();
        if (!(here.drop > 0)) return false;
        const std::vector<double> h = jointProbesRad();
        ModelRows rows;
        rows.displacement.push_back(Eigen::VectorXd::Zero(n));
        rows.value.push_back(1.0 / here.drop);
        for (const Eigen::VectorXd& offset : probeOffsets(h, !haveHessian, power_)) {
            std::vector<double> applied;
            const Reading r = readAt(probeSettings(centre, offset), &applied);
            if (!(r.drop > 0)) return false;
            Eigen::VectorXd d(n);
            for (int i = 0; i < n; ++i) d(i) = phaseBetween(i, centre[i], applied[i]);
            rows.displacement.push_back(d);
            rows.value.push_back(1.0 / r.drop);
        }
        Eigen::VectorXd g(n);
        if (!(haveHessian ? fitChordModel(rows, n, g, hess) : fitFullModel(rows, n, g, hess))) return false;
        haveHessian = true;
        Eigen::VectorXd move;
        if (!jointMove(hess, g, move)) return false;  // not near a maximum of the drop
        const double moved = tryJointMove(centre, here, hess, g, move);
        if (std::isnan(moved)) return false;
        if (moved == 0) {
            applyWithReading(centre, here);
            // On the grid: converged as far as readings can tell. With exact
            // readings a failed step is a failed model, unless it was finer
            // than the probes the model came from.
            return integer_ || move.cwiseAbs().maxCoeff() <= *std::max_element(h.begin(), h.end());
        }
        if (moved < opt_.cycles.convergedPhaseRad) return true;
    }
    return true;
}

}  // namespace ringalign::fast_detail
