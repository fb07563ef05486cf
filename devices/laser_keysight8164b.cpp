// Keysight (Agilent) 8164B lightwave measurement system, tunable laser module
// in slot 0 (the back-loadable laser slot), SCPI, LF terminated. Commands as in
// the 8164B/816x programming guide and the drivers that use it (e.g.
// christina-chang-tw/PyOctal agilent816xB.py):
//   :sour0:wav 1550.0000NM    wavelength (a bare number would mean metres)
//   :sour0:wav? [MIN|MAX]     reply in metres: +1.55000000E-006
//   :sour0:pow:unit W         linear power unit, then
//   :sour0:pow 1.00MW / ?     power, the query answers in watts
//   :sour0:pow? MIN|MAX       power limits of the installed module
//   :sour0:pow:stat 1|0 / ?   laser output on/off
//   *OPC?                     1 once pending operations are complete
//   :system:error?            <code>,"<text>"; +0,"No error" when empty
// The sweep (continuous, one way, lambda logging, a trigger per step):
//   :sour0:wav:swe:mode CONT / :rep ONEW / :cycl 1
//   :sour0:wav:swe:star|stop|step <x>NM, :spe <x>NM/S   queries answer in m, m/s
//   :sour0:wav:swe:llog 1     lambda logging (needs CONT, one cycle)
//   :trig0:outp STF           a pulse when each sweep step finishes
//   :sour0:wav:swe:chec?      0,OK when the settings can sweep
//   :sour0:wav:swe:stat 1|0 / ?   start / stop; +1 while sweeping
//   :sour0:read:poin? llog    points logged
//   :sour0:read:data:block? llog,<offset>,<count>  part of the log (8-byte doubles, m)
#include <cmath>
#include <cstdio>
#include <cstring>

#include "laser.hpp"

namespace ringalign::devices::laser_detail {

namespace {

class Keysight8164b : public SerialLaser {
public:
    Keysight8164b(std::unique_ptr<Transport> transport, const LaserOptions& options)
        : SerialLaser("keysight-8164b", std::move(transport), options, '\n') {
        identify("8164", "a Keysight 8164B");
        send("*CLS");
        send(":sour0:pow:unit W");
        range_.min = queryNumber(":sour0:wav? MIN", 1e-6, 2e-6) * 1e9;
        range_.max = queryNumber(":sour0:wav? MAX", range_.min * 1e-9, 2e-6) * 1e9;
        powerRange_.min = queryNumber(":sour0:pow? MIN", 0, 1) * 1e3;
        powerRange_.max = queryNumber(":sour0:pow? MAX", powerRange_.min * 1e-3, 1) * 1e3;
        commandedOutput_ = outputOn();
    }

    double wavelengthNm() override { return queryNumber(":sour0:wav?", 1e-6, 2e-6) * 1e9; }
    double powerMw() override { return queryNumber(":sour0:pow?", 0, 1) * 1e3; }
    bool outputOn() override {
        bool on = false;
        query(":sour0:pow:stat?", [&](const std::string& reply) { return parseOnOff(reply, on); });
        return on;
    }
    std::vector<std::string> errorQueue() override { return drainScpiErrors(":system:error?"); }

    SweepSpeedRange sweepSpeedRange() const override { return {0.5, 80.0}; }

    void configureSweep(const SweepPlan& plan) override {
        checkSweepPlan(plan);
        send(":sour0:wav:swe:mode CONT");
        send(":sour0:wav:swe:rep ONEW");
        send(":sour0:wav:swe:cycl 1");
        send(formatted(":sour0:wav:swe:star %.4fNM", plan.startNm));
        send(formatted(":sour0:wav:swe:stop %.4fNM", plan.stopNm));
        send(formatted(":sour0:wav:swe:step %.4fNM", plan.stepNm));
        send(formatted(":sour0:wav:swe:spe %.4fNM/S", plan.speedNmPerS));
        send(":sour0:wav:swe:llog 1");
        send(":trig0:outp STF");
        const std::string check = query(":sour0:wav:swe:chec?", [](const std::string& r) { return r.find(',') != std::string::npos; });
        if (check.rfind("0,", 0) != 0 && check.rfind("+0,", 0) != 0)
            throw DeviceError(where() + ": the sweep settings do not check out: " + printable(check));
        expectNm(":sour0:wav:swe:star?", plan.startNm);
        expectNm(":sour0:wav:swe:stop?", plan.stopNm);
        expectNm(":sour0:wav:swe:step?", plan.stepNm);
        checkErrors();
    }
    void startSweep() override { send(":sour0:wav:swe:stat 1"); }
    bool sweepRunning() override {
        bool on = false;
        query(":sour0:wav:swe:stat?", [&](const std::string& reply) { return parseOnOff(reply, on); });
        return on;
    }
    void stopSweep() override { send(":sour0:wav:swe:stat 0"); }
    int loggedPoints() override { return static_cast<int>(queryNumber(":sour0:read:poin? llog", 0, 1e6)); }
    std::vector<double> loggedWavelengthsNm(const std::vector<int>& pulses) override {
        std::vector<double> out;
        for (int k : pulses) {  // one block per pulse: a few bytes each, however long the log
            const std::string block = queryBlock(":sour0:read:data:block? llog," + std::to_string(k) + ",1",
                                                 options_.replyTimeout);
            if (block.size() != 8) throw DeviceError(where() + ": log point " + std::to_string(k) + " is not 8 bytes");
            double m = 0;
            std::memcpy(&m, block.data(), 8);  // little-endian, as the host
            out.push_back(m * 1e9);
        }
        return out;
    }
    double logReadSeconds(const std::vector<int>& pulses, int) const override {
        return linkSeconds(60.0 * static_cast<double>(pulses.size()));
    }

protected:
    void sendWavelength(double nm) override { send(formatted(":sour0:wav %.4fNM", nm)); }
    void sendPower(double mw) override { send(formatted(":sour0:pow %.2fMW", mw)); }  // SCPI: MW is milliwatt
    void sendOutput(bool on) override { send(on ? ":sour0:pow:stat 1" : ":sour0:pow:stat 0"); }
    bool busy(std::chrono::milliseconds replyTimeout) override { return !operationComplete(replyTimeout); }

private:
    void expectNm(const std::string& query, double nm) {
        const double value = queryNumber(query, 0, 1) * 1e9;
        if (std::abs(value - nm) > 2e-4)
            throw DeviceError(where() + ": " + query + " reads " + formatted("%.4f nm", value) + ", expected " +
                              formatted("%.4f nm", nm));
    }
};

}  // namespace

std::unique_ptr<TunableLaser> makeKeysight8164b(std::unique_ptr<Transport> transport, const LaserOptions& options) {
    return std::make_unique<Keysight8164b>(std::move(transport), options);
}

}  // namespace ringalign::devices::laser_detail
