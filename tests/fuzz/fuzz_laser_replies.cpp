// libFuzzer: every laser driver's reply parsing, and every laser emulation's
// command parsing.
//
// Input byte 0 chooses what is fuzzed: 0-2 a driver (santec-tsl570,
// keysight-8164b, santec-tsl550) whose instrument "sends" the remaining bytes,
// 3 the three emulations, each fed the remaining bytes as command lines.
// Whatever arrives, a driver may only throw DeviceError (or InputError for a
// refused setting), an emulation nothing at all; the sanitizers catch the rest.
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <string>

#include "laser.hpp"
#include "laser_emulation.hpp"

using namespace ringalign;
using namespace ringalign::devices;

namespace {

// The instrument's side of the link, replayed from the fuzz input: what the
// driver writes is dropped, reads take the input line by line; once the input
// is used up the instrument is silent (LinkTimeout at once).
class ReplayTransport : public Transport {
public:
    explicit ReplayTransport(std::string bytes) : bytes_(std::move(bytes)) {}
    std::string name() const override { return "fuzz input"; }
    void write(const std::string&, std::chrono::milliseconds) override {
        // Bounds the work per input even if a driver kept writing forever.
        if (++writes_ > 10000) throw LinkClosed("fuzz input: too many writes");
    }
    std::string readLine(char terminator, std::chrono::milliseconds, size_t maxLength) override {
        const size_t end = bytes_.find(terminator, position_);
        if (end == std::string::npos) {
            position_ = bytes_.size();
            throw LinkTimeout("fuzz input: no complete line");
        }
        if (end + 1 - position_ > maxLength) {
            position_ += maxLength;
            throw DeviceError("fuzz input: line too long");
        }
        std::string line = bytes_.substr(position_, end + 1 - position_);
        position_ = end + 1;
        return line;
    }
    std::string readBytes(size_t count, std::chrono::milliseconds) override {
        if (bytes_.size() - position_ < count) {
            position_ = bytes_.size();
            throw LinkTimeout("fuzz input: too few bytes");
        }
        std::string out = bytes_.substr(position_, count);
        position_ += count;
        return out;
    }
    void discardInput() override {}
    void close() override {}

private:
    std::string bytes_;
    size_t position_ = 0;
    long writes_ = 0;
};

void exerciseDriver(const std::string& model, const std::string& replies) {
    LaserOptions options;
    options.replyTimeout = std::chrono::milliseconds(1);
    options.pollInterval = std::chrono::milliseconds(0);
    try {
        auto laser = makeLaser(model, std::make_unique<ReplayTransport>(replies), options);
        const auto attempt = [](auto&& operation) {
            try {
                operation();
            } catch (const DeviceError&) {
            } catch (const InputError&) {
            }
        };
        attempt([&] { laser->wavelengthNm(); });
        attempt([&] { laser->setWavelengthNm(1550.5); });
        attempt([&] { laser->powerMw(); });
        attempt([&] { laser->setPowerMw(1.0); });
        attempt([&] { laser->setOutput(true); });
        attempt([&] { laser->outputOn(); });
        attempt([&] { laser->waitUntilSettled(std::chrono::milliseconds(2)); });
        attempt([&] { laser->errorQueue(); });
        attempt([&] { laser->checkErrors(); });
        attempt([&] { laser->configureSweep(SweepPlan{1549.0, 1551.0, 0.01, 10.0}); });
        attempt([&] { laser->startSweep(); });
        attempt([&] { laser->sweepRunning(); });
        attempt([&] { laser->loggedPoints(); });
        attempt([&] { laser->loggedWavelengthsNm({0, 1, 100}); });
        attempt([&] { laser->stopSweep(); });
    } catch (const DeviceError&) {
        // connecting failed: a clear error is the right outcome
    }
}

void exerciseEmulations(const std::string& commands) {
    auto now = std::chrono::steady_clock::time_point{} + std::chrono::hours(1);
    LaserEmulationOptions options;
    options.clock = [&now] { return now; };
    for (const auto& model : laserModelNames()) {
        auto laser = makeLaserEmulation(model, options);
        size_t start = 0;
        while (start <= commands.size()) {
            size_t end = commands.find_first_of("\r\n", start);
            if (end == std::string::npos) end = commands.size();
            laser->handle(commands.substr(start, end - start));
            now += std::chrono::milliseconds(7);
            start = end + 1;
        }
        (void)laser->emittedWavelengthNm();
        (void)laser->emittedPowerMw();
        laser->injectFault(LaserFault::LdTemperature);
        laser->handle(":SYST:ERR?");
        laser->handle("SU");
    }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    if (size < 1) return 0;
    const std::string rest(reinterpret_cast<const char*>(data) + 1, size - 1);
    const unsigned selector = data[0] % 4;
    if (selector < 3) {
        exerciseDriver(laserModelNames()[selector], rest);
    } else {
        exerciseEmulations(rest);
    }
    return 0;
}
