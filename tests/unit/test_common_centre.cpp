// The common-mode centring's arithmetic (core/common_centre.hpp) on readings
// the design itself gives, and the re-targeting it serves on a simulated chip.
#include <gtest/gtest.h>

#include <cmath>

#include "calibration_test_support.hpp"
#include "chip_station.hpp"
#include "common_centre.hpp"
#include "error.hpp"
#include "filter_response.hpp"
#include "metrics.hpp"
#include "random_design.hpp"
#include "retarget.hpp"

using namespace ringalign;
using namespace ringalign::test;

namespace {

double dropWithEveryRingAt(const FilterResponse& r, double common, const std::vector<double>& shift, double scale) {
    std::vector<double> phase(shift.size());
    for (size_t i = 0; i < phase.size(); ++i) phase[i] = common + scale * shift[i];
    return r.dropPower(phase);
}

}  // namespace

TEST(CommonCentre, TheCommonHalfWidthHalvesTheDrop) {
    for (const FilterDesign& d : {loadDesign("paper5"), randomDesign(5, 6, 6).design}) {
        const FilterResponse r(d);
        const double w = r.alignedCommonHalfWidthRad();
        const std::vector<double> at(d.ringCount(), w);
        EXPECT_NEAR(r.dropPower(at) / r.alignedDropPower(), 0.5, 1e-6) << d.name;
        // the band's own edge: above half just inside it, below just outside
        EXPECT_GT(r.dropPower(std::vector<double>(d.ringCount(), 0.9 * w)) / r.alignedDropPower(), 0.5) << d.name;
        EXPECT_LT(r.dropPower(std::vector<double>(d.ringCount(), 1.1 * w)) / r.alignedDropPower(), 0.5) << d.name;
    }
}

// A filter a known common offset from its centre, probed with uneven shifts
// (as rounding to codes makes them) and a calibration wrong by a known scale:
// the edges alone give the offset back, and with the centre's reading the
// scale too. On an 8-ring flat design the probes are even: there a few
// percent of unevenness is a differential detuning the steep differential
// modes feel, and the balance can have a second root near the first (the
// re-targeting's next round, probed from the new setting, takes it out).
TEST(CommonCentre, EdgeReadingsGiveTheOffsetAndTheScale) {
    struct Case {
        FilterDesign design;
        double unevenness;
    };
    for (const Case& c : {Case{loadDesign("paper5"), 0.03}, Case{loadDesign("tworing"), 0.03},
                          Case{randomDesign(9, 8, 8).design, 0.0}}) {
        const FilterDesign& d = c.design;
        const FilterResponse r(d);
        const int n = d.ringCount();
        const double w = r.alignedCommonHalfWidthRad();
        for (double offset : {-0.4 * w, 0.1 * w, 0.3 * w})
            for (double scale : {0.8, 1.0, 1.3}) {
                std::vector<double> up(n), down(n);
                for (int i = 0; i < n; ++i) {
                    up[i] = w / scale * (1 + c.unevenness * ((i % 3) - 1));
                    down[i] = -w / scale * (1 + c.unevenness * ((i % 2) ? 1 : -1));
                }
                const double centre = dropWithEveryRingAt(r, offset, std::vector<double>(n, 0.0), 1);
                const double upDrop = dropWithEveryRingAt(r, offset, up, scale);
                const double downDrop = dropWithEveryRingAt(r, offset, down, scale);
                const double fromBalance =
                    commonOffsetFromBalance(r, up, down, std::log(upDrop / downDrop), M_PI / 2, scale);
                EXPECT_NEAR(fromBalance, offset, 1e-6 * w) << d.name << " scale " << scale;
                const CommonOffset both = commonOffsetFromEdges(r, up, down, upDrop / centre, downDrop / centre, M_PI / 2);
                EXPECT_NEAR(both.offsetRad, offset, 1e-4 * w) << d.name << " scale " << scale;
                EXPECT_NEAR(both.probeScale, scale, 1e-3) << d.name << " offset " << offset;
                EXPECT_TRUE(both.explained);
            }
    }
}

TEST(CommonCentre, ABalanceBeyondTheDesignsPointsToTheEnd) {
    const FilterResponse r(loadDesign("paper5"));
    const double w = r.alignedCommonHalfWidthRad();
    const std::vector<double> up(5, w), down(5, -w);
    // the upper edge reads far below the lower: the filter sits up, beyond the limit searched
    EXPECT_DOUBLE_EQ(commonOffsetFromBalance(r, up, down, -50.0, 0.1 * w), 0.1 * w);
    EXPECT_DOUBLE_EQ(commonOffsetFromBalance(r, up, down, 50.0, 0.1 * w), -0.1 * w);
    // both edges above the setting's own reading: no passband top of this design reads so
    EXPECT_FALSE(commonOffsetFromEdges(r, up, down, 2.0, 2.0, M_PI / 2).explained);
    EXPECT_THROW(commonOffsetFromBalance(r, {w}, down, 0.0, w), InputError);
    EXPECT_THROW(commonOffsetFromEdges(r, up, down, 0.0, 1.0, w), InputError);
}

// A calibration wrong by a common 8 % in every heater's efficiency moves a
// flat passband off the new target along the common mode, where the polish
// does not see it; the centring brings it back.
TEST(CommonCentre, ReTargetingCentresThePassband) {
    const FilterDesign design = loadDesign("paper5");
    const ChipSpec chip = randomChip(101, design);
    const double from = design.lambda0Nm, to = from + design.fsrEstimateNm() / 4;
    RetargetOptions o;
    o.startCodes = trulyAlignedCodes(chip, from);
    ASSERT_FALSE(o.startCodes.empty());
    o.calibration.v2piV = chip.v2piV;
    for (double& v : o.calibration.v2piV) v *= 1.08;
    o.fromTargetNm = from;
    o.toTargetNm = to;
    o.design = design;
    o.fullScaleV = chip.vMax;
    double centreErrorNm[2] = {0, 0};
    for (int centred = 0; centred < 2; ++centred) {
        ChipStation station(chip, to, 7);
        o.centreRounds = centred ? RetargetOptions{}.centreRounds : 0;
        const AlignmentResult result = retarget(station, o);
        EXPECT_LE(result.reads, 10 * design.ringCount());
        const double halfFsr = design.fsrEstimateNm() / 2;
        const PassbandMetrics m = measurePassband(station.measureSpectrum(to - halfFsr, to + halfFsr, 4001), to);
        centreErrorNm[centred] = std::fabs(m.centerNm - to);
    }
    EXPECT_LT(centreErrorNm[1], 0.5 * centreErrorNm[0]);
    EXPECT_LT(centreErrorNm[1], 0.01);
}
