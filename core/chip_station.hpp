#pragma once
// The simulated probe station: a SimulatedChip behind the Station interface,
// in hardware mode (integer DAC codes through the chip's heaters, detector
// noise and ADC). The simulator, the demo mode, the tests and hardware studies use it.
#include <cstdint>
#include <functional>

#include "chip.hpp"
#include "drift.hpp"
#include "station.hpp"

namespace ringalign {

class ChipStation : public Station {
public:
    explicit ChipStation(ChipSpec spec, double wavelengthNm = 1550.0, std::uint64_t noiseSeed = 1);

    int ringCount() const override { return chip_.spec().ringCount(); }
    double codeMax() const override { return chip_.spec().codeMax(); }
    bool integerCodes() const override { return true; }
    // Rounds and clamps each code to the DAC range and the voltage limit.
    void setCodes(const std::vector<double>& codes) override;
    std::vector<double> codes() const override { return codes_; }
    Reading read() override;

    void setWavelengthNm(double wavelengthNm) override;
    double wavelengthNm() const override { return wavelengthNm_; }
    // The laser swept and both photodiodes read at every point through the
    // same detector chain as read() (tap, TIA, ADC, averaging, noise), turned
    // back into dB of the input by the chain's calibration; with a noise stream
    // of its own, so a spectrum leaves the reads' noise as it was.
    Spectrum measureSpectrum(double startNm, double stopNm, int points) override;
    void safeState() override;
    double voltageForCode(double code) const override { return chip_.voltageForCode(code); }
    double voltageLimitV() const override { return chip_.spec().voltageLimitV; }
    void setVoltageLimitV(double limitV);
    std::string description() const override;
    std::string readingUnit() const override { return "V"; }  // the simulated ADC's volts
    const DetectorChain* detectorChain() const override { return &chip_.spec().detector; }
    const SimulatedChip* simulatedChip() const override { return &chip_; }

    // Simulated time: every read takes readTimeS (default 300 us, the
    // averaging and round trip of the paper's board) and idleS lets time pass
    // without reading. The chip's temperature (and the laser) follow the drift.
    void setReadTimeS(double seconds);
    double readTimeS() const { return readTimeS_; }
    void setDrift(const DriftProfile& profile, std::uint64_t seed = 1);
    double timeS() const { return temperature_.timeS(); }
    void idleS(double seconds);
    double temperatureChangeK() const { return temperature_.changeK(); }
    // The wavelength the laser emits now: the one set plus its drift.
    double emittedWavelengthNm() const { return wavelengthNm_ + temperature_.laserShiftNm(); }
    // Called after every step of simulated time (a read, or at most one read
    // time of idling) with its length; the station shows the state it ended in.
    void setTimeObserver(std::function<void(double seconds)> observer) { timeObserver_ = std::move(observer); }
    const std::function<void(double seconds)>& timeObserver() const { return timeObserver_; }
    // How far (dB) the drop now falls short of the perfectly aligned filter's.
    double dropShortfallDb() const { return chip_.dropShortfallDb(emittedWavelengthNm(), codes_); }

    // Drop transmission at the laser wavelength within toleranceDb of the
    // perfectly aligned filter's peak.
    bool alignedWithin(double toleranceDb) const;
    double phaseErrorRad() const { return chip_.phaseErrorRad(emittedWavelengthNm(), codes_); }

private:
    SimulatedChip chip_;
    NoiseStream spectrumNoise_;
    double wavelengthNm_;
    std::vector<double> codes_;
    double readTimeS_ = 300e-6;
    ChipTemperature temperature_;
    std::function<void(double)> timeObserver_;

    void advance(double seconds);
};

}  // namespace ringalign
