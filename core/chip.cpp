#include "chip.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"
#include "fast_trig.hpp"
#include "json_fields.hpp"

namespace ringalign {

using namespace json_fields;

namespace {

// Round-trip field transmission per ring from the design's uniform loss.
std::vector<double> ringAmplitudes(const FilterDesign& design) {
    return std::vector<double>(std::max(design.ringCount(), 0), design.roundTripAmplitude());
}

double opticalToDetector(const DetectorChain& d) {
    // input power reaching the photodiode per unit transmission, times responsivity: amps
    return d.laserPowerMw * 1e-3 * d.tapFraction * std::pow(10.0, -d.couplerLossDb / 10.0) * d.responsivityAPerW;
}

}  // namespace

double DetectorChain::dropVoltsPerTransmission() const { return opticalToDetector(*this) * transimpedanceOhm; }
double DetectorChain::thruVoltsPerTransmission() const {
    return opticalToDetector(*this) * thruTransimpedanceOhm;
}

// ---------------------------------------------------------------- validation

void validateDetector(const DetectorChain& d, const std::string& where) {
    auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
    if (!(d.tapFraction > 0 && d.tapFraction <= 1)) fail("field 'detector.tap_fraction' must be in (0, 1]");
    if (!(d.laserPowerMw > 0 && std::isfinite(d.laserPowerMw)))
        fail("field 'detector.laser_power_mw' must be positive");
    if (!(d.couplerLossDb >= 0 && std::isfinite(d.couplerLossDb)))
        fail("field 'detector.coupler_loss_db' must be zero or positive");
    if (!(d.responsivityAPerW > 0 && std::isfinite(d.responsivityAPerW)))
        fail("field 'detector.responsivity_a_per_w' must be positive");
    if (!(d.transimpedanceOhm > 0 && std::isfinite(d.transimpedanceOhm)))
        fail("field 'detector.drop_transimpedance_ohm' must be positive");
    if (!(d.thruTransimpedanceOhm > 0 && std::isfinite(d.thruTransimpedanceOhm)))
        fail("field 'detector.thru_transimpedance_ohm' must be positive");
    if (d.adcBits < 1 || d.adcBits > 24) fail("field 'detector.adc_bits' must be between 1 and 24");
    if (!(d.adcFullScaleV > 0 && std::isfinite(d.adcFullScaleV)))
        fail("field 'detector.adc_full_scale_v' must be positive");
    if (d.samplesPerRead < 1 || d.samplesPerRead > 1 << 20)
        fail("field 'detector.samples_per_read' must be between 1 and 1048576");
    if (!(d.noiseFraction >= 0 && d.noiseFraction < 1)) fail("field 'detector.noise_fraction' must be in [0, 1)");
}

void ChipSpec::validate() const {
    const std::string where = name.empty() ? std::string("chip") : "chip '" + name + "'";
    design.validate();
    const int n = ringCount();
    auto fail = [&](const std::string& what) { throw InputError(where + ": " + what); };
    if (static_cast<int>(phaseOffsetRad.size()) != n)
        fail("field 'phase_offset_rad' needs " + std::to_string(n) + " entries (one per ring), has " +
             std::to_string(phaseOffsetRad.size()));
    for (double p : phaseOffsetRad)
        if (!std::isfinite(p)) fail("field 'phase_offset_rad' must hold finite numbers");
    if (static_cast<int>(v2piV.size()) != n)
        fail("field 'v2pi_v' needs " + std::to_string(n) + " entries (one per ring), has " +
             std::to_string(v2piV.size()));
    for (double v : v2piV)
        if (!(v > 0 && std::isfinite(v))) fail("field 'v2pi_v' entries must be positive volts");
    if (crosstalk.rows() != n || crosstalk.cols() != n)
        fail("field 'crosstalk' must be " + std::to_string(n) + " x " + std::to_string(n));
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const double x = crosstalk(i, j);
            if (i == j && std::fabs(x - 1.0) > 1e-12) fail("field 'crosstalk' must have 1 on its diagonal");
            if (!(x >= 0 && x <= 1)) fail("field 'crosstalk' entries must be in [0, 1]");
        }
    if (dacBits < 1 || dacBits > 24) fail("field 'dac_bits' must be between 1 and 24");
    if (!(vMax > 0 && std::isfinite(vMax))) fail("field 'v_max' must be positive");
    if (!(voltageLimitV >= 0 && voltageLimitV <= vMax))
        fail("field 'voltage_limit_v' must be between 0 and v_max");
    validateDetector(detector, where);
    if (!thermoOpticNmPerK.empty() && static_cast<int>(thermoOpticNmPerK.size()) != n)
        fail("field 'thermo_optic_nm_per_k' needs " + std::to_string(n) + " entries (one per ring), has " +
             std::to_string(thermoOpticNmPerK.size()));
    for (double k : thermoOpticNmPerK)
        if (!(std::isfinite(k) && std::fabs(k) < 10))
            fail("field 'thermo_optic_nm_per_k' entries must be finite nm/K (silicon: about 0.08)");
}

std::vector<double> defaultThermoOpticNmPerK(const ChipSpec& chip) {
    std::uint64_t hash = 1469598103934665603ull;  // FNV-1a of the name and the ring count
    for (unsigned char ch : chip.name + "/" + std::to_string(chip.ringCount())) hash = (hash ^ ch) * 1099511628211ull;
    std::mt19937_64 rng(hash);
    std::uniform_real_distribution<double> spread(-kThermoOpticSpread, kThermoOpticSpread);
    std::vector<double> k(std::max(chip.ringCount(), 0));
    for (double& x : k) x = kThermoOpticNmPerK * (1.0 + spread(rng));
    return k;
}

// ---------------------------------------------------------------- JSON

json detectorToJson(const DetectorChain& k) {
    return {{"tap_fraction", k.tapFraction},
            {"laser_power_mw", k.laserPowerMw},
            {"coupler_loss_db", k.couplerLossDb},
            {"responsivity_a_per_w", k.responsivityAPerW},
            {"drop_transimpedance_ohm", k.transimpedanceOhm},
            {"thru_transimpedance_ohm", k.thruTransimpedanceOhm},
            {"adc_bits", k.adcBits},
            {"adc_full_scale_v", k.adcFullScaleV},
            {"samples_per_read", k.samplesPerRead},
            {"noise_fraction", k.noiseFraction}};
}

DetectorChain detectorFromJson(const json& d, const DetectorChain& base, const std::string& o) {
    if (!d.is_object()) throw InputError(o + " must be an object");
    DetectorChain k = base;
    k.tapFraction = numberOr(d, "tap_fraction", k.tapFraction, o);
    k.laserPowerMw = numberOr(d, "laser_power_mw", k.laserPowerMw, o);
    k.couplerLossDb = numberOr(d, "coupler_loss_db", k.couplerLossDb, o);
    k.responsivityAPerW = numberOr(d, "responsivity_a_per_w", k.responsivityAPerW, o);
    k.transimpedanceOhm = numberOr(d, "drop_transimpedance_ohm", k.transimpedanceOhm, o);
    k.thruTransimpedanceOhm = numberOr(d, "thru_transimpedance_ohm", k.thruTransimpedanceOhm, o);
    if (d.contains("adc_bits")) k.adcBits = integer(d, "adc_bits", o);
    k.adcFullScaleV = numberOr(d, "adc_full_scale_v", k.adcFullScaleV, o);
    if (d.contains("samples_per_read")) k.samplesPerRead = integer(d, "samples_per_read", o);
    k.noiseFraction = numberOr(d, "noise_fraction", k.noiseFraction, o);
    return k;
}

ChipSpec chipFromJson(const std::string& jsonText, const std::string& origin) {
    const json doc = parse(jsonText, origin);
    if (!doc.is_object()) throw InputError(origin + ": expected a JSON object");
    ChipSpec c;
    c.design = designFromJson(jsonText, origin);  // kappa .. loss_db_per_cm, with their checks
    c.name = c.design.name;
    const int n = c.design.ringCount();
    c.phaseOffsetRad = numbers(doc, "phase_offset_rad", origin);
    c.v2piV = numbers(doc, "v2pi_v", origin);
    const json& xt = require(doc, "crosstalk", origin);
    if (!xt.is_array() || static_cast<int>(xt.size()) != n)
        throw InputError(origin + ": field 'crosstalk' must be an array of " + std::to_string(n) + " rows");
    c.crosstalk.resize(n, n);
    for (int i = 0; i < n; ++i) {
        const json& row = xt[i];
        if (!row.is_array() || static_cast<int>(row.size()) != n)
            throw InputError(origin + ": field 'crosstalk' row " + std::to_string(i) + " must hold " +
                             std::to_string(n) + " numbers");
        for (int j = 0; j < n; ++j) {
            if (!row[j].is_number())
                throw InputError(origin + ": field 'crosstalk' row " + std::to_string(i) + " must hold only numbers");
            c.crosstalk(i, j) = row[j].get<double>();
        }
    }
    c.dacBits = integer(doc, "dac_bits", origin);
    c.vMax = number(doc, "v_max", origin);
    c.voltageLimitV = numberOr(doc, "voltage_limit_v", c.vMax, origin);
    if (doc.contains("detector")) c.detector = detectorFromJson(doc["detector"], c.detector, origin + ": field 'detector'");
    if (doc.contains("thermo_optic_nm_per_k")) c.thermoOpticNmPerK = numbers(doc, "thermo_optic_nm_per_k", origin);
    try {
        c.validate();
    } catch (const InputError& e) {
        throw InputError(origin + ": " + e.what());
    }
    return c;
}

std::string chipToJson(const ChipSpec& c, int indent) {
    json doc = json::parse(designToJson(c.design));
    if (!c.name.empty()) doc["name"] = c.name;
    doc["phase_offset_rad"] = c.phaseOffsetRad;
    doc["v2pi_v"] = c.v2piV;
    json rows = json::array();
    for (int i = 0; i < c.crosstalk.rows(); ++i) {
        json row = json::array();
        for (int j = 0; j < c.crosstalk.cols(); ++j) row.push_back(c.crosstalk(i, j));
        rows.push_back(row);
    }
    doc["crosstalk"] = rows;
    doc["dac_bits"] = c.dacBits;
    doc["v_max"] = c.vMax;
    doc["voltage_limit_v"] = c.voltageLimitV;
    doc["thermo_optic_nm_per_k"] = c.thermoOpticNmPerK.empty() ? defaultThermoOpticNmPerK(c) : c.thermoOpticNmPerK;
    doc["detector"] = detectorToJson(c.detector);
    return doc.dump(indent);
}

// ---------------------------------------------------------------- chip generation

namespace {

// What a generated chip is made from, besides its random offsets.
struct ChipRecipe {
    double innerKappaScale = 1.0;   // wafer-level gap variation of the inter-ring couplers
    double outerKappaScale = 1.0;   // bus couplers
    double kappaJitter = 0.03;      // per-coupler relative spread
    double lossDbPerCm = 20.0;
    double ngScale = 1.0;
};

double uniform(std::mt19937_64& rng, double lo, double hi) {
    return std::uniform_real_distribution<double>(lo, hi)(rng);
}

// Sets the TIA gains so the aligned peak drop sits at 2/3 of the ADC range
// and the through port at full transmission also at 2/3: neither saturates.
void fitDetectorGains(ChipSpec& chip) {
    DetectorChain& d = chip.detector;
    const double target = d.adcFullScaleV * 2.0 / 3.0;
    const double ampsPerTransmission = opticalToDetector(d);
    const double aligned = FilterResponse(chip.design).alignedDropPower();
    d.transimpedanceOhm = target / (ampsPerTransmission * aligned);
    d.thruTransimpedanceOhm = target / ampsPerTransmission;
}

ChipSpec makeChip(const std::string& name, const FilterDesign& base, const ChipRecipe& recipe,
                  std::mt19937_64& rng) {
    ChipSpec c;
    c.name = name;
    c.design = base;
    c.design.name = name;
    const int n = base.ringCount();
    for (int k = 0; k <= n; ++k) {
        const bool outer = k == 0 || k == n;
        const double scale = (outer ? recipe.outerKappaScale : recipe.innerKappaScale) *
                             (1.0 + recipe.kappaJitter * uniform(rng, -1.0, 1.0));
        c.design.kappa[k] = std::clamp(base.kappa[k] * scale, 0.01, 0.99);
    }
    c.design.lossDbPerCm = recipe.lossDbPerCm;
    c.design.ng = base.ng * recipe.ngScale;
    // Fabrication offsets: anywhere in the period, as the paper's dies.
    c.phaseOffsetRad.resize(n);
    for (double& p : c.phaseOffsetRad) p = uniform(rng, -M_PI, M_PI);
    // Thermal crosstalk, a little (rings with isolation): a neighbour's heater moves a
    // ring by 2-5 % of what it does to its own ring, the next one over 0.2-1 %.
    c.crosstalk = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
            const int distance = std::abs(i - j);
            if (distance == 1) c.crosstalk(i, j) = uniform(rng, 0.02, 0.05);
            if (distance == 2) c.crosstalk(i, j) = uniform(rng, 0.002, 0.01);
        }
    // Heater efficiency: the full voltage range covers one FSR plus what the
    // neighbours add to this ring, with 5-30 % to spare.
    c.dacBits = 8;
    c.vMax = 3.0;
    c.voltageLimitV = c.vMax;
    c.v2piV.resize(n);
    for (int i = 0; i < n; ++i) {
        double neighbours = 0;
        for (int j = 0; j < n; ++j)
            if (j != i) neighbours += c.crosstalk(i, j);
        const double periods = (1.0 + neighbours) * uniform(rng, 1.05, 1.30);
        c.v2piV[i] = c.vMax / std::sqrt(periods);
    }
    fitDetectorGains(c);
    // drawn last, so every other property is what it was before chips had them
    c.thermoOpticNmPerK.resize(n);
    for (double& k : c.thermoOpticNmPerK)
        k = kThermoOpticNmPerK * (1.0 + uniform(rng, -kThermoOpticSpread, kThermoOpticSpread));
    c.validate();
    return c;
}

// Best drop transmission (dB) over one FSR around the design's lambda0, heaters off.
double initialBestDropDb(const ChipSpec& chip) {
    const SimulatedChip sim(chip);
    const double fsr = chip.design.fsrEstimateNm();
    const std::vector<double> off(chip.ringCount(), 0.0);
    const Spectrum s = sim.spectrum(chip.design.lambda0Nm - fsr / 2, chip.design.lambda0Nm + fsr / 2, 2001, off);
    return *std::max_element(s.dropDb.begin(), s.dropDb.end());
}

}  // namespace

ChipSpec randomChip(std::uint64_t seed, const FilterDesign& design) {
    design.validate();
    std::mt19937_64 rng(seed);
    ChipRecipe r;
    // spans the paper's four dies and the design itself
    r.innerKappaScale = uniform(rng, 0.75, 1.05);
    r.outerKappaScale = uniform(rng, 0.97, 1.03);
    // the design's own loss, spread as the paper's dies were about paper5's 20 dB/cm (5-22)
    r.lossDbPerCm = design.lossDbPerCm * uniform(rng, 0.25, 1.1);
    r.ngScale = uniform(rng, 0.995, 1.005);
    return makeChip("seed-" + std::to_string(seed), design, r, rng);
}

void setNearestNeighbourCrosstalk(ChipSpec& chip, double nearestFraction) {
    if (!(nearestFraction >= 0 && nearestFraction < 1))
        throw InputError("crosstalk: the nearest-neighbour fraction must be in [0, 1), got " +
                         std::to_string(nearestFraction));
    const int n = chip.ringCount();
    auto neighboursOf = [&](int i) {  // what the other heaters add to ring i, in units of its own
        double sum = 0;
        for (int j = 0; j < n; ++j)
            if (j != i) sum += chip.crosstalk(i, j);
        return sum;
    };
    std::vector<double> before(n);
    for (int i = 0; i < n; ++i) before[i] = neighboursOf(i);
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            if (i != j) chip.crosstalk(i, j) = std::pow(nearestFraction, std::abs(i - j));
    // phase ~ (V / V2pi)^2: the full range's periods scale as 1 / V2pi^2
    for (int i = 0; i < n; ++i) chip.v2piV[i] *= std::sqrt((1.0 + before[i]) / (1.0 + neighboursOf(i)));
    chip.validate();
}

ChipSpec demoDie(const std::string& die) {
    // Recipes fitted to the paper's Table I (insertion loss, bandwidths) and its
    // FSRs of 2.29-2.34 nm (the fabricated rings had a higher group index than
    // the design's 3.671).
    struct Die {
        const char* name;
        ChipRecipe recipe;
        std::uint64_t seed;
    };
    static const Die dies[] = {
        {"A", {0.76, 1.00, 0.01, 15.0, 1.0846}, 0xA11CE},
        {"B", {0.84, 1.00, 0.01, 8.5, 1.0706}, 0xB0B},
        {"C", {0.83, 1.00, 0.01, 5.5, 1.0614}, 0xC0FFEE},
        {"D", {0.78, 1.00, 0.01, 8.5, 1.0660}, 0xD1E},
    };
    for (const Die& d : dies) {
        if (die != d.name) continue;
        const FilterDesign base = loadDesign("paper5");
        // Draw offsets until the die looks like Fig. 12(a): a best drop between
        // about 9 and 19 dB below the input, no clear passband. Deterministic.
        for (std::uint64_t attempt = 0; attempt < 100000; ++attempt) {
            std::mt19937_64 rng(d.seed + 7919 * attempt);
            ChipSpec c = makeChip(d.name, base, d.recipe, rng);
            const double best = initialBestDropDb(c);
            if (best > -18.5 && best < -9.5) return c;
        }
        throw InputError("demo die '" + die + "': no offsets give a Fig. 12(a)-like spectrum");
    }
    throw InputError("no demo die '" + die + "' (the demo wafer has A, B, C and D)");
}

// ---------------------------------------------------------------- physics

SimulatedChip::SimulatedChip(ChipSpec spec, std::uint64_t noiseSeed)
    : spec_((spec.validate(), std::move(spec))),
      response_(spec_.design, ringAmplitudes(spec_.design)),
      noise_(noiseSeed) {
    // a resonance shift of one FSR is one period of phase
    const std::vector<double> nmPerK =
        spec_.thermoOpticNmPerK.empty() ? defaultThermoOpticNmPerK(spec_) : spec_.thermoOpticNmPerK;
    const double fsrNm = spec_.design.fsrEstimateNm();
    for (double k : nmPerK) thermoPhaseRadPerK_.push_back(2.0 * M_PI * k / fsrNm);
}

int SimulatedChip::codeLimit() const {
    // the highest code whose voltage stays within the limit (tiny slack for rounding)
    const double codes = spec_.voltageLimitV / spec_.vMax * spec_.codeMax();
    return std::clamp(static_cast<int>(std::floor(codes + 1e-9)), 0, spec_.codeMax());
}

void SimulatedChip::setVoltageLimitV(double limitV) {
    if (!(limitV >= 0 && std::isfinite(limitV)))
        throw InputError("heater voltage limit must be zero or positive");
    spec_.voltageLimitV = std::min(limitV, spec_.vMax);
}

double SimulatedChip::clampCode(int /*ring*/, double code) const {
    if (!std::isfinite(code)) return 0.0;  // a NaN request never drives a heater
    return std::clamp(std::round(code), 0.0, static_cast<double>(codeLimit()));
}

double SimulatedChip::voltageForCode(double code) const { return spec_.vMax * code / spec_.codeMax(); }

std::vector<double> SimulatedChip::extraPhaseRad(const std::vector<double>& codes) const {
    const int n = spec_.ringCount();
    if (static_cast<int>(codes.size()) != n)
        throw InputError(std::to_string(codes.size()) + " heater codes given for " + std::to_string(n) + " rings");
    std::vector<double> heater(n);  // each heater's own phase: 2 pi (V/V2pi)^2, from its clamped code
    for (int j = 0; j < n; ++j) {
        const double v = voltageForCode(clampCode(j, codes[j]));
        const double r = v / spec_.v2piV[j];
        heater[j] = 2.0 * M_PI * r * r;
    }
    std::vector<double> extra(spec_.phaseOffsetRad);
    for (int i = 0; i < n; ++i) extra[i] += thermoPhaseRadPerK_[i] * temperatureChangeK_;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) extra[i] += spec_.crosstalk(i, j) * heater[j];
    return extra;
}

std::vector<double> SimulatedChip::ringPhasesRad(double wavelengthNm, const std::vector<double>& codes) const {
    std::vector<double> phases = extraPhaseRad(codes);
    const double base = spec_.design.roundTripPhaseRad(wavelengthNm);
    for (double& p : phases) p += base;
    return phases;
}

FilterFields SimulatedChip::fields(double wavelengthNm, const std::vector<double>& codes) const {
    const std::vector<double> phases = ringPhasesRad(wavelengthNm, codes);
    return response_.fields(phases.data());
}

void SimulatedChip::transmissions(double wavelengthNm, const std::vector<double>& codes, double& drop,
                                  double& thru) const {
    const std::vector<double> phases = ringPhasesRad(wavelengthNm, codes);
    const int n = spec_.ringCount();
    std::vector<double> c(n), s(n);
    sinCosBatch(phases.data(), s.data(), c.data(), n);
    std::complex<double> d0, n0;
    response_.denominator(c.data(), s.data(), d0, n0);
    const double d2 = std::norm(d0);
    drop = response_.dropNumerator() / d2;
    thru = std::norm(n0) / d2;
}

double SimulatedChip::alignedDropReadingV() const {
    return spec_.detector.dropVoltsPerTransmission() * response_.alignedDropPower();
}

double SimulatedChip::dropShortfallDb(double wavelengthNm, const std::vector<double>& codes) const {
    return powerToDb(alignedDropTransmission()) - powerToDb(std::norm(fields(wavelengthNm, codes).drop));
}

// Photodiode noise is a current: the same amps at both ports, scaled by each TIA.
double SimulatedChip::dropNoiseSigmaV() const { return spec_.detector.noiseFraction * alignedDropReadingV(); }
double SimulatedChip::thruNoiseSigmaV() const {
    return dropNoiseSigmaV() * spec_.detector.thruTransimpedanceOhm / spec_.detector.transimpedanceOhm;
}

double SimulatedChip::adcSample(double volts, double sigmaV, NoiseStream& noise) const {
    const DetectorChain& d = spec_.detector;
    const double levels = std::ldexp(1.0, d.adcBits) - 1.0;
    const double noisy = volts + sigmaV * noise.gauss(noise.engine);
    const double code = std::clamp(std::round(noisy / d.adcFullScaleV * levels), 0.0, levels);
    return code * d.adcFullScaleV / levels;
}

Reading SimulatedChip::read(double wavelengthNm, const std::vector<double>& codes) {
    return static_cast<const SimulatedChip&>(*this).read(wavelengthNm, codes, noise_);
}

Reading SimulatedChip::read(double wavelengthNm, const std::vector<double>& codes, NoiseStream& noise) const {
    double drop, thru;
    transmissions(wavelengthNm, codes, drop, thru);
    const DetectorChain& d = spec_.detector;
    const double dropV = drop * d.dropVoltsPerTransmission(), thruV = thru * d.thruVoltsPerTransmission();
    const double dropSigma = dropNoiseSigmaV(), thruSigma = thruNoiseSigmaV();
    Reading r;
    for (int k = 0; k < d.samplesPerRead; ++k) {
        r.drop += adcSample(dropV, dropSigma, noise);
        r.thru += adcSample(thruV, thruSigma, noise);
    }
    r.drop /= d.samplesPerRead;
    r.thru /= d.samplesPerRead;
    return r;
}

Reading SimulatedChip::idealReading(double wavelengthNm, const std::vector<double>& codes) const {
    double drop, thru;
    transmissions(wavelengthNm, codes, drop, thru);
    return {drop * spec_.detector.dropVoltsPerTransmission(), thru * spec_.detector.thruVoltsPerTransmission()};
}

Spectrum SimulatedChip::spectrum(double startNm, double stopNm, int points, const std::vector<double>& codes) const {
    return computeSpectrum(response_, startNm, stopNm, points, extraPhaseRad(codes));
}

double SimulatedChip::phaseErrorRad(double wavelengthNm, const std::vector<double>& codes) const {
    return wrappedPhaseNorm(ringPhasesRad(wavelengthNm, codes));
}

}  // namespace ringalign
