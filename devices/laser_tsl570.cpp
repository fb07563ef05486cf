// Santec TSL-570 over its SCPI command set, CR terminated.
// Commands and replies as in the TSL-570 manual's SCPI section and the
// drivers that use it (santec-corporation/Santec_USB_Control_Scripts
// tsl_570.py; the QMI project's Santec_Tsl570 driver):
//   :WAV <nm> / :WAV?        wavelength in nm after :WAV:UNIT 0
//   :WAV:MIN? / :WAV:MAX?    tuning range (1480-1640 nm on the C+L model)
//   :POW <p> / :POW?         power setting, mW after :POW:UNIT 1 (0.04-20 mW)
//   :POW:STAT 1|0 / ?        laser diode on/off; reads 0 until the LD is up
//   *OPC?                    0 while an operation is in progress, 1 when done
//   :SYST:ERR?               <code>,"<text>"; 0,"No error" when empty
//   :SYST:ALER?              hardware alerts, "No alerts." when none
// The sweep (continuous, one way, a trigger pulse per step, the wavelength log):
//   :WAV:SWE:MOD 1           continuous one-way (0 step one-way, 2/3 two-way)
//   :WAV:SWE:CYCL 1          one sweep
//   :WAV:SWE:STAR / :STOP    nm;  :WAV:SWE:SPE  nm/s (1-200)
//   :TRIG:OUTP 3             trigger output at every step of :TRIG:OUTP:STEP <nm>
//   :WAV:SWE:STAT 1 | 0 / ?  start / stop; 0 stopped, 1 running, 3 standby, 4 preparing
//   :READ:POIN? / :READ:DAT? points logged / the log as a definite-length block
//                            (4-byte integers of 0.1 pm in the legacy command set,
//                            8-byte doubles in metres in SCPI: told apart by size)
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>

#include "laser.hpp"

namespace ringalign::devices::laser_detail {

namespace {

class Tsl570 : public SerialLaser {
public:
    Tsl570(std::unique_ptr<Transport> transport, const LaserOptions& options)
        : SerialLaser("santec-tsl570", std::move(transport), options, '\r') {
        identify("TSL-570", "a Santec TSL-570");
        send("*CLS");
        send(":WAV:UNIT 0");
        send(":POW:UNIT 1");
        range_.min = queryNumber(":WAV:MIN?", 1000, 2000);
        range_.max = queryNumber(":WAV:MAX?", range_.min, 2000);
        powerRange_ = {0.04, 20.0};  // -15 to +13 dBm, TSL-570 data sheet
        commandedOutput_ = outputOn();
    }

    double wavelengthNm() override { return queryNumber(":WAV?", 1000, 2000); }
    double powerMw() override { return queryNumber(":POW?", 0, 1000); }
    bool outputOn() override {
        bool on = false;
        query(":POW:STAT?", [&](const std::string& reply) { return parseOnOff(reply, on); });
        return on;
    }

    std::vector<std::string> errorQueue() override {
        std::vector<std::string> entries = drainScpiErrors(":SYST:ERR?");
        for (int i = 0; i < 32; ++i) {
            std::string alert;
            query(":SYST:ALER?", [&](const std::string& reply) {
                // "No alerts." or "No<nn>.,<text>" (one alert per query).
                if (reply.size() < 4 || reply.compare(0, 2, "No") != 0) return false;
                alert = reply;
                return true;
            });
            if (alert == "No alerts.") break;
            entries.push_back("alert " + alert);
        }
        return entries;
    }

    SweepSpeedRange sweepSpeedRange() const override { return {1.0, 200.0}; }

    void configureSweep(const SweepPlan& plan) override {
        checkSweepPlan(plan);
        send(":WAV:SWE:MOD 1");
        send(":WAV:SWE:CYCL 1");
        send(formatted(":WAV:SWE:STAR %.4f", plan.startNm));
        send(formatted(":WAV:SWE:STOP %.4f", plan.stopNm));
        send(formatted(":WAV:SWE:SPE %.1f", plan.speedNmPerS));
        send(":TRIG:OUTP 3");
        send(formatted(":TRIG:OUTP:STEP %.4f", plan.stepNm));
        expectSetting(":WAV:SWE:MOD?", 1, 0);
        expectSetting(":TRIG:OUTP?", 3, 0);
        expectSetting(":WAV:SWE:STAR?", plan.startNm, 2e-4);
        expectSetting(":WAV:SWE:STOP?", plan.stopNm, 2e-4);
        expectSetting(":WAV:SWE:SPE?", plan.speedNmPerS, 0.051);
        expectSetting(":TRIG:OUTP:STEP?", plan.stepNm, 2e-4);
        checkErrors();
    }
    void startSweep() override { send(":WAV:SWE:STAT 1"); }
    bool sweepRunning() override { return queryNumber(":WAV:SWE:STAT?", 0, 4) != 0; }
    void stopSweep() override { send(":WAV:SWE:STAT 0"); }
    int loggedPoints() override { return static_cast<int>(queryNumber(":READ:POIN?", 0, 1e6)); }
    std::vector<double> loggedWavelengthsNm(const std::vector<int>& pulses) override {
        const int n = loggedPoints();
        const std::string block =
            queryBlock(":READ:DAT?", std::chrono::milliseconds(1000 + static_cast<long>(linkSeconds(8.0 * n) * 1e3)));
        const bool legacy = block.size() == 4u * static_cast<size_t>(n);
        if (!legacy && block.size() != 8u * static_cast<size_t>(n))
            throw DeviceError(where() + ": the wavelength log holds " + std::to_string(block.size()) + " bytes for " +
                              std::to_string(n) + " points");
        std::vector<double> out;
        for (int k : pulses) {
            if (k < 0 || k >= n) throw DeviceError(where() + ": pulse " + std::to_string(k) + " is not in the log");
            if (legacy) {
                std::int32_t v = 0;
                std::memcpy(&v, block.data() + 4 * k, 4);  // little-endian, as the host
                out.push_back(v * 1e-4);
            } else {
                double m = 0;
                std::memcpy(&m, block.data() + 8 * k, 8);
                out.push_back(m * 1e9);
            }
        }
        return out;
    }
    double logReadSeconds(const std::vector<int>&, int points) const override { return linkSeconds(4.0 * points + 24); }

protected:
    void sendWavelength(double nm) override { send(formatted(":WAV %.4f", nm)); }
    void sendPower(double mw) override { send(formatted(":POW %.2f", mw)); }
    void sendOutput(bool on) override { send(on ? ":POW:STAT 1" : ":POW:STAT 0"); }
    bool busy(std::chrono::milliseconds replyTimeout) override { return !operationComplete(replyTimeout); }

private:
    void expectSetting(const std::string& query, double expected, double tolerance) {
        const double value = queryNumber(query, -1e9, 1e9);
        if (std::abs(value - expected) > tolerance)
            throw DeviceError(where() + ": " + query + " reads " + formatted("%.4f", value) + ", expected " +
                              formatted("%.4f", expected));
    }
};

}  // namespace

std::unique_ptr<TunableLaser> makeTsl570(std::unique_ptr<Transport> transport, const LaserOptions& options) {
    return std::make_unique<Tsl570>(std::move(transport), options);
}

}  // namespace ringalign::devices::laser_detail
