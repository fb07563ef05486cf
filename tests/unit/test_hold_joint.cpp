// The joint lock point (hold_joint.hpp): from one-ring fits made in turn, each
// with the others on their codes, the model recovers the joint peak of a
// coupled quadratic, and its descent finds the grid point that per-ring
// rounding misses.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "chip.hpp"
#include "filter_design.hpp"
#include "filter_response.hpp"
#include "filter_synthesis.hpp"
#include "hold_joint.hpp"

using namespace ringalign;
using namespace ringalign::hold_detail;

namespace {

struct Grid {
    std::vector<double> slopeRad;
    double codeMax = 255;
    Eigen::VectorXd phases(const std::vector<double>& c) const {
        Eigen::VectorXd t(c.size());
        for (size_t i = 0; i < c.size(); ++i) t(i) = slopeRad[i] * (c[i] / codeMax) * (c[i] / codeMax);
        return t;
    }
};

// The best grid point within +-reach of `codes` of the quadratic (theta - peak)^T M (theta - peak).
std::vector<double> bruteForceBest(const Eigen::MatrixXd& m, const Eigen::VectorXd& peak, const Grid& g,
                                   const std::vector<double>& codes, int reach) {
    const int n = static_cast<int>(codes.size()), side = 2 * reach + 1;
    long combos = 1;
    for (int i = 0; i < n; ++i) combos *= side;
    std::vector<double> best = codes, c(n);
    double bestValue = 1e300;
    for (long k = 0; k < combos; ++k) {
        long r = k;
        for (int i = 0; i < n; ++i, r /= side) c[i] = codes[i] + static_cast<double>(r % side - reach);
        const Eigen::VectorXd e = g.phases(c) - peak;
        const double v = e.dot(m * e);
        if (v < bestValue) bestValue = v, best = c;
    }
    return best;
}

}  // namespace

TEST(HoldJoint, NormalisesTheDesignsCurvatureByItsDiagonal) {
    const Eigen::MatrixXd h = alignedLogDropCurvature(FilterResponse(loadDesign("paper5")));
    const Eigen::MatrixXd c = normalisedCoupling(h);
    ASSERT_EQ(c.rows(), 5);
    for (int i = 0; i < 5; ++i) EXPECT_NEAR(c(i, i), 1.0, 1e-12);
    EXPECT_NEAR(c(1, 2), -h(1, 2) / std::sqrt(h(1, 1) * h(2, 2)), 1e-12);
    Eigen::MatrixXd noPeak = h;
    noPeak(2, 2) = 0.1;
    EXPECT_EQ(normalisedCoupling(noPeak).size(), 0) << "a ring with no peak along it";
    EXPECT_EQ(normalisedCoupling(Eigen::MatrixXd::Zero(5, 4)).size(), 0);
    Eigen::MatrixXd notFinite = h;
    notFinite(0, 3) = NAN;
    EXPECT_EQ(normalisedCoupling(notFinite).size(), 0);
}

TEST(HoldJoint, RingFitsInTurnFindTheJointPeakAndItsGridPoint) {
    // paper5's coupling with random chip widths; a joint peak between grid
    // points; each ring fitted in turn with the others on their (rounded) codes.
    const Eigen::MatrixXd coupling = normalisedCoupling(alignedLogDropCurvature(FilterResponse(loadDesign("paper5"))));
    std::mt19937_64 rng(4);
    std::uniform_real_distribution<double> unit(0, 1);
    int jointRight = 0, roundedRight = 0;
    double jointExcess = 0, roundedExcess = 0;  // over the grid's best, in the quadratic (2 x neper)
    const int trials = 200;
    for (int t = 0; t < trials; ++t) {
        const int n = 5;
        Grid g;
        std::vector<double> curvature(n);
        Eigen::VectorXd s(n), peak(n);
        for (int i = 0; i < n; ++i) {
            g.slopeRad.push_back(6.0 + 8.0 * unit(rng));
            curvature[i] = 30.0 + 400.0 * unit(rng);  // narrow and wide rings
            s(i) = std::sqrt(curvature[i]);
            const double code = 120 + 100 * unit(rng);
            peak(i) = g.slopeRad[i] * (code / g.codeMax) * (code / g.codeMax);
        }
        const Eigen::MatrixXd m = s.asDiagonal() * coupling * s.asDiagonal();
        std::vector<double> codes(n);
        for (int i = 0; i < n; ++i) codes[i] = std::round(g.codeMax * std::sqrt((peak(i) + 0.05) / g.slopeRad[i]));
        std::vector<FitRecord> fits(n);
        for (int i = 0; i < n; ++i) {
            // ring i's best phase with the others where they are: (M (theta - peak))_i = 0 along ring i
            const Eigen::VectorXd theta = g.phases(codes);
            double off = 0;
            for (int j = 0; j < n; ++j)
                if (j != i) off += m(i, j) * (theta(j) - peak(j));
            const double best = peak(i) - off / m(i, i);
            fits[i] = FitRecord::alongRing(i, std::vector<double>(theta.data(), theta.data() + n), best);
            codes[i] = std::round(g.codeMax * std::sqrt(std::max(best, 0.0) / g.slopeRad[i]));
        }
        const JointModel model = jointModel(coupling, curvature, fits);
        EXPECT_LT((model.linear - m * peak).norm(), 1e-9 * (m * peak).norm()) << "the fits pin the joint peak";
        const std::vector<double> best = bruteForceBest(m, peak, g, codes, 2);
        const std::vector<double> found = descendJointModel(model, g.slopeRad, g.codeMax, 255, codes, 6);
        jointRight += found == best;
        roundedRight += codes == best;
        auto value = [&](const std::vector<double>& c) {
            const Eigen::VectorXd e = g.phases(c) - peak;
            return e.dot(m * e);
        };
        jointExcess += value(found) - value(best);
        roundedExcess += value(codes) - value(best);
    }
    // a greedy descent: mostly the best point, and where not, one that costs little more
    EXPECT_GE(jointRight, trials * 3 / 4);
    EXPECT_LT(jointExcess, 0.05 * roundedExcess);
    EXPECT_LT(roundedRight, trials / 4) << "per-ring rounding mostly misses the grid's best (else no test)";
}

TEST(HoldJoint, KeepsTheCodesWithinTheirRange) {
    const Eigen::MatrixXd coupling = Eigen::MatrixXd::Identity(2, 2);
    // the peak below code 0 on ring 1, above the limit on ring 2
    const std::vector<FitRecord> fits = {FitRecord::alongRing(0, {0.0, 0.0}, -1.0),
                                             FitRecord::alongRing(1, {0.0, 0.0}, 20.0)};
    const JointModel model = jointModel(coupling, {1.0, 1.0}, fits);
    const std::vector<double> c = descendJointModel(model, {6.0, 6.0}, 255, 200, {1, 199}, 10);
    EXPECT_EQ(c[0], 0);
    EXPECT_EQ(c[1], 200);
}

TEST(HoldJoint, TrustsOnlyACouplingWithNoSoftDirection) {
    // paper5's curvature is firm along every direction; a maximally flat
    // design's is nearly zero along several, and an even-order Chebyshev's
    // centre is a saddle: there the chip's departures from its design decide
    // the grid's best point, not the design.
    auto coupling = [](const FilterDesign& d) { return normalisedCoupling(alignedLogDropCurvature(FilterResponse(d))); };
    EXPECT_TRUE(couplingIsTrusted(coupling(loadDesign("paper5")), 0.03));
    EXPECT_TRUE(couplingIsTrusted(coupling(loadDesign("tworing")), 0.03));
    for (const char* die : {"A", "B", "C", "D"})
        EXPECT_TRUE(couplingIsTrusted(coupling(demoDie(die).design), 0.03)) << "die " << die;
    DesignSpec flat;
    flat.rings = 4;
    flat.bandwidth3dbNm = 0.4;
    flat.fsrNm = 8;
    EXPECT_FALSE(couplingIsTrusted(coupling(synthesizeDesign(flat).design), 0.03));
    DesignSpec rippled = flat;
    rippled.response = ResponseShape::Chebyshev;
    rippled.rippleDb = 0.1;
    EXPECT_FALSE(couplingIsTrusted(coupling(synthesizeDesign(rippled).design), 0.0)) << "a saddle";
    EXPECT_FALSE(couplingIsTrusted(Eigen::MatrixXd(), 0.03));
}
