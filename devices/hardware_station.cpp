#include "hardware_station.hpp"

#include <algorithm>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <thread>

#include "error.hpp"

using ringalign::devices::laser_detail::formatted;

namespace ringalign::devices {

HardwareStation::HardwareStation(std::unique_ptr<BoardClient> board, std::unique_ptr<TunableLaser> laser,
                                 const HardwareStationOptions& options)
    : board_(std::move(board)), laser_(std::move(laser)), options_(options) {
    if (!board_ || !laser_) throw DeviceError("hardware station needs a board and a laser");
    const BoardInfo& info = board_->info();
    rings_ = options_.rings > 0 ? options_.rings : info.channels;
    if (rings_ > info.channels)
        throw InputError("hardware station: " + std::to_string(rings_) + " rings but the board drives only " +
                         std::to_string(info.channels) + " heaters");
    codeMax_ = std::ldexp(1.0, info.dacBits) - 1.0;
    limitCode_ = info.codeLimit;
    if (options_.voltageLimitV >= 0) {
        const int byVoltage = static_cast<int>(std::floor(options_.voltageLimitV / info.dacFullScaleV * codeMax_ + 1e-9));
        limitCode_ = std::clamp(byVoltage, 0, limitCode_);
    }
    // The board keeps its codes across a clean disconnect (an aligned filter
    // stays aligned): read them and keep them, never above the limit.
    applied_ = board_->codes();
    std::string clamped;
    for (int i = 0; i < info.channels; ++i) {
        if (applied_[i] <= limitCode_) continue;
        clamped += (clamped.empty() ? "" : ", ") + std::string("heater ") + std::to_string(i + 1) + " code " +
                   std::to_string(applied_[i]) + " -> " + std::to_string(limitCode_);
        applied_[i] = limitCode_;
    }
    if (!clamped.empty()) {
        board_->setCodes(applied_);
        connectNote_ = "board " + board_->port() + " held codes above the heater limit (" + formatted("%.3f", voltageLimitV()) +
                       " V), clamped: " + clamped;
    }
    codes_.assign(applied_.begin(), applied_.begin() + rings_);
    if (options_.watchdogMs > 0) board_->setWatchdogMs(options_.watchdogMs);
    laser_->setPowerMw(options_.laserPowerMw);
    laser_->setOutput(true);
    laser_->waitUntilSettled(options_.laserSettleTimeout);
    laser_->checkErrors();
    wavelengthNm_ = laser_->wavelengthNm();
}

std::unique_ptr<HardwareStation> HardwareStation::open(const std::string& boardPort, const std::string& laserPort,
                                                       const std::string& laserModel,
                                                       const HardwareStationOptions& options,
                                                       const BoardOptions& boardOptions,
                                                       const LaserOptions& laserOptions) {
    const LaserLink link = laserLink(laserModel);  // InputError for an unknown model, before any port opens
    std::unique_ptr<Transport> boardLink = openTransport(boardPort, SerialSettings{});
    if (options.traffic) boardLink->setTrafficObserver(options.traffic, "board");
    auto board = std::make_unique<BoardClient>(std::move(boardLink), boardOptions);
    std::unique_ptr<Transport> laserLink = openTransport(laserPort, link.serial);
    if (options.traffic) laserLink->setTrafficObserver(options.traffic, "laser");
    auto laser = makeLaser(laserModel, std::move(laserLink), laserOptions);
    return std::make_unique<HardwareStation>(std::move(board), std::move(laser), options);
}

HardwareStation::~HardwareStation() {
    try {
        applyPending();
        if (options_.watchdogMs > 0) board_->setWatchdogMs(0);
    } catch (const std::exception&) {
        // link gone: the watchdog, or safeState() before us, has the heaters off
    }
}

int HardwareStation::clampCode(double code) const {
    if (!std::isfinite(code)) return 0;
    return static_cast<int>(std::clamp(std::round(code), 0.0, static_cast<double>(limitCode_)));
}

double HardwareStation::voltageForCode(double code) const {
    return std::clamp(code, 0.0, codeMax_) * board_->info().dacFullScaleV / codeMax_;
}

void HardwareStation::applyPending() {
    if (pending_.empty()) return;
    board_->setCodes(pending_);
    applied_.swap(pending_);
    pending_.clear();
}

void HardwareStation::whileNotReading(const std::function<void()>& work) {
    applyPending();
    const int watchdogMs = board_->info().watchdogMs;  // as the board has it now
    if (watchdogMs <= 0) return work();
    // Only this thread talks to the board until it is joined: `work` does not touch the station.
    std::mutex mutex;
    std::condition_variable wake;
    bool done = false;
    std::exception_ptr pingFailure;
    const auto interval = std::chrono::milliseconds(std::max(10, watchdogMs / 4));
    std::thread pinger([&] {
        std::unique_lock<std::mutex> lock(mutex);
        while (!wake.wait_for(lock, interval, [&] { return done; })) {
            try {
                board_->ping();
            } catch (...) {
                pingFailure = std::current_exception();
                return;  // the link is gone: the next request says so too
            }
        }
    });
    struct Join {
        std::mutex& mutex;
        std::condition_variable& wake;
        bool& done;
        std::thread& pinger;
        ~Join() {
            {
                std::lock_guard<std::mutex> lock(mutex);
                done = true;
            }
            wake.notify_one();
            pinger.join();
        }
    };
    {
        Join join{mutex, wake, done, pinger};
        work();
    }
    if (pingFailure) std::rethrow_exception(pingFailure);
}

void HardwareStation::setCodes(const std::vector<double>& codes) {
    if (static_cast<int>(codes.size()) != rings_)
        throw InputError(std::to_string(codes.size()) + " heater codes given for " + std::to_string(rings_) +
                         " rings");
    std::vector<int> next = applied_;
    for (int i = 0; i < rings_; ++i) next[i] = clampCode(codes[i]);
    pending_.clear();
    if (next != applied_) pending_ = next;
    for (int i = 0; i < rings_; ++i) codes_[i] = next[i];
}

Reading HardwareStation::read() {
    checkAbort();
    Reading r;
    if (pending_.empty()) {
        r = board_->read();
    } else {
        r = board_->setCodesAndRead(pending_);
        applied_.swap(pending_);
        pending_.clear();
    }
    recordRead(codes_, r);
    return r;
}

std::vector<Reading> HardwareStation::sweepRing(int ring, int first, int last, int step) {
    if (ring < 0 || ring >= rings_) throw InputError("sweep of ring " + std::to_string(ring) + ": no such ring");
    const std::vector<int> settings = sweepSettings(first, last, step);
    if (clampCode(first) != first || clampCode(settings.back()) != settings.back())
        return Objective::sweepRing(ring, first, last, step);  // beyond the limit: clamped step by step
    checkAbort();
    applyPending();  // the other rings hold their new settings during the sweep
    const std::vector<Reading> readings = board_->sweep(ring, first, settings.back(), step);
    applied_[ring] = settings.back();
    std::vector<double> stepCodes = codes_;
    for (size_t k = 0; k < readings.size(); ++k) {
        stepCodes[ring] = settings[k];
        recordRead(stepCodes, readings[k]);
    }
    codes_[ring] = settings.back();
    return readings;
}

void HardwareStation::setWavelengthNm(double wavelengthNm) {
    applyPending();
    laser_->setWavelengthNm(wavelengthNm);  // InputError outside the laser's range
    laser_->waitUntilSettled(options_.laserSettleTimeout);
    laser_->checkErrors();  // a laser fault stops the run here, not as a silent bad reading
    wavelengthNm_ = wavelengthNm;
}

const char* spectrumSweepName(SpectrumSweep sweep) { return sweep == SpectrumSweep::Swept ? "swept" : "stepped"; }

Spectrum HardwareStation::measureSpectrum(double startNm, double stopNm, int points) {
    if (points < 2 || !(stopNm > startNm)) throw InputError("spectrum: need stop > start and at least 2 points");
    return options_.sweep == SpectrumSweep::Swept ? measureSwept(startNm, stopNm, points)
                                                  : measureStepped(startNm, stopNm, points);
}

Spectrum HardwareStation::measureStepped(double startNm, double stopNm, int points) {
    if (options_.maxSpectrumPoints >= 2) points = std::min(points, options_.maxSpectrumPoints);
    applyPending();
    const double home = wavelengthNm_;
    Spectrum s;
    for (int i = 0; i < points; ++i) {
        checkAbort();
        const double nm = startNm + (stopNm - startNm) * i / (points - 1);
        laser_->setWavelengthNm(nm);
        laser_->waitUntilSettled(options_.laserSettleTimeout);
        appendPoint(s, nm, board_->read());
        if (spectrumProgress_ && (i % 8 == 7 || i + 1 == points)) spectrumProgress_(s, points);
    }
    setWavelengthNm(home);
    return s;
}

void HardwareStation::appendPoint(Spectrum& s, double wavelengthNm, const Reading& r) const {
    s.wavelengthNm.push_back(wavelengthNm);
    s.dropDb.push_back(powerToDb(r.drop / options_.detector.dropVoltsPerTransmission()));
    s.thruDb.push_back(powerToDb(r.thru / options_.detector.thruVoltsPerTransmission()));
}

void HardwareStation::safeState() {
    pending_.clear();
    board_->safe();
    applied_.assign(applied_.size(), 0);
    codes_.assign(rings_, 0.0);
}

std::string HardwareStation::description() const {
    const BoardInfo& info = board_->info();
    return "board " + board_->port() + " (" + info.name + " fw " + info.firmwareVersion + ") + " +
           laser_->modelName() + " (" + laser_->identity() + ")";
}

StationIdentity HardwareStation::identity() const {
    const BoardInfo& info = board_->info();
    return {info.name + " " + info.firmwareVersion, laser_->identity()};
}

}  // namespace ringalign::devices

namespace ringalign::devices {

namespace {
using Clock = std::chrono::steady_clock;
const char* const kTriggerCable =
    "check the trigger cable from the laser's trigger output to the board's trigger input (D2, through the level "
    "shifter)";
}  // namespace

Spectrum HardwareStation::measureSwept(double startNm, double stopNm, int points) {
    // The step on the laser's 0.1 pm grid, rounded down: at least `points` pulses over the span.
    SweepPlan plan;
    plan.startNm = std::round(startNm * 1e4) / 1e4;
    plan.stopNm = std::round(stopNm * 1e4) / 1e4;
    plan.stepNm = std::max(1e-4, std::floor((plan.stopNm - plan.startNm) / (points - 1) * 1e4 + 1e-6) / 1e4);
    const int capacity = board_->info().captureMaxPoints;
    if (capacity > 0 && plan.points() > capacity)
        throw InputError("spectrum: " + std::to_string(plan.points()) + " points, the board captures at most " +
                         std::to_string(capacity) + " per sweep");
    const SweepSpeedRange speeds = laser_->sweepSpeedRange();
    plan.speedNmPerS = std::clamp(std::floor(plan.stepNm * options_.triggerRateHz * 10) / 10, speeds.min, speeds.max);
    if (options_.sweepSpeedNmPerS > 0) {  // the profile's speed: the laser refuses one outside its range
        plan.speedNmPerS = options_.sweepSpeedNmPerS;
        if (plan.speedNmPerS / plan.stepNm > 1.5 * options_.triggerRateHz)
            throw InputError("spectrum: a sweep at " + std::to_string(plan.speedNmPerS) + " nm/s with a step of " +
                             std::to_string(plan.stepNm * 1e3) + " pm triggers the board faster than it captures (" +
                             std::to_string(static_cast<int>(1.5 * options_.triggerRateHz)) +
                             " pulses/s): slow the sweep or take fewer points");
    }
    if (plan.speedNmPerS / plan.stepNm > 1.5 * options_.triggerRateHz)
        throw InputError("spectrum: a step of " + std::to_string(plan.stepNm * 1e3) +
                         " pm is too fine for the board's trigger rate at the laser's slowest sweep speed");
    applyPending();
    const double home = wavelengthNm_;
    const bool newPlan = !configuredSweep_ || configuredSweep_->startNm != plan.startNm ||
                         configuredSweep_->stopNm != plan.stopNm || configuredSweep_->stepNm != plan.stepNm ||
                         configuredSweep_->speedNmPerS != plan.speedNmPerS;
    if (newPlan) {
        configuredSweep_.reset();
        laser_->configureSweep(plan);
        configuredSweep_ = plan;
    }
    // Wavelengths computed from the settings: reading the whole log over the
    // laser's link would take longer than the sweep (checked below).
    Spectrum s;
    const std::vector<Reading> readings = captureSweep(plan, [&](const std::vector<Reading>& chunk) {
        for (const Reading& r : chunk)
            appendPoint(s, plan.startNm + plan.stepNm * static_cast<double>(s.size()), r);
        if (spectrumProgress_) spectrumProgress_(s, plan.points());
    });
    checkSweepLog(plan, static_cast<int>(readings.size()), newPlan);
    setWavelengthNm(home);
    return s;
}

std::vector<Reading> HardwareStation::captureSweep(const SweepPlan& plan,
                                                   const std::function<void(const std::vector<Reading>&)>& chunkIn) {
    const int n = plan.points();
    const double sweepSeconds = (plan.stopNm - plan.startNm) / plan.speedNmPerS;
    // The board gives up by itself if the pulses stop: the sweep's time, twice, plus the laser's start.
    const auto boardTimeout = std::chrono::milliseconds(static_cast<long>(2000 * sweepSeconds) + 10000);
    board_->armCapture(n, options_.samplesPerEdge, boardTimeout);
    std::vector<Reading> readings;
    bool laserDone = false;
    try {
        laser_->startSweep();
        auto lastNews = Clock::now();
        while (static_cast<int>(readings.size()) < n) {
            checkAbort();
            // 128 points a fetch (~45 ms at 115200 baud): an abort waits for at most one
            const CaptureChunk chunk = board_->fetchCapture(static_cast<int>(readings.size()), 128);
            readings.insert(readings.end(), chunk.readings.begin(), chunk.readings.end());
            if (!chunk.readings.empty()) chunkIn(chunk.readings);
            if (!chunk.readings.empty()) {
                lastNews = Clock::now();
                // a short chunk: the board is ahead of the sweep; let points gather rather than ask at once
                if (chunk.readings.size() < 128 && static_cast<int>(readings.size()) < n)
                    std::this_thread::sleep_for(std::chrono::milliseconds(10));
                continue;
            }
            if (chunk.state != "armed") break;  // the board's own timeout, or disarmed: cut short
            if (laserDone) break;  // the laser finished and the last fetch brought nothing more
            if (Clock::now() - lastNews > std::chrono::milliseconds(200)) {
                laserDone = !laser_->sweepRunning();  // silent for a while: is the sweep over?
                lastNews = Clock::now();
            } else {
                std::this_thread::sleep_for(std::chrono::milliseconds(10));
            }
        }
    } catch (...) {
        try {  // aborted or a fault: neither instrument keeps going
            board_->disarmCapture();
            laser_->stopSweep();
        } catch (const std::exception&) {
        }
        throw;
    }
    if (static_cast<int>(readings.size()) < n) {
        board_->disarmCapture();
        if (!laserDone) laser_->stopSweep();
        throw DeviceError("sweep cut short: the board took " + std::to_string(readings.size()) + " of " +
                          std::to_string(n) + " trigger pulses while the laser swept " +
                          formatted("%.4f", plan.startNm) + "-" + formatted("%.4f", plan.stopNm) + " nm; " +
                          kTriggerCable + ", or measure with --sweep stepped");
    }
    const auto deadline = Clock::now() + std::chrono::seconds(5);
    while (!laserDone && laser_->sweepRunning()) {  // the last pulse is at the stop wavelength: done at once
        if (Clock::now() > deadline) throw DeviceError(laser_->modelName() + ": still sweeping after its last pulse");
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    return readings;
}

void HardwareStation::checkSweepLog(const SweepPlan& plan, int points, bool checkWavelengths) {
    const int logged = laser_->loggedPoints();
    if (logged != points)
        throw DeviceError(laser_->modelName() + " logged " + std::to_string(logged) + " wavelengths, the board took " +
                          std::to_string(points) + " trigger pulses; " + kTriggerCable);
    const std::vector<int> pulses{0, points / 2, points - 1};
    // the wavelengths on a plan's first sweep (the same settings give the same steps), where cheap; else the count
    if (!checkWavelengths || laser_->logReadSeconds(pulses, logged) > options_.maxLogCheckSeconds) return;
    const std::vector<double> nm = laser_->loggedWavelengthsNm(pulses);
    for (size_t i = 0; i < pulses.size(); ++i) {
        const double expected = plan.startNm + plan.stepNm * pulses[i];
        if (std::abs(nm[i] - expected) > std::max(0.5 * plan.stepNm, 0.002))
            throw DeviceError(laser_->modelName() + ": pulse " + std::to_string(pulses[i]) + " was logged at " +
                              formatted("%.4f", nm[i]) + " nm, the sweep settings put it at " +
                              formatted("%.4f", expected) + " nm");
    }
}

void applyProfile(const StationProfile& profile, HardwareStationOptions& options, BoardOptions& board) {
    options.laserPowerMw = profile.laserPowerMw;
    options.detector = profile.detector;
    options.detector.laserPowerMw = profile.laserPowerMw;
    options.voltageLimitV = profile.heaterLimitV;
    options.watchdogMs = profile.watchdogMs;
    options.maxSpectrumPoints = profile.sweepPoints;
    options.sweepSpeedNmPerS = profile.sweepSpeedNmPerS;
    board.samplesPerRead = profile.detector.samplesPerRead;
}

}  // namespace ringalign::devices
