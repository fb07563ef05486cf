// Stage 3 of `fast`, the joint Newton step (docs/fast-method.md#joint-step).
#include <Eigen/Dense>

#include "fast_run.hpp"

namespace ringalign::fast_detail {

// Stage 3: Newton steps on 1/drop in phase-scaled drive y_i = K_i s_i
// (phase is linear in drive, crosstalk included). The first step fits a
// full quadratic model by least squares to readings at the centre, at +-h
// along each ring and at +-(h, h) along each pair of rings (the symmetric
// pair design cancels the third-order error of a one-sided difference);
// later steps re-measure only the gradient and the diagonal along the axes
// and keep the cross terms (a chord method: cheap, and the cross terms
// hardly change near the optimum). All fits use the settings actually
// applied, so rounding and clamping are accounted for. Returns false when
// the model is unusable (not a maximum of the drop, degenerate).
bool FastRun::jointStage() {
    const int n = rings_;
    Eigen::MatrixXd hess;
    bool haveHessian = false;
    for (int step = 0; step < opt_.joint.maxSteps; ++step) {
        const std::vector<double> centre = codes_;
        const Reading here = currentReading();
        if (!(here.drop > 0)) return false;
        std::vector<double> y0(n);
        for (int i = 0; i < n; ++i) y0[i] = slopeRad_[i] * drive(centre[i]);
        const double h = power_ ? opt_.joint.probeUnknownSlopeRad : opt_.joint.probeKnownSlopeRad;
        std::vector<std::vector<double>> offsets;
        for (int i = 0; i < n; ++i)
            for (double sign : {1.0, -1.0}) {
                std::vector<double> d(n, 0.0);
                d[i] = sign * h;
                offsets.push_back(d);
            }
        if (!haveHessian)
            for (int i = 0; i < n; ++i)
                for (int j = i + 1; j < n; ++j)
                    for (double sign : {1.0, -1.0}) {
                        std::vector<double> d(n, 0.0);
                        d[i] = d[j] = sign * h;
                        offsets.push_back(d);
                    }
        // rows: displacement (in y) of each applied setting and 1/drop there
        std::vector<Eigen::VectorXd> displacement;
        std::vector<double> value;
        auto record = [&](const std::vector<double>& applied, double drop) {
            Eigen::VectorXd d(n);
            for (int i = 0; i < n; ++i) d(i) = slopeRad_[i] * drive(applied[i]) - y0[i];
            displacement.push_back(d);
            value.push_back(1.0 / drop);
        };
        record(centre, here.drop);
        for (const auto& offset : offsets) {
            std::vector<double> applied;
            const Reading r = readAt(probeSettings(centre, offset), &applied);
            if (!(r.drop > 0)) return false;
            record(applied, r.drop);
        }
        Eigen::VectorXd g(n);
        if (!haveHessian) {
            // f = c + g.d + 1/2 d'Hd, all of c, g, H unknown
            const int terms = 1 + n + n * (n + 1) / 2;
            Eigen::MatrixXd design(static_cast<int>(value.size()), terms);
            for (int row = 0; row < design.rows(); ++row) {
                const Eigen::VectorXd& d = displacement[row];
                int col = 0;
                design(row, col++) = 1.0;
                for (int i = 0; i < n; ++i) design(row, col++) = d(i);
                for (int i = 0; i < n; ++i)
                    for (int j = i; j < n; ++j) design(row, col++) = (i == j ? 0.5 : 1.0) * d(i) * d(j);
            }
            const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
            if (qr.rank() < terms) return false;
            const Eigen::VectorXd q = qr.solve(Eigen::Map<const Eigen::VectorXd>(value.data(), value.size()));
            g = q.segment(1, n);
            hess.resize(n, n);
            int col = 1 + n;
            for (int i = 0; i < n; ++i)
                for (int j = i; j < n; ++j) hess(i, j) = hess(j, i) = q(col++);
            haveHessian = true;
        } else {
            // cross terms kept: f - 1/2 sum_{i != j} H_ij d_i d_j = c + g.d + 1/2 sum_i H_ii d_i^2
            const int terms = 1 + 2 * n;
            Eigen::MatrixXd design(static_cast<int>(value.size()), terms);
            Eigen::VectorXd rhs(design.rows());
            for (int row = 0; row < design.rows(); ++row) {
                const Eigen::VectorXd& d = displacement[row];
                const double cross = 0.5 * (d.dot(hess * d) - d.dot(hess.diagonal().cwiseProduct(d)));
                design(row, 0) = 1.0;
                for (int i = 0; i < n; ++i) {
                    design(row, 1 + i) = d(i);
                    design(row, 1 + n + i) = 0.5 * d(i) * d(i);
                }
                rhs(row) = value[row] - cross;
            }
            const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
            if (qr.rank() < terms) return false;
            const Eigen::VectorXd q = qr.solve(rhs);
            g = q.segment(1, n);
            for (int i = 0; i < n; ++i) hess(i, i) = q(1 + n + i);
        }
        const Eigen::LLT<Eigen::MatrixXd> llt(hess);
        if (llt.info() != Eigen::Success) return false;  // not near a maximum of the drop
        // Take the step; while it reads worse than the centre, shorten it.
        // Exact readings: halve it. Noisy ones: damp it (Levenberg,
        // H + lambda I), which shortens it most along the flat directions,
        // where a model fitted to noisy readings is least sure.
        const double meanCurvature = hess.diagonal().mean();
        bool accepted = false;
        Eigen::VectorXd move = -llt.solve(g);
        for (int attempt = 0; attempt < 3 && !accepted; ++attempt) {
            if (attempt > 0 && power_) {
                const double lambda = (attempt == 1 ? 0.1 : 1.0) * meanCurvature;
                move = -(hess + lambda * Eigen::MatrixXd::Identity(n, n)).llt().solve(g);
            } else if (attempt > 0) {
                move *= 0.5;
            }
            const double largest = move.cwiseAbs().maxCoeff();
            if (!std::isfinite(largest)) return false;
            if (largest > opt_.joint.maxStepRad) move *= opt_.joint.maxStepRad / largest;
            std::vector<double> request = centre;
            for (int i = 0; i < n; ++i) request[i] = settingForDrive(drive(centre[i]) + move(i) / slopeRad_[i]);
            if (request == centre) break;  // rounds to no change: nothing left for Newton to do
            std::vector<double> applied;
            const Reading r = readAt(request, &applied);
            if (r.drop > here.drop) {
                codes_ = applied;
                current_ = r;
                haveCurrent_ = true;
                currentPredicted_ = false;
                accepted = true;
            }
        }
        if (!accepted) {
            applyWithReading(centre, here);
            // On the grid: converged as far as readings can tell. With
            // continuous settings a step that fails is a model that fails.
            return integer_;
        }
        if (move.cwiseAbs().maxCoeff() < opt_.cycles.convergedPhaseRad) return true;  // the step taken
    }
    return true;
}

}  // namespace ringalign::fast_detail
