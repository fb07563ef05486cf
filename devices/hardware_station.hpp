#pragma once
// The probe station on real instruments: core's Station over the controller
// board (heaters, photodiodes) and a tunable laser, each on its own serial link.
// Every code is rounded and clamped to the DAC range, the board's configured
// limit and this station's voltage limit before it is sent, whatever a method
// asks; sweepRing uses the board's on-board sweep (one round trip per sweep).
// A new setting travels with the reading that follows it (SETREAD: one round
// trip per reading); any other call, and the destructor, sends a pending
// setting first (applyPending()). Connecting keeps the codes the board holds
// (clamped to the limit), so reconnecting to an aligned filter loses nothing.
#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "board_client.hpp"
#include "chip.hpp"  // DetectorChain: the calibration of readings to transmission
#include "laser.hpp"
#include "station.hpp"
#include "station_profile.hpp"

namespace ringalign::devices {

// How spectra are measured: the laser's continuous sweep clocking the board's
// triggered capture (needs the trigger cable and board firmware 1.1), or the
// laser stepped and the board read at every wavelength.
enum class SpectrumSweep { Swept, Stepped };
const char* spectrumSweepName(SpectrumSweep sweep);

struct HardwareStationOptions {
    int rings = 0;                      // heaters in use (first N channels); 0: every board channel
    double voltageLimitV = -1;          // heater limit; < 0: the board's own limit only
    double laserPowerMw = 1.0;          // set at connect; the detector calibration assumes it
    std::chrono::milliseconds laserSettleTimeout{5000};
    // Host silence after which the board switches the heaters off while this
    // station is open (a crashed host or a pulled cable leaves the chip unpowered).
    // Turned off again by a clean close so the aligned settings hold. 0: never.
    int watchdogMs = 10000;  // longer than a laser takes to settle (the board hears nothing meanwhile)
    // A stepped laser takes a few round trips per wavelength: spectra asked
    // with more points are measured at this many, evenly spaced over the span.
    int maxSpectrumPoints = 401;
    SpectrumSweep sweep = SpectrumSweep::Swept;
    // Swept: conversions averaged per trigger pulse, and the pulse rate the
    // sweep speed is chosen for (the board samples 2 x samplesPerEdge
    // conversions per pulse; PROTOCOL.md, Triggered capture).
    int samplesPerEdge = 4;
    double triggerRateHz = 10000;
    // Swept: the laser's speed, nm/s; 0: the fastest whose pulses the board
    // still captures at triggerRateHz (a station profile may set it).
    double sweepSpeedNmPerS = 0;
    // Swept: the laser's log is checked at a few pulses when reading them
    // takes at most this long on its link; otherwise only its point count.
    double maxLogCheckSeconds = 0.5;
    // Volts at the ADC per unit optical transmission, to show spectra in dB of
    // the input (a calibration of the detector chain; defaults: the paper's setup).
    DetectorChain detector;
    // open() attaches it to both links ("board", "laser"): every line either way,
    // from the first identify on. Empty: no cost.
    TrafficObserver traffic;
};

class HardwareStation : public Station {
public:
    HardwareStation(std::unique_ptr<BoardClient> board, std::unique_ptr<TunableLaser> laser,
                    const HardwareStationOptions& options = {});
    // Opens both ports (the laser with its model's serial settings) and connects.
    static std::unique_ptr<HardwareStation> open(const std::string& boardPort, const std::string& laserPort,
                                                 const std::string& laserModel,
                                                 const HardwareStationOptions& options = {},
                                                 const BoardOptions& boardOptions = {},
                                                 const LaserOptions& laserOptions = {});
    ~HardwareStation() override;  // watchdog off if the link is alive (settings hold)

    int ringCount() const override { return rings_; }
    double codeMax() const override { return codeMax_; }
    bool integerCodes() const override { return true; }
    void setCodes(const std::vector<double>& codes) override;
    std::vector<double> codes() const override { return codes_; }
    Reading read() override;
    std::vector<Reading> sweepRing(int ring, int first, int last, int step = 1) override;

    void setWavelengthNm(double wavelengthNm) override;
    double wavelengthNm() const override { return wavelengthNm_; }
    // Swept (default): one continuous sweep, both photodiodes captured at
    // every trigger pulse, at least `points` points (the step rounded down to
    // the laser's 0.1 pm); a sweep whose pulses stop coming (no trigger
    // cable) is a DeviceError naming the cable. Stepped: the laser stepped,
    // both photodiodes read at each point (at most options.maxSpectrumPoints).
    Spectrum measureSpectrum(double startNm, double stopNm, int points) override;
    SpectrumSweep spectrumSweep() const { return options_.sweep; }
    // Called as a spectrum comes in (the points so far, of `totalPoints`), in
    // the measuring thread: a swept one at every fetched chunk, a stepped one
    // every few points. Empty: none.
    using SpectrumProgress = std::function<void(const Spectrum& partial, int totalPoints)>;
    void setSpectrumProgress(SpectrumProgress progress) { spectrumProgress_ = std::move(progress); }
    void setSpectrumSweep(SpectrumSweep sweep) { options_.sweep = sweep; }
    void safeState() override;
    double voltageForCode(double code) const override;
    double voltageLimitV() const override { return voltageForCode(limitCode_); }
    std::string description() const override;
    StationIdentity identity() const override;
    std::string readingUnit() const override { return "V"; }  // the board's ADC counts, scaled to volts
    const DetectorChain* detectorChain() const override { return &options_.detector; }

    // With the watchdog on, the board is pinged from a thread of its own at a
    // quarter of the watchdog's time while `work` runs (the settings sent first),
    // so only a host that died or hung in its own code lets it trip. A ping the
    // board did not answer is a DeviceError once `work` is done. (A traffic
    // observer on the board link hears the pings from that thread.)
    void whileNotReading(const std::function<void()>& work) override;
    // Sends a setting not yet sent (the next read() would carry it).
    void applyPending();
    void applySettings() override { applyPending(); }
    // Highest code any heater gets.
    int limitCode() const { return limitCode_; }
    // What connecting changed on the board: "" when it kept every code it
    // held, else which heaters were above the limit and were clamped to it.
    const std::string& connectNote() const { return connectNote_; }
    BoardClient& board() { return *board_; }
    TunableLaser& laser() { return *laser_; }

private:
    int clampCode(double code) const;
    Spectrum measureStepped(double startNm, double stopNm, int points);
    Spectrum measureSwept(double startNm, double stopNm, int points);
    // The capture of one sweep (readings in ADC volts), or DeviceError if it was cut short.
    std::vector<Reading> captureSweep(const SweepPlan& plan, const std::function<void(const std::vector<Reading>&)>& chunk);
    // A reading in dB of the input (the detector calibration), appended to `s`.
    void appendPoint(Spectrum& s, double wavelengthNm, const Reading& r) const;
    void checkSweepLog(const SweepPlan& plan, int points, bool checkWavelengths);

    std::unique_ptr<BoardClient> board_;
    std::unique_ptr<TunableLaser> laser_;
    HardwareStationOptions options_;
    int rings_ = 0;
    double codeMax_ = 0;
    int limitCode_ = 0;
    std::vector<double> codes_;
    std::vector<int> applied_;  // what the board holds (all channels)
    std::vector<int> pending_;  // set, not yet sent; empty: none
    double wavelengthNm_ = 0;
    std::string connectNote_;
    std::optional<SweepPlan> configuredSweep_;
    SpectrumProgress spectrumProgress_;  // the laser holds it: the same plan again is not re-sent
};

// A station profile on the options a station is opened with: the laser's
// power, the detector chain and the board's averaging, the heater limit, the
// watchdog, the points of a stepped spectrum and a swept one's speed.
void applyProfile(const StationProfile& profile, HardwareStationOptions& options, BoardOptions& board);

}  // namespace ringalign::devices
