#pragma once
// The simulated chip: one model for the simulator, the emulator and the tests.
// Plain data, exportable as JSON with the chip-file keys of the README
// ("ringalign align", simulator form) so anyone can recompute its response.
#include <Eigen/Core>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "filter_response.hpp"
#include "objective.hpp"
#include "spectrum.hpp"

namespace ringalign {

// The photodetector path of one port: tap, laser power, coupler loss, photodiode,
// transimpedance amplifier, ADC, averaging.
struct DetectorChain {
    double tapFraction = 0.25;          // drop (and through) monitor tap
    double laserPowerMw = 1.0;          // at the chip input
    double couplerLossDb = 5.0;         // grating couplers, total to the photodiode
    double responsivityAPerW = 0.9;     // germanium photodiode
    double transimpedanceOhm = 100e3;   // drop TIA gain (randomChip/demoDie set it per chip)
    double thruTransimpedanceOhm = 30e3;  // the through port's own gain, so it does not saturate near 0 dB
    int adcBits = 12;
    double adcFullScaleV = 3.3;
    int samplesPerRead = 16;            // averaging
    // one sample's noise standard deviation, as a fraction of the aligned chip's
    // peak drop reading (default 0.1%)
    double noiseFraction = 0.001;

    // Photodiode volts at the TIA output per unit optical transmission of each port.
    double dropVoltsPerTransmission() const;
    double thruVoltsPerTransmission() const;
};

struct ChipSpec {
    std::string name;                   // "A".."D", "seed-1234", or from a file
    FilterDesign design;                // kappa, ring_length_um, neff, ng, lambda0_nm, loss_db_per_cm
    std::vector<double> phaseOffsetRad; // N: fabrication error added to each ring's phase
    std::vector<double> v2piV;          // N: heater voltage for 2 pi alone
    Eigen::MatrixXd crosstalk;          // N x N, diagonal 1: phase of ring i from heater j
    int dacBits = 8;
    double vMax = 3.0;                  // DAC full scale
    double voltageLimitV = 3.0;         // configured heater limit, <= vMax
    DetectorChain detector;
    // N: each ring's resonance shift per kelvin of chip temperature (silicon:
    // about 0.08 nm/K, a few percent apart ring to ring). Empty: drawn
    // reproducibly from the chip's name (defaultThermoOpticNmPerK).
    std::vector<double> thermoOpticNmPerK;

    int ringCount() const { return design.ringCount(); }
    int codeMax() const { return (1 << dacBits) - 1; }
    void validate() const;              // throws InputError naming the field
};

// Silicon's thermo-optic resonance shift, nm per kelvin, and the ring-to-ring spread drawn about it.
constexpr double kThermoOpticNmPerK = 0.08;
constexpr double kThermoOpticSpread = 0.04;  // uniform, +-4 %
// The coefficients a chip without its own gets: drawn from a hash of its name and ring count.
std::vector<double> defaultThermoOpticNmPerK(const ChipSpec& chip);
// The chain as a chip file's "detector" object (a session's calibration too),
// and back: keys missing from `object` keep `base`'s values; InputError names the field.
nlohmann::json detectorToJson(const DetectorChain& detector);
// InputError "WHERE: field 'detector.KEY' ..." for a chain no instrument can have.
void validateDetector(const DetectorChain& detector, const std::string& where);
DetectorChain detectorFromJson(const nlohmann::json& object, const DetectorChain& base, const std::string& origin);

ChipSpec chipFromJson(const std::string& jsonText, const std::string& origin = "chip");
std::string chipToJson(const ChipSpec& chip, int indent = 2);

// A chip made reproducibly from a seed: couplings, loss, heater efficiency,
// crosstalk and offsets vary the way the paper's dies did; every ring can be
// tuned over an FSR plus its crosstalk within vMax.
ChipSpec randomChip(std::uint64_t seed, const FilterDesign& design);
// The demo wafer: dies "A".."D", whose initial spectra look like Fig. 12(a).
ChipSpec demoDie(const std::string& die);

// Sets the chip's thermal crosstalk to `nearestFraction` (in [0, 1)) between
// neighbours and, as heat falls off with each ring pitch, nearestFraction^d
// between rings d apart; each heater's efficiency is rescaled so its ring
// keeps the tuning range to spare it had over one FSR plus what its
// neighbours add (randomChip's rule). Everything else stays as it was.
void setNearestNeighbourCrosstalk(ChipSpec& chip, double nearestFraction);

// A detector noise stream: an engine and its normal distribution (which keeps
// half of each pair it draws), seeded once.
struct NoiseStream {
    explicit NoiseStream(std::uint64_t seed) : engine(seed) {}
    std::mt19937_64 engine;
    std::normal_distribution<double> gauss{0.0, 1.0};
};

// The chip's physics at a wavelength and heater codes.
class SimulatedChip {
public:
    explicit SimulatedChip(ChipSpec spec, std::uint64_t noiseSeed = 1);

    const ChipSpec& spec() const { return spec_; }
    const FilterResponse& response() const { return response_; }

    // Rounded to an integer DAC code and clamped to [0, codeMax] and to voltageLimitV.
    double clampCode(int ring, double code) const;
    // The highest code the configured voltage limit allows.
    int codeLimit() const;
    // Lowers (or raises, up to vMax) the configured heater limit.
    void setVoltageLimitV(double limitV);
    double voltageForCode(double code) const;
    // The chip's temperature change from where its offsets were measured,
    // kelvin: every ring's phase moves by 2 pi shift_i / FSR (thermoOpticPhaseRadPerK).
    void setTemperatureChangeK(double kelvin) { temperatureChangeK_ = kelvin; }
    double temperatureChangeK() const { return temperatureChangeK_; }
    const std::vector<double>& thermoOpticPhaseRadPerK() const { return thermoPhaseRadPerK_; }
    // Extra phase of every ring (offset + heaters with crosstalk + temperature), at codes.
    std::vector<double> extraPhaseRad(const std::vector<double>& codes) const;
    // Total round-trip phase of every ring at the wavelength.
    std::vector<double> ringPhasesRad(double wavelengthNm, const std::vector<double>& codes) const;
    // Optical drop / through power transmission (linear, of the input).
    FilterFields fields(double wavelengthNm, const std::vector<double>& codes) const;
    // Photodetector readings (ADC volts) averaged over the chain's samples, with noise.
    Reading read(double wavelengthNm, const std::vector<double>& codes);
    // The same chain with noise from `noise` (a spectrum's own stream), the reads' stream untouched.
    Reading read(double wavelengthNm, const std::vector<double>& codes, NoiseStream& noise) const;
    // Noise-free, unquantised readings: what a perfect detector chain would give.
    Reading idealReading(double wavelengthNm, const std::vector<double>& codes) const;
    Spectrum spectrum(double startNm, double stopNm, int points, const std::vector<double>& codes) const;
    // Wrapped norm of the rings' total phases at the wavelength: ||phi||.
    double phaseErrorRad(double wavelengthNm, const std::vector<double>& codes) const;
    // Drop transmission (linear) of the perfectly aligned filter, and its
    // noise-free reading: the reference for noise and for "aligned" decisions.
    double alignedDropTransmission() const { return response_.alignedDropPower(); }
    double alignedDropReadingV() const;
    // How far (dB, >= 0 when worse) the drop transmission at the wavelength falls
    // short of the perfectly aligned filter's peak.
    double dropShortfallDb(double wavelengthNm, const std::vector<double>& codes) const;
    // One sample's noise standard deviation at each port, volts.
    double dropNoiseSigmaV() const;
    double thruNoiseSigmaV() const;

private:
    ChipSpec spec_;
    FilterResponse response_;
    NoiseStream noise_;
    std::vector<double> thermoPhaseRadPerK_;
    double temperatureChangeK_ = 0;

    void transmissions(double wavelengthNm, const std::vector<double>& codes, double& drop, double& thru) const;
    double adcSample(double volts, double sigmaV, NoiseStream& noise) const;
};

}  // namespace ringalign
