// Santec TSL-550 over Santec's own (legacy) command set, 9600 baud, CR.
// The serial port answers every command with one line (drivers that talk to
// it: wecassidy/TSL550, BYUCamachoLab/pyrolab tsl550.py, Santec's
// tsl_550.py); a setting's answer is not a confirmation (it can be the value
// from before the change), so settings are read back.
//   WA<nm> / WA        wavelength in nm, 4 decimals (1500-1630 nm)
//   LP<mW> / LP        power in mW (0.02-20 mW); LP reads the live output,
//                      0 while the laser diode is off
//   LO / LF            laser diode on / off
//   SU                 status "-654321": '-' when the LD is on; digit 3 LD
//                      temperature error, digit 2 LD current-limit error,
//                      digit 1 operation status (0 = complete)
//   *IDN?              SANTEC,TSL-550,<serial>,<firmware>
// It has no error queue: errorQueue() reports SU's error digits.
// The sweep (continuous, one way, a trigger pulse per step, the wavelength log):
//   SM1 continuous one-way, SZ1 one sweep, SS<nm> / SE<nm> start / end,
//   SN<nm/s> speed (1-100), TM3 trigger output at every step of TW<nm>,
//   SG start, SQ stop, SK 0 stopped / 1 running / 3 waiting / 4 going to the start,
//   TN points logged, TA the log (4 bytes per point, big-endian, 0.1 pm).
#include <cmath>
#include <cstdint>
#include <cstdio>

#include "laser.hpp"

namespace ringalign::devices::laser_detail {

namespace {

struct Status {
    bool ldOn = false;
    bool temperatureError = false;
    bool currentLimitError = false;
    int operation = 0;  // 0: complete
};

bool parseStatus(const std::string& reply, Status& status) {
    std::string digits = reply;
    status.ldOn = !digits.empty() && digits[0] == '-';
    if (status.ldOn) digits.erase(0, 1);
    if (digits.size() != 6) return false;
    for (char c : digits)
        if (c < '0' || c > '9') return false;
    status.temperatureError = digits[3] != '0';
    status.currentLimitError = digits[4] != '0';
    status.operation = digits[5] - '0';
    return true;
}

class Tsl550 : public SerialLaser {
public:
    Tsl550(std::unique_ptr<Transport> transport, const LaserOptions& options)
        : SerialLaser("santec-tsl550", std::move(transport), options, '\r') {
        identify("TSL-550", "a Santec TSL-550");
        range_ = {1500.0, 1630.0};
        powerRange_ = {0.02, 20.0};
        commandedOutput_ = status().ldOn;
    }

    double wavelengthNm() override { return queryNumber("WA", 1000, 2000); }
    double powerMw() override { return queryNumber("LP", 0, 1000); }
    bool outputOn() override { return status().ldOn; }

    std::vector<std::string> errorQueue() override {
        const Status s = status();
        std::vector<std::string> errors;
        if (s.temperatureError) errors.push_back("SU digit 3: laser diode temperature error");
        if (s.currentLimitError) errors.push_back("SU digit 2: laser diode current limit error");
        return errors;
    }

    SweepSpeedRange sweepSpeedRange() const override { return {1.0, 100.0}; }

    void configureSweep(const SweepPlan& plan) override {
        checkSweepPlan(plan);
        command_("SM1");
        command_("SZ1");
        command_(formatted("SS%.4f", plan.startNm));
        command_(formatted("SE%.4f", plan.stopNm));
        command_(formatted("SN%.1f", plan.speedNmPerS));
        command_("TM3");
        command_(formatted("TW%.4f", plan.stepNm));
        // a setting's answer may be the value from before: read each back
        expectSetting("SS", plan.startNm, 2e-4);
        expectSetting("SE", plan.stopNm, 2e-4);
        expectSetting("SN", plan.speedNmPerS, 0.051);
        expectSetting("TW", plan.stepNm, 2e-4);
        expectSetting("SM", 1, 0);
        expectSetting("TM", 3, 0);
        checkErrors();
    }
    void startSweep() override { command_("SG"); }
    bool sweepRunning() override { return queryNumber("SK", 0, 9) != 0; }
    void stopSweep() override { command_("SQ"); }
    int loggedPoints() override { return static_cast<int>(queryNumber("TN", 0, 65535)); }
    std::vector<double> loggedWavelengthsNm(const std::vector<int>& pulses) override {
        const int n = loggedPoints();
        const std::string bytes = queryBytes(
            "TA", 4u * static_cast<size_t>(n), std::chrono::milliseconds(1000 + static_cast<long>(linkSeconds(4.0 * n) * 1e3)));
        std::vector<double> out;
        for (int k : pulses) {
            if (k < 0 || k >= n) throw DeviceError(where() + ": pulse " + std::to_string(k) + " is not in the log");
            std::uint32_t v = 0;
            for (int i = 0; i < 4; ++i) v = (v << 8) | static_cast<unsigned char>(bytes[4 * k + i]);
            out.push_back(v * 1e-4);
        }
        return out;
    }
    double logReadSeconds(const std::vector<int>&, int points) const override { return linkSeconds(4.0 * points + 12); }

protected:
    void sendWavelength(double nm) override { command_(formatted("WA%.4f", nm)); }
    void sendPower(double mw) override { command_(formatted("LP%.2f", mw)); }
    void sendOutput(bool on) override { command_(on ? "LO" : "LF"); }
    bool busy(std::chrono::milliseconds replyTimeout) override {
        Status s;
        query("SU", [&](const std::string& reply) { return parseStatus(reply, s); }, replyTimeout);
        return s.operation != 0;
    }
    // LP reads the live output: comparable with the setting only while the
    // diode is on and idle.
    bool powerReadbackComparable() override {
        const Status s = status();
        return s.ldOn && s.operation == 0;
    }

private:
    void expectSetting(const std::string& query, double expected, double tolerance) {
        const double value = queryNumber(query, -1e9, 1e9);
        if (std::abs(value - expected) > tolerance)
            throw DeviceError(where() + ": " + query + " reads " + formatted("%.4f", value) + ", expected " +
                              formatted("%.4f", expected));
    }
    Status status() {
        Status s;
        query("SU", [&](const std::string& reply) { return parseStatus(reply, s); });
        return s;
    }
    // A command whose one-line answer carries no information: read it to stay
    // in step, whatever it says.
    void command_(const std::string& command) {
        query(command, [](const std::string&) { return true; });
    }
};

}  // namespace

std::unique_ptr<TunableLaser> makeTsl550(std::unique_ptr<Transport> transport, const LaserOptions& options) {
    return std::make_unique<Tsl550>(std::move(transport), options);
}

}  // namespace ringalign::devices::laser_detail
