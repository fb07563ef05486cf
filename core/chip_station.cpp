#include "chip_station.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"

namespace ringalign {

ChipStation::ChipStation(ChipSpec spec, double wavelengthNm, std::uint64_t noiseSeed)
    : chip_(std::move(spec), noiseSeed),
      spectrumNoise_(noiseSeed ^ 0x5bd1e995u),  // another stream from the same seed
      wavelengthNm_(0),
      codes_(chip_.spec().ringCount(), 0.0) {
    setWavelengthNm(wavelengthNm);
}

void ChipStation::setCodes(const std::vector<double>& codes) {
    if (static_cast<int>(codes.size()) != ringCount())
        throw InputError(std::to_string(codes.size()) + " heater codes given for " + std::to_string(ringCount()) +
                         " rings");
    for (int i = 0; i < ringCount(); ++i) codes_[i] = chip_.clampCode(i, codes[i]);
}

void ChipStation::setReadTimeS(double seconds) {
    if (!(seconds >= 0 && seconds < 10)) throw InputError("simulated read time must be between 0 and 10 s");
    readTimeS_ = seconds;
}

void ChipStation::setDrift(const DriftProfile& profile, std::uint64_t seed) {
    const double now = temperature_.timeS();
    temperature_ = ChipTemperature(profile, seed);
    temperature_.advanceTo(now);
    chip_.setTemperatureChangeK(temperature_.changeK());
}

void ChipStation::advance(double seconds) {
    chip_.setTemperatureChangeK(temperature_.advanceTo(temperature_.timeS() + seconds));
    if (timeObserver_) timeObserver_(seconds);
}

void ChipStation::idleS(double seconds) {
    // in steps no longer than a read, so drift shows in the time observer as it would between reads
    const double step = readTimeS_ > 0 ? readTimeS_ : seconds;
    while (seconds > 1e-12) {
        const double dt = std::min(step, seconds);
        advance(dt);
        seconds -= dt;
    }
}

Reading ChipStation::read() {
    checkAbort();
    advance(readTimeS_);
    const Reading r = chip_.read(emittedWavelengthNm(), codes_);
    recordRead(codes_, r);
    return r;
}

void ChipStation::setWavelengthNm(double wavelengthNm) {
    if (!(wavelengthNm > 0 && std::isfinite(wavelengthNm)))
        throw InputError("laser wavelength must be a positive number of nm");
    wavelengthNm_ = wavelengthNm;
}

Spectrum ChipStation::measureSpectrum(double startNm, double stopNm, int points) {
    if (points < 2 || !(stopNm > startNm)) throw InputError("spectrum: need stop > start and at least 2 points");
    const double shift = emittedWavelengthNm() - wavelengthNm_;  // the laser's drift moves the sweep with it
    const DetectorChain& d = chip_.spec().detector;
    const double dropPerT = d.dropVoltsPerTransmission(), thruPerT = d.thruVoltsPerTransmission();
    // An average of zero counts says "below half a count", not "no light": the ADC's floor.
    const double floorV = 0.5 * d.adcFullScaleV / (std::ldexp(1.0, d.adcBits) - 1.0) / d.samplesPerRead;
    Spectrum s;
    for (int i = 0; i < points; ++i) {
        const double nm = startNm + (stopNm - startNm) * i / (points - 1);
        const Reading r = chip_.read(nm + shift, codes_, spectrumNoise_);
        s.wavelengthNm.push_back(nm);
        s.dropDb.push_back(powerToDb(std::max(r.drop, floorV) / dropPerT));
        s.thruDb.push_back(powerToDb(std::max(r.thru, floorV) / thruPerT));
    }
    return s;
}

void ChipStation::safeState() { codes_.assign(ringCount(), 0.0); }

void ChipStation::setVoltageLimitV(double limitV) {
    chip_.setVoltageLimitV(limitV);
    setCodes(codes_);  // re-clamp what is applied now
}

std::string ChipStation::description() const {
    const std::string& name = chip_.spec().name;
    return "simulated chip " + (name.empty() ? std::string("(unnamed)") : name);
}

bool ChipStation::alignedWithin(double toleranceDb) const {
    return dropShortfallDb() <= toleranceDb;
}

}  // namespace ringalign
