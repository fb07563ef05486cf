// Filter synthesis: the low-pass prototypes, the closed-form couplings and
// refined designs whose own spectra meet the specification; random designs
// and the random chips made of them.
#include <gtest/gtest.h>

#include <cmath>

#include "chip.hpp"
#include "error.hpp"
#include "filter_synthesis.hpp"
#include "random_design.hpp"

using namespace ringalign;

namespace {

DesignSpec spec(int rings, ResponseShape shape, double bandwidthFractionOfFsr, double fsrNm = 4.0,
                double rippleDb = 0.1, double lossDbPerCm = 2.0) {
    DesignSpec s;
    s.rings = rings;
    s.response = shape;
    s.rippleDb = rippleDb;
    s.fsrNm = fsrNm;
    s.bandwidth3dbNm = bandwidthFractionOfFsr * fsrNm;
    s.lossDbPerCm = lossDbPerCm;
    return s;
}

// The tolerances of the specification, checked on the design's own spectrum.
void expectMeets(const DesignSpec& s, const SynthesisResult& r) {
    SCOPED_TRACE(std::to_string(s.rings) + " rings, " + responseShapeName(s.response) + ", " +
                 std::to_string(s.bandwidth3dbNm) + " nm: " + r.reason);
    EXPECT_TRUE(r.met);
    EXPECT_TRUE(r.reason.empty());
    const PassbandMetrics m = designFigures(r.design);
    EXPECT_NEAR(m.bw3dbNm / s.bandwidth3dbNm, 1.0, 0.05);
    EXPECT_NEAR(m.rippleDb, s.targetRippleDb(), 0.05);
    EXPECT_NEAR(m.fsrNm / s.fsrNm, 1.0, 0.02);
    ASSERT_EQ(r.design.ringCount(), s.rings);
    for (int i = 0; i <= s.rings; ++i) EXPECT_DOUBLE_EQ(r.design.kappa[i], r.design.kappa[s.rings - i]);
    EXPECT_NO_THROW(r.design.validate());
}

}  // namespace

TEST(FilterSynthesis, ButterworthPrototype) {
    const std::vector<double> g3 = lowpassPrototype(ResponseShape::Butterworth, 3, 0);
    ASSERT_EQ(g3.size(), 5u);
    const double expected[] = {1, 1, 2, 1, 1};
    for (int k = 0; k < 5; ++k) EXPECT_NEAR(g3[k], expected[k], 1e-12) << k;
    // N = 5: 0.618, 1.618, 2, 1.618, 0.618 (Matthaei, Young & Jones Table 4.05-1)
    const std::vector<double> g5 = lowpassPrototype(ResponseShape::Butterworth, 5, 0);
    EXPECT_NEAR(g5[1], 0.6180, 1e-4);
    EXPECT_NEAR(g5[2], 1.6180, 1e-4);
    EXPECT_NEAR(g5[3], 2.0, 1e-12);
}

TEST(FilterSynthesis, ChebyshevPrototypeAsTabulated) {
    // 0.5 dB ripple (Matthaei, Young & Jones Table 4.05-2)
    const std::vector<double> g3 = lowpassPrototype(ResponseShape::Chebyshev, 3, 0.5);
    EXPECT_NEAR(g3[1], 1.5963, 1e-4);
    EXPECT_NEAR(g3[2], 1.0967, 1e-4);
    EXPECT_NEAR(g3[3], 1.5963, 1e-4);
    EXPECT_NEAR(g3[4], 1.0, 1e-12);
    const std::vector<double> g2 = lowpassPrototype(ResponseShape::Chebyshev, 2, 0.5);
    EXPECT_NEAR(g2[1], 1.4029, 1e-4);
    EXPECT_NEAR(g2[2], 0.7071, 1e-4);
    EXPECT_NEAR(g2[3], 1.9841, 1e-4);
    // 0.1 dB, N = 4
    const std::vector<double> g4 = lowpassPrototype(ResponseShape::Chebyshev, 4, 0.1);
    EXPECT_NEAR(g4[1], 1.1088, 1e-4);
    EXPECT_NEAR(g4[2], 1.3061, 1e-4);
    EXPECT_NEAR(g4[3], 1.7703, 1e-4);
    EXPECT_NEAR(g4[4], 0.8180, 1e-4);
    EXPECT_NEAR(g4[5], 1.3554, 1e-4);
}

TEST(FilterSynthesis, ClosedFormCouplingsFollowTheBand) {
    // one lossless ring of two equal couplers: FWHM exactly the asked band
    DesignSpec one = spec(1, ResponseShape::Butterworth, 0.05, 4.0, 0.1, 0.0);
    const std::vector<double> k1 = prototypeCouplings(one);
    ASSERT_EQ(k1.size(), 2u);
    const double t = std::sqrt(1 - k1[0] * k1[0]);
    EXPECT_NEAR(4 * std::asin((1 - t * t) / (2 * t)), 2 * M_PI * 0.05, 1e-12);
    // a wider band needs stronger couplers, symmetric ones
    const std::vector<double> narrow = prototypeCouplings(spec(4, ResponseShape::Chebyshev, 0.05));
    const std::vector<double> wide = prototypeCouplings(spec(4, ResponseShape::Chebyshev, 0.10));
    for (int i = 0; i <= 4; ++i) {
        EXPECT_GT(wide[i], narrow[i]);
        EXPECT_NEAR(narrow[i], narrow[4 - i], 1e-12);
    }
    EXPECT_THROW(prototypeCouplings(spec(12, ResponseShape::Butterworth, 0.3)), InputError);
}

TEST(FilterSynthesis, ButterworthDesignsMeetTheSpec) {
    const struct {
        int rings;
        double bandwidthFraction, fsrNm;
    } cases[] = {{2, 0.10, 4.0}, {3, 0.05, 2.3}, {5, 0.08, 10.0}, {8, 0.06, 6.0}, {12, 0.04, 3.0}, {12, 0.08, 15.0}};
    for (const auto& c : cases) {
        const DesignSpec s = spec(c.rings, ResponseShape::Butterworth, c.bandwidthFraction, c.fsrNm);
        expectMeets(s, synthesizeDesign(s));
    }
}

TEST(FilterSynthesis, ChebyshevDesignsMeetTheSpec) {
    const struct {
        int rings;
        double bandwidthFraction, fsrNm, rippleDb;
    } cases[] = {{2, 0.10, 4.0, 0.2}, {3, 0.05, 2.3, 0.5}, {5, 0.10, 10.0, 0.1},
                 {8, 0.06, 6.0, 0.05}, {12, 0.10, 3.0, 0.3}, {12, 0.05, 10.0, 0.5}};
    for (const auto& c : cases) {
        const DesignSpec s = spec(c.rings, ResponseShape::Chebyshev, c.bandwidthFraction, c.fsrNm, c.rippleDb);
        expectMeets(s, synthesizeDesign(s));
    }
}

TEST(FilterSynthesis, RingLengthInsteadOfFsr) {
    DesignSpec s = spec(4, ResponseShape::Butterworth, 0.1);
    s.fsrNm = 0;
    s.ringLengthUm = 120;
    const SynthesisResult r = synthesizeDesign(s);
    EXPECT_TRUE(r.met) << r.reason;
    EXPECT_DOUBLE_EQ(r.design.ringLengthUm, 120);
    EXPECT_NEAR(r.achieved.fsrNm, 1550.0 * 1550.0 / (3.671 * 120e3), 0.02 * r.achieved.fsrNm);
}

TEST(FilterSynthesis, ImpossibleSpecsSayWhy) {
    const SynthesisResult wide = synthesizeDesign(spec(8, ResponseShape::Butterworth, 0.6, 4.0));
    EXPECT_FALSE(wide.met);
    EXPECT_NE(wide.reason.find("too wide for the FSR"), std::string::npos) << wide.reason;
    // loss takes the edge maxima of an odd-order 0.1 dB ripple away; lossless it is met
    const SynthesisResult lossy = synthesizeDesign(spec(3, ResponseShape::Chebyshev, 0.08, 4.0, 0.1, 10.0));
    EXPECT_FALSE(lossy.met);
    EXPECT_NE(lossy.reason.find("loss"), std::string::npos) << lossy.reason;
    const SynthesisResult single = synthesizeDesign(spec(1, ResponseShape::Chebyshev, 0.05, 4.0, 0.5));
    EXPECT_FALSE(single.met);
    EXPECT_NE(single.reason.find("single ring"), std::string::npos) << single.reason;
}

TEST(FilterSynthesis, BadSpecsThrowNamingTheField) {
    auto message = [](DesignSpec s) {
        try {
            synthesizeDesign(s);
        } catch (const InputError& e) {
            return std::string(e.what());
        }
        return std::string();
    };
    DesignSpec s = spec(3, ResponseShape::Butterworth, 0.05);
    s.rings = 17;
    EXPECT_NE(message(s).find("rings"), std::string::npos);
    s = spec(3, ResponseShape::Chebyshev, 0.05, 4.0, 0.0);
    EXPECT_NE(message(s).find("ripple_db"), std::string::npos);
    s = spec(3, ResponseShape::Butterworth, 0.05);
    s.ringLengthUm = 100;
    EXPECT_NE(message(s).find("exactly one of fsr_nm and ring_length_um"), std::string::npos);
    s = spec(3, ResponseShape::Butterworth, 1.1);
    EXPECT_NE(message(s).find("bandwidth_3db_nm"), std::string::npos);
    EXPECT_THROW(responseShapeFromName("elliptic"), InputError);
    EXPECT_EQ(responseShapeFromName("chebyshev"), ResponseShape::Chebyshev);
}

// ---------------------------------------------------------------- random designs

TEST(RandomDesign, SameSeedSameDesign) {
    const RandomDesign a = randomDesign(42), b = randomDesign(42), c = randomDesign(43);
    EXPECT_EQ(a.design.kappa, b.design.kappa);
    EXPECT_EQ(a.design.ringLengthUm, b.design.ringLengthUm);
    EXPECT_EQ(a.design.name, "random-42");
    EXPECT_FALSE(a.design.kappa == c.design.kappa && a.design.ringLengthUm == c.design.ringLengthUm);
}

TEST(RandomDesign, DrawsMetSpecsWithinTheRanges) {
    RandomDesignRanges ranges;
    ranges.minRings = 2;
    ranges.maxRings = 4;
    std::vector<int> perOrder(5, 0);
    int flat = 0;
    const int designs = 40;
    for (int seed = 0; seed < designs; ++seed) {
        const RandomDesign d = randomDesign(seed, ranges);
        const DesignSpec& s = d.spec;
        ASSERT_GE(s.rings, 2);
        ASSERT_LE(s.rings, 4);
        ++perOrder[s.rings];
        EXPECT_EQ(d.design.ringCount(), s.rings);
        EXPECT_GE(s.fsrNm, ranges.minFsrNm);
        EXPECT_LE(s.fsrNm, ranges.maxFsrNm);
        EXPECT_GE(s.bandwidth3dbNm / s.fsrNm, ranges.minBandwidthFraction * (1 - 1e-12));
        EXPECT_LE(s.bandwidth3dbNm / s.fsrNm, ranges.maxBandwidthFraction * (1 + 1e-12));
        EXPECT_GE(s.lossDbPerCm, ranges.minLossDbPerCm);
        EXPECT_LE(s.lossDbPerCm, ranges.maxLossDbPerCm);
        const bool smallRipple = s.response == ResponseShape::Butterworth || s.rippleDb <= ranges.flatRippleDb;
        EXPECT_EQ(d.flat, smallRipple && alignedDropCurvatures(d.design).back() < 0) << seed;
        // the synthesis keeps a Butterworth design's centre a strict maximum
        if (s.response == ResponseShape::Butterworth) {
            EXPECT_TRUE(d.flat) << seed;
        }
        flat += d.flat;
        // its own spectrum meets what was asked
        const PassbandMetrics m = designFigures(d.design);
        EXPECT_NEAR(m.bw3dbNm / s.bandwidth3dbNm, 1.0, 0.05) << seed;
        EXPECT_NEAR(m.rippleDb, s.targetRippleDb(), 0.05) << seed;
        EXPECT_NEAR(m.fsrNm / s.fsrNm, 1.0, 0.02) << seed;
        EXPECT_GE(m.insertionLossDb, ranges.minInsertionLossDb) << seed;
    }
    for (int n = 2; n <= 4; ++n) EXPECT_GE(perOrder[n], designs / 6) << n;
    EXPECT_GT(flat, designs / 2);   // 70 % Butterworth and the near-flat Chebyshevs
    EXPECT_LT(flat, designs);       // and some rippled ones
}

TEST(RandomDesign, RejectsBadRanges) {
    EXPECT_THROW(randomDesign(1, 5, 3), InputError);
    EXPECT_THROW(randomDesign(1, 0, 3), InputError);
    EXPECT_THROW(randomDesign(1, 2, 17), InputError);
    RandomDesignRanges r;
    r.maxBandwidthFraction = 0.6;
    EXPECT_THROW(randomDesign(1, r), InputError);
}

// randomChip was written for paper5: check it holds for any order.
TEST(RandomDesign, RandomChipsOfEveryOrderTuneOverAnFsr) {
    for (int n = 2; n <= 12; ++n) {
        const RandomDesign d = randomDesign(100 + n, n, n);
        ASSERT_EQ(d.design.ringCount(), n);
        const ChipSpec chip = randomChip(7 + n, d.design);
        EXPECT_NO_THROW(chip.validate());
        ASSERT_EQ(chip.ringCount(), n);
        ASSERT_EQ(chip.crosstalk.rows(), n);
        for (int i = 0; i < n; ++i) {
            EXPECT_DOUBLE_EQ(chip.crosstalk(i, i), 1.0);
            double neighbours = 0;
            for (int j = 0; j < n; ++j) neighbours += j == i ? 0.0 : chip.crosstalk(i, j);
            // own heater at full scale: one period plus what the neighbours can add
            const double periods = std::pow(chip.vMax / chip.v2piV[i], 2);
            EXPECT_GE(periods, 1.0 + neighbours) << n << " rings, ring " << i;
        }
        // the detector chain is fitted to this design's aligned peak
        SimulatedChip sim(chip);
        EXPECT_NEAR(sim.alignedDropReadingV(), chip.detector.adcFullScaleV * 2 / 3, 1e-9);
        // and an aligned chip of this design reads that peak
        ChipSpec aligned = chip;
        const double base = aligned.design.roundTripPhaseRad(1550.0);
        for (double& p : aligned.phaseOffsetRad) p = -base;
        EXPECT_NEAR(SimulatedChip(aligned).dropShortfallDb(1550.0, std::vector<double>(n, 0.0)), 0.0, 1e-9);
    }
}
