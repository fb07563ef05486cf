#pragma once
// Emulated tunable lasers: for each model a command handler that takes one
// command line and returns the reply the instrument would send (or none),
// keeping the laser's state: wavelength and power settings, the diode, the
// time tuning takes, an error queue, injectable hardware faults. No I/O: the
// emulator (ringalign emulate) serves a handler over a pty next to the board
// and asks it which light reaches the chip.
//
// Replies follow the drivers' sources (see laser_tsl570.cpp,
// laser_keysight8164b.cpp, laser_tsl550.cpp). Where an instrument's behaviour
// is not known from them, the emulation says so next to the code.
#include <chrono>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

namespace ringalign::devices {

struct LaserEmulationOptions {
    double wavelengthNm = 1550.0;  // power-up setting
    double powerMw = 1.0;
    bool outputOn = false;
    std::chrono::milliseconds tuneTime{30};   // a wavelength change takes this long
    std::chrono::milliseconds ldOnTime{50};   // switching the diode on takes this long
    // From a sweep's start command to its first trigger pulse at the start
    // wavelength (going there and getting up to speed).
    std::chrono::milliseconds sweepStartDelay{150};
    // Time source (tests may step time by hand); default steady_clock::now.
    std::function<std::chrono::steady_clock::time_point()> clock;
};

// A sweep's trigger output, as the emulator wires it to the board: a pulse at
// every step from the start wavelength on, the wavelength moving linearly.
struct SweepTimeline {
    using TimePoint = std::chrono::steady_clock::time_point;
    long run = 0;                // which sweep (1, 2, ...)
    TimePoint firstEdge{};       // at the start wavelength, after the start delay
    TimePoint end{};             // at the stop wavelength, or where the sweep was stopped
    double startNm = 0, stepNm = 0, speedNmPerS = 0;
    int edges = 0;               // pulses a whole sweep gives (0: trigger output off)
    // Pulses given by `t`.
    int edgesBy(TimePoint t) const;
    double wavelengthAtEdgeNm(int k) const { return startNm + stepNm * k; }
};

enum class LaserFault {
    LdTemperature,   // TSL-570: alert No20; 8164B: device-specific error; TSL-550: SU digit 3
    LdCurrentLimit,  // TSL-570: alert No06; 8164B: device-specific error; TSL-550: SU digit 2
};

class LaserEmulation {
public:
    virtual ~LaserEmulation() = default;

    // One command line (terminator and surrounding whitespace optional) in;
    // the reply text without terminator out, or nothing for commands the
    // instrument does not answer. Never throws on any input. Thread-safe.
    std::optional<std::string> handle(const std::string& line);

    const std::string& modelName() const { return model_; }
    char terminator() const { return terminator_; }

    // The light the chip sees: wavelength (moving linearly to a new setting
    // while tuning) and power (0 while the diode is off or coming up).
    double emittedWavelengthNm() const;
    double emittedPowerMw() const;
    // The settings as last accepted.
    double wavelengthSettingNm() const;
    double powerSettingMw() const;
    bool outputCommanded() const;
    bool settled() const;
    long commandCount() const;
    // The current or last sweep's trigger output; none before the first sweep.
    std::optional<SweepTimeline> sweepTimeline() const;

    void injectFault(LaserFault fault);
    void clearFaults();

protected:
    LaserEmulation(std::string model, char terminator, const LaserEmulationOptions& options);
    using TimePoint = std::chrono::steady_clock::time_point;

    // The model's command set; called with the mutex held, the line trimmed
    // and non-empty.
    virtual std::optional<std::string> handleLocked(const std::string& line) = 0;
    virtual void faultLocked(LaserFault fault) = 0;

    TimePoint now() const;
    // State transitions shared by the models.
    void tuneTo(double nm);
    void switchDiode(bool on);
    bool tuningLocked() const;
    bool ldComingUpLocked() const;
    bool ldOnLocked() const;  // on and up
    double emittedWavelengthLocked() const;

    // The sweep every model shares: continuous, one way, once, a trigger
    // pulse per step; each model maps its own commands onto these settings.
    struct SweepSettings {
        double startNm = 1540, stopNm = 1560;
        double speedNmPerS = 10;
        double triggerStepNm = 0.001;
        bool triggerPerStep = false;   // trigger output at every step
        bool continuousOneWay = true;  // the only mode emulated in motion
        bool logging = true;           // the wavelength log (8164B: lambda logging)
    };
    enum class SweepPhase { Idle, Preparing, Running };
    // Starts a sweep with sweep_; false (nothing starts) if the settings cannot run.
    bool startSweepLocked();
    void stopSweepLocked();
    SweepPhase sweepPhaseLocked() const;
    // One logged wavelength per trigger pulse given so far.
    std::vector<double> loggedWavelengthsLocked() const;
    SweepSettings sweep_;

    std::string model_;
    char terminator_;
    LaserEmulationOptions options_;
    double wavelengthNm_;
    double previousWavelengthNm_;
    double powerMw_;
    bool ldCommanded_;
    TimePoint tuneStart_{};
    TimePoint ldOnStart_{};
    bool temperatureFault_ = false;
    bool currentFault_ = false;
    long commands_ = 0;
    std::optional<SweepTimeline> timeline_;
    bool sweepOwnsWavelength_ = false;  // the light follows the sweep until the next tuning
    mutable std::mutex mutex_;
};

// model: santec-tsl570 | keysight-8164b | santec-tsl550 (InputError otherwise).
// Ranges: TSL-570 1480-1640 nm, 0.04-20 mW; 8164B 1440-1640 nm, 0.01-10 mW
// (as an 81600B-class module reports); TSL-550 1500-1630 nm, 0.02-20 mW.
std::unique_ptr<LaserEmulation> makeLaserEmulation(const std::string& model, const LaserEmulationOptions& options = {});

}  // namespace ringalign::devices
