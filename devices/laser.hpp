#pragma once
// Tunable lasers over a serial link: Santec TSL-570 (SCPI), Keysight 8164B
// (SCPI, laser in slot 0) and Santec TSL-550 (Santec's legacy command set).
// Power is in milliwatts throughout (the drivers switch the instruments to
// linear units); wavelengths in nanometres.
//
// Every reply is checked: garbage, a partial line, a reply that cannot be the
// answer to the command just sent, or silence lead to a bounded number of
// retries (resynchronising the link in between) and then a DeviceError that
// names the laser, the port, the command and the last thing received. A
// closed link (LinkClosed) is never retried.
#include <chrono>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "error.hpp"      // InputError
#include "transport.hpp"  // Transport, SerialSettings, DeviceError, LinkClosed, LinkTimeout

namespace ringalign::devices {

struct WavelengthRangeNm {
    double min = 0, max = 0;
    bool contains(double wavelengthNm) const { return wavelengthNm >= min && wavelengthNm <= max; }
};
struct PowerRangeMw {
    double min = 0, max = 0;
};

// A continuous one-way sweep with a trigger pulse every step: pulse k at
// startNm + k * stepNm, k = 0 .. points() - 1.
struct SweepPlan {
    double startNm = 0, stopNm = 0;
    double stepNm = 0;
    double speedNmPerS = 0;
    int points() const;
};
// The sweep speeds a model takes, nm/s.
struct SweepSpeedRange {
    double min = 0, max = 0;
};

struct LaserOptions {
    std::chrono::milliseconds replyTimeout{1000};  // per reply
    int attempts = 3;                              // per command, then DeviceError
    std::chrono::milliseconds pollInterval{10};    // between "settled?" polls
};

class TunableLaser {
public:
    virtual ~TunableLaser() = default;

    // "santec-tsl570", "keysight-8164b" or "santec-tsl550".
    virtual std::string modelName() const = 0;
    // The instrument's own identification (*IDN?), read when connecting.
    virtual std::string identity() const = 0;
    // The tuning range (asked from the instrument where it can tell).
    virtual WavelengthRangeNm rangeNm() const = 0;
    virtual PowerRangeMw powerRangeMw() const = 0;

    // Tunes the laser. A wavelength outside rangeNm() (or not finite) is refused
    // with InputError before anything is sent. The setting is read back; if the
    // laser does not take it, DeviceError with what it reports.
    virtual void setWavelengthNm(double wavelengthNm) = 0;
    // The wavelength setting as the laser reports it.
    virtual double wavelengthNm() = 0;

    // Output power setting in mW; outside powerRangeMw(): InputError.
    virtual void setPowerMw(double powerMw) = 0;
    // The power as the laser reports it (the TSL-550 reports the live output,
    // 0 while the laser diode is off).
    virtual double powerMw() = 0;

    // Laser diode on/off. Switching on takes a while on real lasers: call
    // waitUntilSettled() before measuring.
    virtual void setOutput(bool on) = 0;
    virtual bool outputOn() = 0;

    // Blocks until the laser reports that tuning (and switching the diode) is
    // complete and the output is in the state last commanded. Throws
    // DeviceError if that has not happened within `timeout`.
    virtual void waitUntilSettled(std::chrono::milliseconds timeout) = 0;

    // Empties the instrument's error/alert queue and returns what was in it
    // ("code: text" per entry), oldest first; empty when all is well.
    virtual std::vector<std::string> errorQueue() = 0;
    // errorQueue(), and a DeviceError naming every entry if there were any.
    void checkErrors();

    // ---- Swept measurement (all three models) ----
    virtual SweepSpeedRange sweepSpeedRange() const = 0;
    // Sets the sweep up and reads every setting back (DeviceError if one did
    // not take; InputError for a plan outside the laser's range or speeds).
    virtual void configureSweep(const SweepPlan& plan) = 0;
    // Starts the configured sweep: after a start delay the first pulse comes at the start wavelength.
    virtual void startSweep() = 0;
    // Whether the sweep is still preparing or running.
    virtual bool sweepRunning() = 0;
    virtual void stopSweep() = 0;
    // Wavelengths the laser logged in the last sweep: how many, and those of
    // the given pulses (nm). Where the instrument only hands out its whole
    // log (TSL-570, TSL-550), loggedWavelengthsNm reads all of it: see
    // logReadSeconds.
    virtual int loggedPoints() = 0;
    virtual std::vector<double> loggedWavelengthsNm(const std::vector<int>& pulses) = 0;
    // What reading those pulses' log costs on this link, s (10 bits a byte).
    virtual double logReadSeconds(const std::vector<int>& pulses, int loggedPoints) const = 0;
};

// The three models, in the spelling --laser-model takes.
const std::vector<std::string>& laserModelNames();

// How to open the port for a model: serial settings and the line terminator
// the instrument uses (replies and commands).
struct LaserLink {
    SerialSettings serial;
    char terminator = '\r';
};
// Unknown model: InputError listing the valid names.
LaserLink laserLink(const std::string& modelName);

// Connects to a laser over `transport` (opened with laserLink(modelName).serial):
// checks that the instrument identifies as that model, selects nm and mW units,
// reads its range. Unknown model: InputError; no or wrong answer: DeviceError.
std::unique_ptr<TunableLaser> makeLaser(const std::string& modelName, std::unique_ptr<Transport> transport,
                                        const LaserOptions& options = {});

// ---- Shared by the drivers (laser_*.cpp); not needed to use a laser ----
namespace laser_detail {

// Strict parsers of reply text (already trimmed): the whole text must match.
bool parseNumber(const std::string& text, double& value);  // finite decimal/exponent number
bool parseOnOff(const std::string& text, bool& on);        // 0/1/+0/+1/ON/OFF
// SCPI error queue entry: <code>,"<text>" (quotes optional). code 0: no error.
bool parseScpiError(const std::string& text, int& code, std::string& message);
// Reply text fit for an error message: non-printables escaped, length capped.
std::string printable(const std::string& text);
// Case-insensitive substring test (identification strings).
bool containsNoCase(const std::string& text, const std::string& part);
// A command with one number: formatted("WA%.4f", 1550) is "WA1550.0000".
std::string formatted(const char* pattern, double value);
// Text without leading and trailing white space (CR, LF included).
std::string trimmed(const std::string& text);

// The serial plumbing and the checks every model shares; a driver supplies
// the command set.
class SerialLaser : public TunableLaser {
public:
    std::string modelName() const override { return model_; }
    std::string identity() const override { return identity_; }
    WavelengthRangeNm rangeNm() const override { return range_; }
    PowerRangeMw powerRangeMw() const override { return powerRange_; }
    void setWavelengthNm(double wavelengthNm) override;
    void setPowerMw(double powerMw) override;
    void setOutput(bool on) override;
    void waitUntilSettled(std::chrono::milliseconds timeout) override;

protected:
    SerialLaser(std::string model, std::unique_ptr<Transport> transport, const LaserOptions& options,
                char terminator);

    // The command set: send one setting (no read-back), poll once whether the
    // laser is still busy (tuning, switching the diode).
    virtual void sendWavelength(double wavelengthNm) = 0;
    virtual void sendPower(double powerMw) = 0;
    virtual void sendOutput(bool on) = 0;
    virtual bool busy(std::chrono::milliseconds replyTimeout) = 0;
    // Whether powerMw() can be compared with the setting right now.
    virtual bool powerReadbackComparable() { return true; }

    // Writes one command line; no reply expected.
    void send(const std::string& command);
    // Writes a query and reads an IEEE 488.2 definite-length block
    // (#<n><length><bytes>) and the terminator after it; the bytes.
    std::string queryBlock(const std::string& command, std::chrono::milliseconds timeout);
    // Writes a command and reads exactly `count` bytes and the terminator (the TSL-550's log).
    std::string queryBytes(const std::string& command, size_t count, std::chrono::milliseconds timeout);
    // Time `bytes` take on this link (10 bits each).
    double linkSeconds(double bytes) const;
    // InputError unless the plan fits the range and the speeds.
    void checkSweepPlan(const SweepPlan& plan) const;
    // Writes a command and reads reply lines until `accept` takes one (it parses
    // into its captures), with up to options.attempts tries. Throws DeviceError
    // naming the command and the last reply; LinkClosed passes straight through.
    using Accept = std::function<bool(const std::string& reply)>;
    std::string query(const std::string& command, const Accept& accept);
    std::string query(const std::string& command, const Accept& accept, std::chrono::milliseconds timeout);
    double queryNumber(const std::string& command, double min, double max);
    // *IDN?, which must contain `modelTag` (else DeviceError naming `instrument`).
    void identify(const std::string& modelTag, const std::string& instrument);
    // SCPI *OPC?: true once pending operations are complete.
    bool operationComplete(std::chrono::milliseconds replyTimeout);
    // Drains a SCPI error queue with `command` (bounded).
    std::vector<std::string> drainScpiErrors(const std::string& command);
    // "<model> on <port>" for messages.
    std::string where() const;

    std::string model_;
    std::string identity_;
    WavelengthRangeNm range_;
    PowerRangeMw powerRange_;
    LaserOptions options_;
    bool commandedOutput_ = false;
    int baud_ = 9600;  // the link's rate (laserLink), for logReadSeconds

private:
    std::unique_ptr<Transport> transport_;
    char terminator_;
};

std::unique_ptr<TunableLaser> makeTsl570(std::unique_ptr<Transport> transport, const LaserOptions& options);
std::unique_ptr<TunableLaser> makeKeysight8164b(std::unique_ptr<Transport> transport, const LaserOptions& options);
std::unique_ptr<TunableLaser> makeTsl550(std::unique_ptr<Transport> transport, const LaserOptions& options);

}  // namespace laser_detail

}  // namespace ringalign::devices
