#include "hardware_station.hpp"

#include <algorithm>
#include <cmath>

#include "error.hpp"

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
    codes_.assign(rings_, 0.0);
    applied_.assign(info.channels, 0);
    board_->setCodes(applied_);  // a known state: heaters off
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

Spectrum HardwareStation::measureSpectrum(double startNm, double stopNm, int points) {
    if (points < 2 || !(stopNm > startNm)) throw InputError("spectrum: need stop > start and at least 2 points");
    if (options_.maxSpectrumPoints >= 2) points = std::min(points, options_.maxSpectrumPoints);
    applyPending();
    const double home = wavelengthNm_;
    const double dropPerT = options_.detector.dropVoltsPerTransmission();
    const double thruPerT = options_.detector.thruVoltsPerTransmission();
    Spectrum s;
    for (int i = 0; i < points; ++i) {
        checkAbort();
        const double nm = startNm + (stopNm - startNm) * i / (points - 1);
        laser_->setWavelengthNm(nm);
        laser_->waitUntilSettled(options_.laserSettleTimeout);
        const Reading r = board_->read();
        s.wavelengthNm.push_back(nm);
        s.dropDb.push_back(powerToDb(r.drop / dropPerT));
        s.thruDb.push_back(powerToDb(r.thru / thruPerT));
    }
    setWavelengthNm(home);
    return s;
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

}  // namespace ringalign::devices
