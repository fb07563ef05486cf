#include "random_design.hpp"

#include <cmath>
#include <random>

#include "error.hpp"

namespace ringalign {

void RandomDesignRanges::validate() const {
    auto fail = [](const std::string& what) { throw InputError("random designs: " + what); };
    if (minRings < 1 || maxRings > 16 || minRings > maxRings)
        fail("rings must be a range within 1-16, is " + std::to_string(minRings) + "-" + std::to_string(maxRings));
    if (!(chebyshevFraction >= 0 && chebyshevFraction <= 1)) fail("the Chebyshev fraction must be in [0, 1]");
    if (!(minRippleDb > 0 && minRippleDb <= maxRippleDb && maxRippleDb <= 0.9))
        fail("the ripple range must lie in (0, 0.9] dB");
    if (!(minBandwidthFraction > 0 && minBandwidthFraction <= maxBandwidthFraction && maxBandwidthFraction < 0.5))
        fail("the bandwidth range must lie in (0, 0.5) of the FSR");
    if (!(minFsrNm > 0 && minFsrNm <= maxFsrNm && std::isfinite(maxFsrNm))) fail("the FSR range must be positive");
    if (!(minLossDbPerCm > 0 && minLossDbPerCm <= maxLossDbPerCm && maxLossDbPerCm <= 1000))
        fail("the loss range must lie in (0, 1000] dB/cm");
}

namespace {

double logUniform(std::mt19937_64& rng, double lo, double hi) {
    if (lo == hi) return lo;
    return std::exp(std::uniform_real_distribution<double>(std::log(lo), std::log(hi))(rng));
}

DesignSpec drawSpec(std::mt19937_64& rng, const RandomDesignRanges& r, int rings) {
    DesignSpec s;
    s.rings = rings;
    const bool chebyshev = std::uniform_real_distribution<double>(0, 1)(rng) < r.chebyshevFraction;
    s.response = chebyshev ? ResponseShape::Chebyshev : ResponseShape::Butterworth;
    const double ripple = logUniform(rng, r.minRippleDb, r.maxRippleDb);  // drawn always: one stream shape
    s.rippleDb = chebyshev ? ripple : 0.0;
    s.fsrNm = logUniform(rng, r.minFsrNm, r.maxFsrNm);
    s.bandwidth3dbNm = s.fsrNm * logUniform(rng, r.minBandwidthFraction, r.maxBandwidthFraction);
    s.lossDbPerCm = logUniform(rng, r.minLossDbPerCm, r.maxLossDbPerCm);
    return s;
}

}  // namespace

RandomDesign randomDesign(std::uint64_t seed, const RandomDesignRanges& ranges) {
    ranges.validate();
    std::mt19937_64 rng(seed);
    const int rings = std::uniform_int_distribution<int>(ranges.minRings, ranges.maxRings)(rng);
    const std::string name = "random-" + std::to_string(seed);
    constexpr int maxDraws = 200;
    for (int draw = 1; draw <= maxDraws; ++draw) {
        RandomDesign d;
        d.spec = drawSpec(rng, ranges, rings);
        d.spec.name = name;
        const SynthesisResult r = synthesizeDesign(d.spec);
        if (!r.met || !(r.achieved.insertionLossDb >= ranges.minInsertionLossDb)) continue;
        d.design = r.design;
        d.achieved = r.achieved;
        // flat: no ripple to speak of and all rings on resonance a strict maximum
        const bool ripple = d.spec.response == ResponseShape::Chebyshev && d.spec.rippleDb > ranges.flatRippleDb;
        d.flat = !ripple && alignedDropCurvatures(d.design).back() < 0;
        // a Butterworth design whose centre is a saddle is no Butterworth design to align
        if (d.spec.response == ResponseShape::Butterworth && !d.flat) continue;
        d.draws = draw;
        return d;
    }
    throw InputError("random designs: no " + std::to_string(rings) + "-ring specification drawn from seed " +
                     std::to_string(seed) + " could be met in " + std::to_string(maxDraws) + " draws");
}

RandomDesign randomDesign(std::uint64_t seed, int minRings, int maxRings) {
    RandomDesignRanges ranges;
    ranges.minRings = minRings;
    ranges.maxRings = maxRings;
    return randomDesign(seed, ranges);
}

}  // namespace ringalign
