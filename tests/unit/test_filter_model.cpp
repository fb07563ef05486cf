#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <fstream>
#include <random>

#include "detuning_map.hpp"
#include "error.hpp"
#include "fast_trig.hpp"
#include "metrics.hpp"

using namespace ringalign;

namespace {

FilterDesign randomDesign(std::mt19937_64& rng, int rings, double lossDbPerCm) {
    std::uniform_real_distribution<double> k(0.05, 0.95);
    FilterDesign d = loadDesign("paper5");
    d.kappa.clear();
    for (int i = 0; i <= rings; ++i) d.kappa.push_back(k(rng));
    d.lossDbPerCm = lossDbPerCm;
    return d;
}

std::vector<double> randomPhases(std::mt19937_64& rng, int n) {
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    std::vector<double> p(n);
    for (double& x : p) x = u(rng);
    return p;
}

}  // namespace

TEST(FastTrig, MatchesLibmOverWideRange) {
    std::mt19937_64 rng(1);
    std::uniform_real_distribution<double> u(-4000.0, 4000.0);
    double worst = 0;
    for (int i = 0; i < 200000; ++i) {
        const double x = i < 1000 ? (i - 500) * M_PI / 4 : u(rng);  // include quadrant boundaries
        double s, c;
        sinCos(x, s, c);
        worst = std::max({worst, std::fabs(s - std::sin(x)), std::fabs(c - std::cos(x))});
    }
    EXPECT_LT(worst, 2e-15);
    double s, c;
    sinCos(1e7, s, c);  // falls back to libm
    EXPECT_NEAR(s, std::sin(1e7), 1e-15);
}

TEST(FilterModel, LosslessFiltersConserveEnergy) {
    std::mt19937_64 rng(42);
    for (int rings = 1; rings <= 12; ++rings) {
        for (int trial = 0; trial < 200; ++trial) {
            const FilterResponse response(randomDesign(rng, rings, 0.0));
            const auto phases = randomPhases(rng, rings);
            const FilterFields f = response.fields(phases.data());
            ASSERT_NEAR(std::norm(f.drop) + std::norm(f.thru), 1.0, 1e-12) << rings << " rings";
            ASSERT_NEAR(response.dropPower(phases.data()), std::norm(f.drop), 1e-13);
        }
    }
}

TEST(FilterModel, LossyFiltersLoseEnergy) {
    std::mt19937_64 rng(7);
    const FilterResponse response(randomDesign(rng, 5, 20.0));
    for (int trial = 0; trial < 100; ++trial) {
        const auto phases = randomPhases(rng, 5);
        const FilterFields f = response.fields(phases.data());
        EXPECT_LT(std::norm(f.drop) + std::norm(f.thru), 1.0);
    }
}

TEST(FilterModel, SingleRingMatchesClosedForm) {
    FilterDesign d = loadDesign("paper5");
    d.kappa = {std::sqrt(0.3), std::sqrt(0.2)};
    d.lossDbPerCm = 35.0;
    const FilterResponse response(d);
    const double a = d.roundTripAmplitude();
    const double t0 = std::sqrt(1 - 0.3), t1 = std::sqrt(1 - 0.2);
    for (double phi = -M_PI; phi <= M_PI; phi += 0.01) {
        const std::complex<double> z = std::polar(1.0, -phi);
        const std::complex<double> den = 1.0 - t0 * t1 * a * z;
        const std::complex<double> thru = (t0 - t1 * a * z) / den;
        const std::complex<double> drop =
            -std::sqrt(0.3 * 0.2) * std::sqrt(a) * std::polar(1.0, -phi / 2) / den;
        const FilterFields f = response.fields(&phi);
        ASSERT_NEAR(std::abs(f.thru - thru), 0.0, 1e-13) << phi;
        ASSERT_NEAR(std::abs(f.drop - drop), 0.0, 1e-13) << phi;
    }
}

TEST(FilterModel, AlignedHalfWidthOfOneRingIsTheClosedForm) {
    // |drop|^2 = k0 k1 a / |1 - g e^{-i phi}|^2 with g = t0 t1 a: half the
    // peak where 1 + g^2 - 2 g cos w = 2 (1 - g)^2.
    FilterDesign d = loadDesign("paper5");
    d.kappa = {std::sqrt(0.3), std::sqrt(0.2)};
    d.lossDbPerCm = 35.0;
    const double g = std::sqrt(1 - 0.3) * std::sqrt(1 - 0.2) * d.roundTripAmplitude();
    const double w = std::acos((1 + g * g - 2 * (1 - g) * (1 - g)) / (2 * g));
    EXPECT_NEAR(FilterResponse(d).alignedHalfWidthRad(0), w, 1e-9);
}

TEST(FilterModel, AlignedDropCurvatureOfOneRingIsTheClosedForm) {
    // |drop|^2 = P / (1 + g^2 - 2 g cos phi): at phi = 0 its second
    // derivative is -2 g P / (1 - g)^4 = -2 g peak / (1 - g)^2.
    FilterDesign d = loadDesign("paper5");
    d.kappa = {std::sqrt(0.3), std::sqrt(0.2)};
    d.lossDbPerCm = 35.0;
    const FilterResponse response(d);
    const double g = std::sqrt(1 - 0.3) * std::sqrt(1 - 0.2) * d.roundTripAmplitude();
    const double expected = -2 * g * response.alignedDropPower() / ((1 - g) * (1 - g));
    EXPECT_NEAR(response.alignedDropCurvature(0, 0), expected, 1e-5 * std::fabs(expected));
}

TEST(FilterModel, AlignedDropCurvaturePredictsTheDropNearAlignment) {
    // peak + 1/2 d'Hd to third order in a small detuning d of every ring
    const FilterResponse response(loadDesign("paper5"));
    const int n = response.ringCount();
    const std::vector<double> d{0.004, -0.003, 0.002, 0.005, -0.001};
    double predicted = response.alignedDropPower();
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            EXPECT_NEAR(response.alignedDropCurvature(i, j), response.alignedDropCurvature(j, i), 1e-9);
            predicted += 0.5 * d[i] * d[j] * response.alignedDropCurvature(i, j);
        }
    const double loss = response.alignedDropPower() - response.dropPower(d);
    EXPECT_GT(loss, 0.0);
    EXPECT_NEAR(response.alignedDropPower() - predicted, loss, 0.01 * loss);
}

TEST(FilterModel, PassFeatureHalfWidthOfOneRingIsTheClosedForm) {
    // |thru|^2 = (t0^2 + (t1 a)^2 - 2 t0 t1 a cos phi) / (1 + g^2 - 2 g cos phi),
    // g = t0 t1 a: halfway between its values at 0 and pi where cos w solves
    // the linear equation below.
    FilterDesign d = loadDesign("paper5");
    d.kappa = {std::sqrt(0.3), std::sqrt(0.2)};
    d.lossDbPerCm = 35.0;
    const double a = d.roundTripAmplitude(), t0 = std::sqrt(1 - 0.3), t1 = std::sqrt(1 - 0.2), g = t0 * t1 * a;
    const double centre = (t0 - t1 * a) * (t0 - t1 * a) / ((1 - g) * (1 - g));
    const double far = (t0 + t1 * a) * (t0 + t1 * a) / ((1 + g) * (1 + g));
    const double half = 0.5 * (centre + far);
    const double w = std::acos((half * (1 + g * g) - t0 * t0 - t1 * t1 * a * a) / (2 * (g * half - t0 * t1 * a)));
    EXPECT_NEAR(FilterResponse(d).passFeatureHalfWidthRad(0), w, 1e-9);
}

TEST(FilterModel, PassFeaturesNarrowDeeperInANarrowBandChain) {
    // The pass meets ring k with the rings before it on resonance and those
    // after off it: inner couplers are weak in a narrow band, so the inner
    // rings' through features are narrower than the first's (paper5: outer
    // kappa^2 0.5, inner 0.04-0.07).
    const FilterResponse response(loadDesign("paper5"));
    const double first = response.passFeatureHalfWidthRad(0);
    for (int ring = 1; ring + 1 < response.ringCount(); ++ring) {
        const double w = response.passFeatureHalfWidthRad(ring);
        EXPECT_GT(w, 0.0) << "ring " << ring;
        EXPECT_LT(w, first) << "ring " << ring;
    }
}

TEST(FilterModel, AlignedHalfWidthsHalveTheDropOfEachRing) {
    const FilterResponse response(loadDesign("paper5"));
    const double peak = response.alignedDropPower();
    for (int ring = 0; ring < response.ringCount(); ++ring) {
        const double w = response.alignedHalfWidthRad(ring);
        ASSERT_GT(w, 0.0);
        ASSERT_LT(w, M_PI);
        std::vector<double> phase(response.ringCount(), 0.0);
        for (double sign : {-1.0, 1.0}) {
            phase[ring] = sign * w;
            EXPECT_NEAR(response.dropPower(phase), 0.5 * peak, 1e-9 * peak) << "ring " << ring;
            phase[ring] = sign * 0.9 * w;
            EXPECT_GT(response.dropPower(phase), 0.5 * peak) << "ring " << ring;
        }
    }
}

TEST(FilterModel, InverseDropIsSinusoidalInEachRingPhase) {
    // 1/|T_D|^2 = A + B cos(phi_i) + C sin(phi_i) with the other rings held:
    // three readings fix A, B, C; every other phase must then be predicted exactly.
    std::mt19937_64 rng(3);
    for (int trial = 0; trial < 20; ++trial) {
        const FilterResponse response(randomDesign(rng, 5, 20.0));
        auto phases = randomPhases(rng, 5);
        for (int ring = 0; ring < 5; ++ring) {
            const double p[3] = {0.0, 2 * M_PI / 3, 4 * M_PI / 3};
            double inv[3];
            for (int k = 0; k < 3; ++k) {
                phases[ring] = p[k];
                inv[k] = 1.0 / response.dropPower(phases.data());
            }
            const double A = (inv[0] + inv[1] + inv[2]) / 3;
            const double B = (2 * inv[0] - inv[1] - inv[2]) / 3;
            const double C = (inv[1] - inv[2]) / std::sqrt(3.0);
            for (double phi = -M_PI; phi < M_PI; phi += 0.37) {
                phases[ring] = phi;
                const double predicted = A + B * std::cos(phi) + C * std::sin(phi);
                const double actual = 1.0 / response.dropPower(phases.data());
                ASSERT_NEAR(predicted / actual, 1.0, 1e-10) << "ring " << ring << " phi " << phi;
            }
        }
    }
}

TEST(FilterModel, PaperDesignFigures) {
    const FilterDesign d = loadDesign("paper5");
    ASSERT_EQ(d.ringCount(), 5);
    const Spectrum s = computeSpectrum(FilterResponse(d), 1547.0, 1553.5, 65001);
    const PassbandMetrics m = measurePassband(s, 1550.24);
    EXPECT_NEAR(m.bw1dbNm, 0.174, 0.003);
    EXPECT_NEAR(m.bw3dbNm, 0.248, 0.003);
    EXPECT_NEAR(m.fsrNm, 2.47, 0.03);
    EXPECT_NEAR(m.centerNm, 1550.24, 0.3);  // neff given to three decimals places the centre only to ~0.2 nm
    EXPECT_NEAR(m.insertionLossDb, -5.36, 0.3);
    EXPECT_LT(m.rippleDb, 1.0);
    EXPECT_GT(m.thruExtinctionDb, 10.0);
}

TEST(FilterModel, TwoRingExampleIsMaximalOnResonance) {
    const FilterResponse response(loadDesign("tworing"));
    const DetuningMap map = computeDetuningMap(response, {0.0, 0.0}, 0, 1, 101);
    Eigen::Index row, col;
    const double best = map.dropPower.maxCoeff(&row, &col);
    EXPECT_NEAR(map.phaseAt(static_cast<int>(row)), 0.0, 1e-12);
    EXPECT_NEAR(map.phaseAt(static_cast<int>(col)), 0.0, 1e-12);
    EXPECT_NEAR(best, response.alignedDropPower(), 1e-15);
    EXPECT_NEAR(best, 1.0, 0.01);  // the paper quotes 0.996 for its normalised map
    // a lossless symmetric design gives a symmetric map
    EXPECT_NEAR((map.dropPower - map.dropPower.transpose()).cwiseAbs().maxCoeff(), 0.0, 1e-12);
}

TEST(Metrics, HoldOnNoisyMeasuredSpectrum) {
    const FilterDesign d = loadDesign("paper5");
    Spectrum s = computeSpectrum(FilterResponse(d), 1547.0, 1553.5, 13001);
    const PassbandMetrics clean = measurePassband(s);
    std::mt19937_64 rng(11);
    std::normal_distribution<double> noise(0.0, 0.02);  // 0.02 dB reading noise
    for (size_t i = 0; i < s.size(); ++i) {
        s.dropDb[i] += noise(rng);
        s.thruDb[i] += noise(rng);
    }
    const PassbandMetrics noisy = measurePassband(s);
    EXPECT_NEAR(noisy.bw3dbNm, clean.bw3dbNm, 0.003);
    EXPECT_NEAR(noisy.bw1dbNm, clean.bw1dbNm, 0.01);
    EXPECT_NEAR(noisy.centerNm, clean.centerNm, 0.002);
    EXPECT_NEAR(noisy.fsrNm, clean.fsrNm, 0.01);
    EXPECT_NEAR(noisy.insertionLossDb, clean.insertionLossDb, 0.1);
}

TEST(Metrics, ReferencePicksTheNearestPassbandAndEdgesOutOfRangeAreNone) {
    const FilterDesign d = loadDesign("paper5");
    const FilterResponse response(d);
    const Spectrum wide = computeSpectrum(response, 1546.0, 1554.0, 16001);
    const PassbandMetrics here = measurePassband(wide, 1550.2);
    const PassbandMetrics next = measurePassband(wide, 1550.2 + 2.47);
    EXPECT_NEAR(next.centerNm - here.centerNm, here.fsrNm, 0.02);
    // a window inside the passband: no band edge, so no bandwidth
    const Spectrum narrow = computeSpectrum(response, here.centerNm - 0.02, here.centerNm + 0.02, 101);
    const PassbandMetrics inside = measurePassband(narrow);
    EXPECT_TRUE(std::isnan(inside.bw3dbNm));
    EXPECT_TRUE(std::isnan(inside.fsrNm));
    EXPECT_TRUE(std::isfinite(inside.insertionLossDb));
}

TEST(Spectrum, ExtraPhaseShiftsThePassband) {
    const FilterDesign d = loadDesign("paper5");
    const FilterResponse response(d);
    const Spectrum base = computeSpectrum(response, 1547.0, 1553.5, 13001);
    // heating (+dphi on every ring) red-shifts the passband by dphi/(2 pi) FSR
    const Spectrum shifted = computeSpectrum(response, 1547.0, 1553.5, 13001, std::vector<double>(5, 0.5));
    const double shift = measurePassband(shifted).centerNm - measurePassband(base).centerNm;
    EXPECT_NEAR(shift, 0.5 / (2 * M_PI) * measurePassband(base).fsrNm, 0.01);
}

TEST(Spectrum, CsvRoundTrip) {
    const Spectrum s = computeSpectrum(FilterResponse(loadDesign("tworing")), 1549, 1551, 101);
    const std::string path = ::testing::TempDir() + "/ringalign_spectrum.csv";
    writeSpectrumCsv(s, path);
    const Spectrum back = readSpectrumCsv(path);
    ASSERT_EQ(back.size(), s.size());
    for (size_t i = 0; i < s.size(); ++i) {
        EXPECT_NEAR(back.wavelengthNm[i], s.wavelengthNm[i], 1e-6);
        EXPECT_NEAR(back.dropDb[i], s.dropDb[i], 1e-6);
    }
    std::ofstream(path) << "wavelength_nm,drop_db,thru_db\n1550,-3,x\n";
    try {
        readSpectrumCsv(path);
        FAIL() << "malformed CSV accepted";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("line 2"), std::string::npos) << e.what();
    }
}

namespace {
std::string errorOf(const std::string& json) {
    try {
        designFromJson(json, "test.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}
}  // namespace

TEST(DesignFile, ErrorsNameTheField) {
    const std::string ok =
        R"({"kappa":[0.7,0.3,0.7],"ring_length_um":100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})";
    EXPECT_EQ(errorOf(ok), "");
    EXPECT_NE(errorOf(R"({"kappa":[0.7,1.2,0.7],"ring_length_um":100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'kappa'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7,0,0.7],"ring_length_um":100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'kappa'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7,0.3,0.7],"ring_length_um":-100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'ring_length_um'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7,0.3,0.7],"ring_count":3,"ring_length_um":100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'ring_count'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7],"ring_length_um":100,"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'kappa'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7,0.3,0.7],"ring_length_um":100,"neff":"x","ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("'neff'"), std::string::npos);
    EXPECT_NE(errorOf(R"({"kappa":[0.7,0.3,0.7],"neff":2.5,"ng":3.7,"lambda0_nm":1550,"loss_db_per_cm":2})")
                  .find("missing field 'ring_length_um'"), std::string::npos);
    EXPECT_NE(errorOf("{\"kappa\": [0.7, ").find("not valid JSON"), std::string::npos);
    EXPECT_NE(errorOf("[1,2]").find("JSON object"), std::string::npos);
}

TEST(DesignFile, BuiltinsRoundTrip) {
    for (const std::string& name : builtinDesignNames()) {
        const FilterDesign d = loadDesign(name);
        const FilterDesign back = designFromJson(designToJson(d));
        EXPECT_EQ(back.kappa, d.kappa);
        EXPECT_EQ(back.ringLengthUm, d.ringLengthUm);
        EXPECT_EQ(back.name, name);
    }
    const FilterDesign two = loadDesign("tworing");
    EXPECT_EQ(two.ringCount(), 2);
    EXPECT_NEAR(two.kappa[1] * two.kappa[1], 0.1, 1e-12);
    EXPECT_EQ(two.lossDbPerCm, 0.0);
    EXPECT_THROW(loadDesign("/nonexistent/design.json"), InputError);
}
