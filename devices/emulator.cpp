#include "emulator.hpp"

#include <cmath>
#include <random>

#include "laser.hpp"  // laserLink: the baud rate each model's driver opens
#include "ringalign_due/src/board_protocol.hpp"

namespace ringalign::devices {

using namespace std::chrono;

// The board's pins, bound to the simulated chip instead of SPI and the ADC.
class Emulator::ChipPins : public ringalign_fw::BoardHardware, public ringalign_fw::ReplySink {
public:
    ChipPins(const ChipSpec& spec, std::uint64_t seed, const LaserEmulation& laser, const DriftProfile& drift,
             std::uint64_t driftSeed)
        : spec_(spec), seed_(seed), laser_(laser), codes_(spec.ringCount(), 0.0), start_(steady_clock::now()),
          temperature_(drift, driftSeed) {}

    void applyCodes(const uint16_t* codes, int count) override {
        std::lock_guard<std::mutex> lock(mutex_);
        for (int i = 0; i < count && i < static_cast<int>(codes_.size()); ++i) codes_[i] = codes[i];
    }
    void settle(uint16_t) override {}  // the simulated heaters settle at once
    void sampleAdc(uint32_t samples, uint32_t* dropSum, uint32_t* thruSum) override {
        *dropSum = *thruSum = 0;
        const double powerMw = laser_.emittedPowerMw();
        if (!(powerMw > 0)) return;  // diode off: dark
        SimulatedChip& chip = chipFor(powerMw);
        double laserShiftNm = 0;
        chip.setTemperatureChangeK(driftNow(laserShiftNm));
        const double wavelengthNm =
            (edgeWavelengthNm_ > 0 ? edgeWavelengthNm_ : laser_.emittedWavelengthNm()) + laserShiftNm;
        const std::vector<double> codes = heaterCodes();
        const DetectorChain& d = spec_.detector;
        const double levels = std::ldexp(1.0, d.adcBits) - 1.0;
        for (uint32_t k = 0; k < samples; ++k) {  // one conversion each: the chip's chain with 1 sample
            const Reading r = chip.read(wavelengthNm, codes);
            *dropSum += static_cast<uint32_t>(std::lround(r.drop / d.adcFullScaleV * levels));
            *thruSum += static_cast<uint32_t>(std::lround(r.thru / d.adcFullScaleV * levels));
        }
    }
    uint32_t nowMs() override {
        return static_cast<uint32_t>(duration_cast<milliseconds>(steady_clock::now() - start_).count());
    }
    void write(const char* bytes, size_t count) override { reply.append(bytes, count); }

    std::vector<double> heaterCodes() const {
        std::lock_guard<std::mutex> lock(mutex_);
        return codes_;
    }

    std::string reply;  // the protocol's output for the request being answered
    // While a trigger edge is sampled: the wavelength at that edge's instant
    // (edges are delivered in the board's own thread, a little after they happen).
    double edgeWavelengthNm_ = 0;

    // The drift profile at the time since start: the temperature change, and the laser's shift.
    double driftNow(double& laserShiftNm) {
        std::lock_guard<std::mutex> lock(driftMutex_);
        const double k = temperature_.advanceTo(duration<double>(steady_clock::now() - start_).count());
        laserShiftNm = temperature_.laserShiftNm();
        return k;
    }

private:
    // The chip as lit by `powerMw`: the chain's laser power follows the laser;
    // photodiode noise is a current, so its absolute size stays put.
    SimulatedChip& chipFor(double powerMw) {
        if (!chip_ || std::abs(powerMw - chipPowerMw_) > 1e-12 * powerMw) {
            ChipSpec lit = spec_;
            lit.detector.samplesPerRead = 1;
            lit.detector.laserPowerMw = powerMw;
            lit.detector.noiseFraction =
                std::min(0.99, spec_.detector.noiseFraction * spec_.detector.laserPowerMw / powerMw);
            chip_ = std::make_unique<SimulatedChip>(lit, seed_ + rebuilds_++);
            chipPowerMw_ = powerMw;
        }
        return *chip_;
    }

    ChipSpec spec_;
    std::uint64_t seed_;
    const LaserEmulation& laser_;
    std::unique_ptr<SimulatedChip> chip_;
    double chipPowerMw_ = 0;
    std::uint64_t rebuilds_ = 0;
    mutable std::mutex mutex_;
    std::vector<double> codes_;
    steady_clock::time_point start_;
    std::mutex driftMutex_;
    ChipTemperature temperature_;
};

Emulator::Emulator(EmulatorOptions options) : options_(std::move(options)) {
    options_.chip.validate();
    laserEmulation_ = makeLaserEmulation(options_.laserModel, options_.laser);
    if (!options_.boardLink.empty()) boardPty_.linkAt(options_.boardLink);
    if (!options_.laserLink.empty()) laserPty_.linkAt(options_.laserLink);
    board_ = boardPty_.takeDeviceSide("emulated board");
    laser_ = laserPty_.takeDeviceSide("emulated laser");
    pins_ = std::make_unique<ChipPins>(options_.chip, options_.noiseSeed, *laserEmulation_, options_.drift,
                                       options_.driftSeed);
    if (options_.pacedLinks) {
        const int laserBaud = options_.laserBaud > 0 ? options_.laserBaud : laserLink(options_.laserModel).serial.baud;
        boardTx_ = boardRx_ = LinePacer(options_.boardBaud);
        laserTx_ = laserRx_ = LinePacer(laserBaud);
    }
}

Emulator::~Emulator() { stop(); }

int Emulator::codeLimit() const {
    const ChipSpec& c = options_.chip;
    return static_cast<int>(std::floor(c.voltageLimitV / c.vMax * c.codeMax() + 1e-9));
}

std::string Emulator::boardPath() const {
    return boardPty_.linkPath().empty() ? boardPty_.clientPath() : boardPty_.linkPath();
}
std::string Emulator::laserPath() const {
    return laserPty_.linkPath().empty() ? laserPty_.clientPath() : laserPty_.linkPath();
}
long Emulator::laserRequests() const { return laserEmulation_->commandCount(); }
double Emulator::laserWavelengthNm() const { return laserEmulation_->emittedWavelengthNm(); }
double Emulator::temperatureChangeK() const {
    double laserShiftNm = 0;
    return pins_->driftNow(laserShiftNm);
}
std::optional<SweepTimeline> Emulator::laserSweep() const { return laserEmulation_->sweepTimeline(); }

std::vector<int> Emulator::heaterCodes() const {
    std::vector<int> out;
    for (double c : pins_->heaterCodes()) out.push_back(static_cast<int>(c));
    return out;
}

void Emulator::start() {
    if (boardThread_.joinable()) return;
    stop_ = false;
    boardThread_ = std::thread([this] { serveBoard(); });
    laserThread_ = std::thread([this] { serveLaser(); });
}

void Emulator::stop() {
    stop_ = true;
    if (boardThread_.joinable()) boardThread_.join();
    if (laserThread_.joinable()) laserThread_.join();
}

void Emulator::sendBoardReply(const std::string& reply) {
    const EmulatorFaults& f = options_.faults;
    const long n = ++boardRequests_;
    if (options_.latency.count() > 0) std::this_thread::sleep_for(options_.latency);
    if (f.delayEvery > 0 && n % f.delayEvery == 0) std::this_thread::sleep_for(f.delay);
    try {
        if (f.staleEvery > 0 && n % f.staleEvery == 0 && !lastBoardReply_.empty())
            boardTx_.write(*board_, lastBoardReply_, seconds(1));  // a late answer to the previous request
        if (f.garbageEvery > 0 && n % f.garbageEvery == 0) {
            const bool ownLine = (n / f.garbageEvery) % 2 == 1;
            boardTx_.write(*board_, ownLine ? std::string("\x13\xfe@~ garbage\n") : std::string("\x7f\x02#!"),
                           seconds(1));
        }
        boardTx_.write(*board_, reply, seconds(1));
    } catch (const LinkTimeout&) {
        // nobody reads (the client went away mid-request): the reply is lost, as on a real line
    }
    lastBoardReply_ = reply;
    if (f.closeBoardAfter >= 0 && n >= f.closeBoardAfter) {  // the cable is pulled
        board_->close();
        boardPty_.removeLink();
        boardClosed_ = true;
    }
}

void Emulator::serveBoard() {
    const ChipSpec& c = options_.chip;
    ringalign_fw::BoardConfig config;
    config.name = "ringalign-emulated-due";
    config.channels = static_cast<uint8_t>(c.ringCount());
    config.dacBits = static_cast<uint8_t>(c.dacBits);
    config.dacFullScaleMv = static_cast<uint16_t>(std::lround(c.vMax * 1000));
    config.adcBits = static_cast<uint8_t>(c.detector.adcBits);
    config.adcRefMv = static_cast<uint16_t>(std::lround(c.detector.adcFullScaleV * 1000));
    config.codeLimit = static_cast<uint16_t>(codeLimit());
    config.settleUs = 0;
    ringalign_fw::BoardProtocol protocol(config, *pins_, *pins_);
    if (options_.faults.closeBoardAfter == 0) sendBoardReply("");  // hung up before the first request
    try {
        while (!stop_ && !boardClosed_) {
            const std::string bytes = board_->readAvailable(milliseconds(2));
            for (char ch : bytes) {
                const auto received = boardRx_.reserve(1);
                if (ch == '\n') {  // the line is complete when its last byte has come down the cable
                    std::this_thread::sleep_until(received);
                    deliverTriggerEdges(protocol);
                }
                protocol.feed(ch);
                if (!pins_->reply.empty()) {
                    std::string reply;
                    reply.swap(pins_->reply);
                    sendBoardReply(reply);
                    if (boardClosed_) break;
                }
            }
            deliverTriggerEdges(protocol);
            protocol.tick();
        }
    } catch (const DeviceError&) {
        boardClosed_ = true;  // the client side cannot close a pty pair we hold: only our own faults end here
    }
}

void Emulator::deliverTriggerEdges(ringalign_fw::BoardProtocol& protocol) {
    const std::optional<SweepTimeline> sweep = laserEmulation_->sweepTimeline();
    if (!sweep) return;
    if (sweep->run != edgeSweep_) {
        edgeSweep_ = sweep->run;
        edgesDelivered_ = 0;
    }
    if (options_.faults.triggerCableMissing) return;
    const int due = sweep->edgesBy(steady_clock::now());
    for (; edgesDelivered_ < due; ++edgesDelivered_) {
        pins_->edgeWavelengthNm_ = sweep->wavelengthAtEdgeNm(edgesDelivered_);
        protocol.triggerEdge();
    }
    pins_->edgeWavelengthNm_ = 0;
}

void Emulator::serveLaser() {
    const char terminator = laserEmulation_->terminator();
    std::string line;
    try {
        while (!stop_) {
            const std::string bytes = laser_->readAvailable(milliseconds(5));
            for (char ch : bytes) {
                const auto received = laserRx_.reserve(1);
                if (ch != terminator && ch != '\n' && ch != '\r') {
                    if (line.size() < 256) line += ch;  // an instrument's input buffer is bounded too
                    continue;
                }
                if (line.empty()) continue;
                std::this_thread::sleep_until(received);
                const auto reply = laserEmulation_->handle(line);
                line.clear();
                if (options_.faults.laserFaultAfter >= 0 &&
                    laserEmulation_->commandCount() == options_.faults.laserFaultAfter)
                    laserEmulation_->injectFault(LaserFault::LdTemperature);
                if (!reply) continue;
                if (options_.latency.count() > 0) std::this_thread::sleep_for(options_.latency);
                try {
                    laserTx_.write(*laser_, *reply + terminator, seconds(2));
                } catch (const LinkTimeout&) {
                    // nobody reads: the reply is lost, the laser keeps serving
                }
            }
        }
    } catch (const DeviceError&) {
    }
}

}  // namespace ringalign::devices
