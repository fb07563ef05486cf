// The simulated chip: JSON, generation, heater physics, clamping, detector noise.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "chip.hpp"
#include "chip_station.hpp"
#include "error.hpp"
#include "metrics.hpp"

using namespace ringalign;

namespace {

FilterDesign paper5() { return loadDesign("paper5"); }

std::string messageOf(const std::string& text) {
    try {
        chipFromJson(text, "test.json");
    } catch (const InputError& e) {
        return e.what();
    }
    return "";
}

// A chip whose rings are all on resonance at `wavelengthNm` with the heaters off.
ChipSpec alignedAtZero(double wavelengthNm) {
    ChipSpec c = randomChip(5, paper5());
    const double base = c.design.roundTripPhaseRad(wavelengthNm);
    for (double& p : c.phaseOffsetRad) p = -base;
    return c;
}

double median(std::vector<double> v) {
    std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
    return v[v.size() / 2];
}

}  // namespace

TEST(Chip, JsonRoundTripIsEqual) {
    const ChipSpec a = randomChip(1234, paper5());
    const std::string text = chipToJson(a);
    const ChipSpec b = chipFromJson(text, "round-trip");
    EXPECT_EQ(chipToJson(b), text);
    EXPECT_EQ(b.design.kappa, a.design.kappa);
    EXPECT_EQ(b.phaseOffsetRad, a.phaseOffsetRad);
    EXPECT_EQ(b.v2piV, a.v2piV);
    EXPECT_TRUE(b.crosstalk == a.crosstalk);
    EXPECT_EQ(b.detector.transimpedanceOhm, a.detector.transimpedanceOhm);
    // and it computes the same physics
    const std::vector<double> codes{10, 200, 45, 0, 255};
    EXPECT_EQ(SimulatedChip(a).idealReading(1550.3, codes).drop, SimulatedChip(b).idealReading(1550.3, codes).drop);
}

TEST(Chip, JsonUsesDesignKeys) {
    const auto doc = nlohmann::json::parse(chipToJson(demoDie("C")));
    for (const char* key : {"kappa", "ring_length_um", "neff", "ng", "lambda0_nm", "loss_db_per_cm",
                            "phase_offset_rad", "v2pi_v", "crosstalk", "dac_bits", "v_max"})
        EXPECT_TRUE(doc.contains(key)) << key;
}

TEST(Chip, BadFilesNameTheField) {
    auto doc = nlohmann::json::parse(chipToJson(randomChip(7, paper5())));
    EXPECT_NE(messageOf("{not json").find("not valid JSON"), std::string::npos);

    auto without = doc;
    without.erase("v2pi_v");
    EXPECT_NE(messageOf(without.dump()).find("'v2pi_v'"), std::string::npos);

    auto shortOffsets = doc;
    shortOffsets["phase_offset_rad"] = {0.1, 0.2};
    EXPECT_NE(messageOf(shortOffsets.dump()).find("'phase_offset_rad'"), std::string::npos);

    auto diagonal = doc;
    diagonal["crosstalk"][2][2] = 0.5;
    EXPECT_NE(messageOf(diagonal.dump()).find("'crosstalk'"), std::string::npos);

    auto text = doc;
    text["dac_bits"] = "eight";
    EXPECT_NE(messageOf(text.dump()).find("'dac_bits'"), std::string::npos);

    auto limit = doc;
    limit["voltage_limit_v"] = 5.0;
    EXPECT_NE(messageOf(limit.dump()).find("'voltage_limit_v'"), std::string::npos);

    auto gain = doc;
    gain["detector"]["samples_per_read"] = 0;
    EXPECT_NE(messageOf(gain.dump()).find("samples_per_read"), std::string::npos);

    auto kappa = doc;
    kappa["kappa"][1] = 1.5;
    EXPECT_NE(messageOf(kappa.dump()).find("'kappa'"), std::string::npos);
    EXPECT_NE(messageOf(kappa.dump()).find("test.json"), std::string::npos);
}

TEST(Chip, SeedIsReproducible) {
    EXPECT_EQ(chipToJson(randomChip(99, paper5())), chipToJson(randomChip(99, paper5())));
    EXPECT_NE(chipToJson(randomChip(99, paper5())), chipToJson(randomChip(100, paper5())));
    EXPECT_EQ(chipToJson(demoDie("B")), chipToJson(demoDie("B")));
    EXPECT_THROW(demoDie("E"), InputError);
}

TEST(Chip, EveryRingTunesOverAnFsrPlusItsCrosstalk) {
    for (std::uint64_t seed = 0; seed < 300; ++seed) {
        const ChipSpec spec = randomChip(seed, paper5());
        const SimulatedChip chip(spec);
        const int n = spec.ringCount();
        const std::vector<double> off(n, 0.0), before = chip.extraPhaseRad(off);
        for (int i = 0; i < n; ++i) {
            std::vector<double> full(n, 0.0);
            full[i] = spec.codeMax();
            const double range = chip.extraPhaseRad(full)[i] - before[i];
            double neighbours = 0;
            for (int j = 0; j < n; ++j)
                if (j != i) neighbours += spec.crosstalk(i, j);
            ASSERT_GE(range, 2 * M_PI * (1 + neighbours)) << "seed " << seed << " ring " << i;
        }
    }
}

TEST(Chip, HeaterPhaseGrowsWithPowerAndHeatsNeighbours) {
    const ChipSpec spec = randomChip(3, paper5());
    const SimulatedChip chip(spec);
    const std::vector<double> off(5, 0.0), base = chip.extraPhaseRad(off);
    auto shift = [&](double code, int ring) {
        std::vector<double> codes(5, 0.0);
        codes[2] = code;
        return chip.extraPhaseRad(codes)[ring] - base[ring];
    };
    // V^2: code 100 gives (100/200)^2 of code 200's shift
    EXPECT_NEAR(shift(100, 2) / shift(200, 2), 0.25, 1e-12);
    const double v = spec.vMax * 200 / spec.codeMax();
    EXPECT_NEAR(shift(200, 2), 2 * M_PI * std::pow(v / spec.v2piV[2], 2), 1e-12);
    // the neighbours get crosstalk[i][2] of it, rings further away less
    EXPECT_NEAR(shift(200, 1), spec.crosstalk(1, 2) * shift(200, 2), 1e-12);
    EXPECT_NEAR(shift(200, 3), spec.crosstalk(3, 2) * shift(200, 2), 1e-12);
    EXPECT_GT(shift(200, 1), shift(200, 0));
    EXPECT_GT(shift(200, 0), 0.0);
}

TEST(Chip, NearestNeighbourCrosstalkIsSetAndTheRangeKeptToSpare) {
    for (double fraction : {0.0, 0.3, 0.5}) {
        const ChipSpec before = randomChip(8, paper5());
        ChipSpec after = before;
        setNearestNeighbourCrosstalk(after, fraction);
        const int n = after.ringCount();
        for (int i = 0; i < n; ++i) {
            double neighboursBefore = 0, neighboursAfter = 0;
            for (int j = 0; j < n; ++j) {
                if (i == j) {
                    EXPECT_EQ(after.crosstalk(i, j), 1.0);
                    continue;
                }
                EXPECT_NEAR(after.crosstalk(i, j), std::pow(fraction, std::abs(i - j)), 1e-15) << i << "," << j;
                neighboursBefore += before.crosstalk(i, j);
                neighboursAfter += after.crosstalk(i, j);
            }
            // the full range's phase over (one FSR plus the neighbours' share) is what it was
            const auto periods = [&](const ChipSpec& c) { return std::pow(c.vMax / c.v2piV[i], 2); };
            EXPECT_NEAR(periods(after) / (1 + neighboursAfter), periods(before) / (1 + neighboursBefore), 1e-12);
        }
        // nothing else moves
        EXPECT_EQ(after.phaseOffsetRad, before.phaseOffsetRad);
        EXPECT_EQ(after.design.kappa, before.design.kappa);
    }
    ChipSpec chip = randomChip(8, paper5());
    EXPECT_THROW(setNearestNeighbourCrosstalk(chip, 1.0), InputError);
    EXPECT_THROW(setNearestNeighbourCrosstalk(chip, -0.1), InputError);
}

TEST(Chip, CodesAreClampedToRangeAndVoltageLimit) {
    ChipSpec spec = randomChip(11, paper5());
    SimulatedChip chip(spec);
    EXPECT_EQ(chip.clampCode(0, -5), 0);
    EXPECT_EQ(chip.clampCode(0, 300), 255);
    EXPECT_EQ(chip.clampCode(0, 17.4), 17);
    EXPECT_EQ(chip.clampCode(0, std::nan("")), 0);

    spec.voltageLimitV = 1.5;
    ChipStation station(spec, 1550.0);
    station.setCodes({255, 1e9, 127, 128, -1e9});
    for (double c : station.codes()) EXPECT_LE(c, 127);
    for (double v : station.voltagesV()) EXPECT_LE(v, 1.5 + 1e-12);
    // what reaches the physics is the clamped code: asking for more changes nothing
    const std::vector<double> asked{255, 255, 255, 255, 255}, limit{127, 127, 127, 127, 127};
    EXPECT_EQ(station.simulatedChip()->extraPhaseRad(asked), station.simulatedChip()->extraPhaseRad(limit));
    station.setVoltageLimitV(0.6);
    for (double v : station.voltagesV()) EXPECT_LE(v, 0.6 + 1e-12);
}

TEST(Chip, NoiseIsOneThousandthOfTheAlignedPeakPerSample) {
    const double wl = 1550.0;
    ChipSpec spec = alignedAtZero(wl);
    spec.detector.samplesPerRead = 1;
    SimulatedChip chip(spec, 42);
    const std::vector<double> off(5, 0.0);
    const double peak = chip.idealReading(wl, off).drop;
    EXPECT_NEAR(peak, chip.alignedDropReadingV(), 1e-9 * peak);
    // the aligned peak sits well inside the ADC range
    EXPECT_GT(peak, 0.5 * spec.detector.adcFullScaleV);
    EXPECT_LT(peak, 0.8 * spec.detector.adcFullScaleV);
    double sum = 0, sum2 = 0;
    const int n = 20000;
    for (int k = 0; k < n; ++k) {
        const double r = chip.read(wl, off).drop;
        sum += r;
        sum2 += r * r;
    }
    const double mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
    EXPECT_NEAR(mean, peak, 0.2 * sd);
    EXPECT_NEAR(sd, 0.001 * peak, 0.1 * 0.001 * peak);

    // averaging 16 samples divides it by 4
    spec.detector.samplesPerRead = 16;
    SimulatedChip averaged(spec, 43);
    sum = sum2 = 0;
    for (int k = 0; k < 4000; ++k) {
        const double r = averaged.read(wl, off).drop;
        sum += r;
        sum2 += r * r;
    }
    const double sd16 = std::sqrt(sum2 / 4000 - std::pow(sum / 4000, 2));
    EXPECT_NEAR(sd16, 0.00025 * peak, 0.15 * 0.00025 * peak);
    // the through port, off resonance, does not saturate
    EXPECT_LT(chip.idealReading(wl + 1.0, off).thru, spec.detector.adcFullScaleV);
}

TEST(Chip, RandomDetuningBuriesTheDropInNoise) {
    // Uniform random phases put the drop at the reference ~55 dB
    // below the aligned peak (median); the best point of a whole one-ring
    // sweep ~43 dB below, under one read's noise.
    const FilterResponse response(paper5());
    const double peak = response.alignedDropPower();
    std::mt19937_64 rng(8);
    std::uniform_real_distribution<double> u(-M_PI, M_PI);
    std::vector<double> atReference, bestOfSweep;
    for (int trial = 0; trial < 1000; ++trial) {
        std::vector<double> phi(5);
        for (double& p : phi) p = u(rng);
        atReference.push_back(powerToDb(response.dropPower(phi) / peak));
        double best = 0;
        for (int k = 0; k < 256; ++k) {
            phi[0] = 2 * M_PI * k / 256;
            best = std::max(best, response.dropPower(phi));
        }
        bestOfSweep.push_back(powerToDb(best / peak));
    }
    EXPECT_NEAR(median(atReference), -55, 4);
    EXPECT_NEAR(median(bestOfSweep), -43, 4);
    const double readNoiseDb = powerToDb(0.001 / 4);  // one 16-sample read's sigma, relative to the peak
    EXPECT_LT(median(bestOfSweep), readNoiseDb);
}

TEST(Chip, DemoDiesLookLikeThePaper) {
    const char* names[] = {"A", "B", "C", "D"};
    for (int d = 0; d < 4; ++d) {
        const ChipSpec spec = demoDie(names[d]);
        const SimulatedChip chip(spec);
        const std::vector<double> off(5, 0.0);
        const double fsr = spec.design.fsrEstimateNm();
        // Fig. 12(a): best drop 9-19 dB below the input, no clear passband
        const Spectrum before = chip.spectrum(1546, 1554, 8001, off);
        const double best = *std::max_element(before.dropDb.begin(), before.dropDb.end());
        EXPECT_GT(best, -19.5) << names[d];
        EXPECT_LT(best, -8.5) << names[d];
        // aligned (every ring on resonance): Table I
        FilterResponse aligned(spec.design);
        const PassbandMetrics m = measurePassband(computeSpectrum(aligned, 1547, 1553, 6001), 1550);
        EXPECT_GT(m.insertionLossDb, -5.8) << names[d];
        EXPECT_LT(m.insertionLossDb, -1.6) << names[d];
        EXPECT_GT(m.bw1dbNm, 0.10) << names[d];
        EXPECT_LT(m.bw1dbNm, 0.19) << names[d];
        EXPECT_NEAR(m.fsrNm, 2.315, 0.035) << names[d];
        EXPECT_NEAR(fsr, m.fsrNm, 0.02);
    }
}
