#pragma once
// What an alignment method sees of a station: heater settings, one averaged
// reading of the drop and through photodetectors, the setting range, a read
// counter and an abort check. Nothing else, so the same method runs on the
// simulator, on hardware (devices/) and in studies.
#include <atomic>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ringalign {

// One averaged reading of both photodetectors, in the station's units
// (volts at the ADC for hardware and the simulated chip; linear power in
// ideal mode). Larger is more light.
struct Reading {
    double drop = 0;
    double thru = 0;
};

// Thrown by Objective::read() once an abort has been requested.
class AlignmentAborted : public std::runtime_error {
public:
    AlignmentAborted() : std::runtime_error("alignment aborted") {}
};

// A device stopped answering, sent garbage, was unplugged: the run stops.
class DeviceError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

class Objective {
public:
    virtual ~Objective() = default;

    virtual int ringCount() const = 0;
    // Settings run over [0, codeMax()] per ring. On hardware they are heater
    // DAC codes and are rounded to integers (integerCodes()); in ideal mode
    // they map linearly onto one round-trip phase period.
    virtual double codeMax() const = 0;
    virtual bool integerCodes() const = 0;

    // Applies the settings to every ring at once. Implementations clamp to the
    // range and to the station's voltage/power limits, whatever is asked.
    virtual void setCodes(const std::vector<double>& codes) = 0;
    // Drives the settings now. A station that sends them together with the
    // next read (a board's set-and-read) sends them at once; others apply
    // them in setCodes already. The hold parks the heaters on its lock
    // point between paced reads this way.
    virtual void applySettings() {}
    // The settings actually applied (after rounding and clamping).
    virtual std::vector<double> codes() const = 0;
    // Runs long host-side work that reads nothing (a calibration's fit); `work`
    // must not touch this objective. A station whose board has a watchdog keeps
    // it fed meanwhile, so a slow fit does not switch the heaters off. Default: runs it.
    virtual void whileNotReading(const std::function<void()>& work) { work(); }
    // One averaged reading of both photodetectors at the current settings.
    // Throws AlignmentAborted after requestAbort(), DeviceError on a fault.
    virtual Reading read() = 0;
    // Sweeps one ring from setting `first` towards `last` in steps of `step`
    // (>= 1) with the others held, stopping at the last setting not beyond
    // `last`, and returns a reading at each: |last - first| / step + 1 of them.
    // Default: setCodes + read per step; a board does it on board in one round
    // trip. Leaves the ring at the last setting swept.
    virtual std::vector<Reading> sweepRing(int ring, int first, int last, int step = 1);
    // The settings such a sweep visits, in order.
    static std::vector<int> sweepSettings(int first, int last, int step);

    long readCount() const { return readCount_; }
    // A method names the stage it is in ("through-pass", "coordinate-descent",
    // "nelder-mead", ...) for the session record and the GUI.
    virtual void beginStage(const std::string& stage) { stage_ = stage; }
    const std::string& stage() const { return stage_; }

    // Thread-safe: the GUI thread asks, the worker's next read() throws.
    void requestAbort() { abort_.store(true); }
    void clearAbort() { abort_.store(false); }
    bool abortRequested() const { return abort_.load(); }

    // Called after every reading with the stage, the applied settings and the
    // reading (session journal, live plots). Runs in the thread that reads.
    using ReadObserver =
        std::function<void(const std::string& stage, const std::vector<double>& codes, const Reading& reading)>;
    void setReadObserver(ReadObserver observer) { observer_ = std::move(observer); }
    const ReadObserver& readObserver() const { return observer_; }

protected:
    // Implementations call checkAbort() before each reading and recordRead()
    // after it (per reading, also inside an on-board sweep).
    void checkAbort() const {
        if (abortRequested()) throw AlignmentAborted();
    }
    void recordRead(const std::vector<double>& appliedCodes, const Reading& reading) {
        ++readCount_;
        if (observer_) observer_(stage_, appliedCodes, reading);
    }

private:
    long readCount_ = 0;
    std::string stage_;
    std::atomic<bool> abort_{false};
    ReadObserver observer_;
};

}  // namespace ringalign
