// The lock point on the code grid from the rings' fits jointly (hold_joint.hpp).
#include "hold_joint.hpp"

#include "filter_response.hpp"

#include <algorithm>
#include <cmath>

namespace ringalign::hold_detail {

Eigen::MatrixXd normalisedCoupling(const Eigen::MatrixXd& h) {
    if (h.rows() == 0 || h.rows() != h.cols() || !h.allFinite()) return {};
    const Eigen::VectorXd d = h.diagonal();
    if ((d.array() >= 0).any()) return {};
    return -normalisedByDiagonal(h);
}

bool couplingIsTrusted(const Eigen::MatrixXd& coupling, double softestCurvature) {
    if (coupling.rows() == 0) return false;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eigen(0.5 * (coupling + coupling.transpose()));
    if (eigen.info() != Eigen::Success) return false;
    return eigen.eigenvalues().minCoeff() >= softestCurvature;
}

FitRecord FitRecord::alongRing(int ring, std::vector<double> baseRad, double peakRad) {
    FitRecord r;
    r.directionRad.assign(baseRad.size(), 0.0);
    r.directionRad[ring] = 1.0;
    r.peakStep = peakRad - baseRad[ring];
    r.baseRad = std::move(baseRad);
    return r;
}

JointModel jointModel(const Eigen::MatrixXd& coupling, const std::vector<double>& curvature,
                      const std::vector<FitRecord>& fits) {
    const int n = static_cast<int>(coupling.rows());
    Eigen::VectorXd s(n);
    for (int i = 0; i < n; ++i) s(i) = std::sqrt(std::max(curvature[i], 0.0));
    JointModel m;
    m.metric = s.asDiagonal() * coupling * s.asDiagonal();
    const int k = static_cast<int>(fits.size());
    Eigen::MatrixXd a(k, n);
    Eigen::VectorXd r(k);
    for (int f = 0; f < k; ++f) {
        const Eigen::Map<const Eigen::VectorXd> d(fits[f].directionRad.data(), n), base(fits[f].baseRad.data(), n);
        a.row(f) = d.transpose();
        r(f) = d.dot(m.metric * (base + fits[f].peakStep * d));
    }
    const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    m.ok = k >= n && qr.rank() == n;
    m.linear = m.ok ? Eigen::VectorXd(qr.solve(r)) : Eigen::VectorXd::Zero(n);
    return m;
}

std::vector<double> descendJointModel(const JointModel& model, const std::vector<double>& slope, double codeMax,
                                      double codeLimit, std::vector<double> codes, int maxSteps) {
    const int n = static_cast<int>(codes.size());
    auto phases = [&](const std::vector<double>& c) {
        Eigen::VectorXd theta(n);
        for (int i = 0; i < n; ++i) theta(i) = slope[i] * (c[i] / codeMax) * (c[i] / codeMax);
        return theta;
    };
    // a run of neighbouring rings the same way (the drop's valleys run along
    // such runs: coupled rings detuned alike shift the passband more than
    // they cut it), or two neighbours opposite
    std::vector<std::vector<std::pair<int, int>>> moves;
    for (int first = 0; first < n; ++first)
        for (int last = first; last < n; ++last)
            for (int d : {1, -1}) {
                std::vector<std::pair<int, int>> run;
                for (int i = first; i <= last; ++i) run.push_back({i, d});
                moves.push_back(std::move(run));
            }
    for (int i = 0; i + 1 < n; ++i)
        for (int d : {1, -1}) moves.push_back({{i, d}, {i + 1, -d}});
    double here = model.at(phases(codes));
    for (int step = 0; step < maxSteps; ++step) {
        std::vector<double> best;
        double bestValue = here;
        for (const auto& move : moves) {
            std::vector<double> c = codes;
            bool inside = true;
            for (const auto& [ring, d] : move) {
                c[ring] += d;
                inside = inside && c[ring] >= 0 && c[ring] <= codeLimit;
            }
            if (!inside) continue;
            const double v = model.at(phases(c));
            if (v < bestValue) {
                bestValue = v;
                best = std::move(c);
            }
        }
        if (best.empty()) break;
        codes = std::move(best);
        here = bestValue;
    }
    return codes;
}

}  // namespace ringalign::hold_detail
