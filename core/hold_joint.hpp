#pragma once
// The lock point on the code grid from the rings' fits jointly (docs/hold.md,
// "The joint lock point"). Each ring's fit finds its best phase with the
// other rings where they were at that moment; the design's curvature says how
// the rings pull on each other, so the cycle's fits together give a quadratic
// model of the log drop over every ring's phase, and the lock point is the
// grid point the model puts highest rather than each ring's nearest code.
#include <vector>

#include <Eigen/Dense>

namespace ringalign::hold_detail {

// The design's log-drop curvature normalised by its diagonal: the rings'
// pull on each other, 1 on the diagonal, the chip's own widths apart. Empty
// when the matrix is not square, not finite, or a diagonal entry is not
// negative (no peak along that ring).
Eigen::MatrixXd normalisedCoupling(const Eigen::MatrixXd& logCurvature);

// Whether a model with this coupling can choose between grid points: the
// drop curves down along every direction (a rippled design's centre can be a
// saddle) by at least softestCurvature, in units of a ring's own curvature.
// A chip departs from its design by a few per cent of that (its heaters'
// thermal crosstalk mixes the rings' phases by a few per cent); along a
// softer direction (a maximally flat design has several) the departure
// decides where the peak lies, and the design cannot.
bool couplingIsTrusted(const Eigen::MatrixXd& coupling, double softestCurvature);

// One fit along a direction in the rings' phases: about baseRad (every
// ring's phase at the point fitted about) the drop peaked at
// baseRad + peakStep * directionRad. A one-ring fit moves that ring alone
// (directionRad its unit vector, peakStep its best phase less its phase at
// base); a pair fit moves two neighbours by a code each.
struct FitRecord {
    std::vector<double> baseRad;
    std::vector<double> directionRad;
    double peakStep = 0;
    static FitRecord alongRing(int ring, std::vector<double> baseRad, double peakRad);
};

// The negative log drop as theta^T M theta - 2 b^T theta plus a constant,
// with M = S C S from the rings' measured curvatures along themselves
// (S_ii = sqrt(curvature_i)) and the coupling C, and b from the fits: along
// each fit's direction d the model peaks where the fit did,
// d^T b = d^T M (base + peakStep d). One fit per ring, in independent
// directions, pins b; `ok` is false when they do not.
struct JointModel {
    Eigen::MatrixXd metric;  // M, rad^-2
    Eigen::VectorXd linear;  // b
    bool ok = false;
    double at(const Eigen::VectorXd& thetaRad) const {
        return thetaRad.dot(metric * thetaRad) - 2.0 * linear.dot(thetaRad);
    }
};
JointModel jointModel(const Eigen::MatrixXd& coupling, const std::vector<double>& curvaturePerRad2,
                      const std::vector<FitRecord>& fits);

// Heaters with phase slopeRad_i * (code_i / codeMax)^2. From `codes`, steps of
// one code on a run of neighbouring rings the same way (one ring to all of
// them), or on two neighbours opposite, while the model says the drop rises,
// the best step first, at most maxSteps; codes stay within [0, codeLimit].
std::vector<double> descendJointModel(const JointModel& model, const std::vector<double>& slopeRad, double codeMax,
                                      double codeLimit, std::vector<double> codes, int maxSteps);

}  // namespace ringalign::hold_detail
