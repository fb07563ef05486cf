// The hold loop (hold.hpp, docs/hold.md): per-ring sinusoid fits of the drop
// near its peak, a common-mode (wavelength) balance of the passband's edges,
// and relocks of rings whose heater runs out of range.
#include "hold.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <thread>
#include <cstdio>
#include <cstdlib>

#include "align_fast_detail.hpp"
#include "alignment.hpp"
#include "error.hpp"
#include "filter_response.hpp"
#include "hold_loop.hpp"

namespace ringalign {

SteadyHoldClock::SteadyHoldClock() : originS_(0) { originS_ = nowS(); }

double SteadyHoldClock::nowS() {
    return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count() - originS_;
}

void SteadyHoldClock::waitUntilS(double tS) {
    const double wait = tS - nowS();
    if (wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(wait));
}

namespace hold_detail {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
}

using fast_detail::fitInverseSinusoid;
using fast_detail::InverseSinusoid;

double phaseForLoss(double loss, double halfWidthRad) {
    // along one ring 1/drop = A - R cos(delta): the loss is (1 - cos delta) / (1 - cos hw) to first order
    const double hw = std::clamp(halfWidthRad, 1e-3, M_PI);
    return std::acos(std::clamp(1.0 - loss * (1.0 - std::cos(hw)), -1.0, 1.0));
}

HoldLoop::HoldLoop(Objective& objective, HoldClock& clock, const HoldOptions& options)
    : objective_(objective), clock_(clock), options_(options), n_(objective.ringCount()) {
    if (!(options.maxReadsPerSecond > 0)) throw InputError("hold: the read budget must be positive reads per second");
    if (!(options.minFullScalePhaseRad > 0 && options.maxFullScalePhaseRad > options.minFullScalePhaseRad))
        throw InputError("hold: the heater slope range must be positive and ordered");
    if (options.calibrationStepCodes < 1) throw InputError("hold: the calibration step must be at least one code");
    if (options.referenceReads < 2) throw InputError("hold: at least two reference reads");
    if (!options.fullScalePhaseRad.empty() && static_cast<int>(options.fullScalePhaseRad.size()) != n_)
        throw InputError("hold: " + std::to_string(options.fullScalePhaseRad.size()) +
                         " heater calibrations given for " + std::to_string(n_) + " rings");
    for (double s : options.fullScalePhaseRad)
        if (!(s > 0 && std::isfinite(s))) throw InputError("hold: heater calibrations must be positive rad");
    if (options.designLogCurvature.size() > 0) {
        coupling_ = normalisedCoupling(options.designLogCurvature);
        if (coupling_.rows() != n_)
            throw InputError("hold: the design's curvature must be " + std::to_string(n_) + " x " +
                             std::to_string(n_) + ", finite, with a peak along every ring");
        if (!couplingIsTrusted(coupling_, options.jointSoftestCurvature)) coupling_.resize(0, 0);
    }
    if (!(options.jointSoftestCurvature >= 0 && options.jointSoftestCurvature <= 1))
        throw InputError("hold: the joint lock point's softest curvature must be in [0, 1]");
    if (options.jointSteps < 0) throw InputError("hold: the joint lock point's steps cannot be negative");
    fits_.assign(n_, {});
    fitted_.assign(n_, false);
    codeMax_ = objective.codeMax();
    codeLimit_ = options.codeLimit >= 0 ? std::min(options.codeLimit, codeMax_) : codeMax_;
    driveLimit_ = driveOf(codeLimit_);
    const std::vector<double> codes = objective.codes();
    for (double c : codes) drive_.push_back(driveOf(c));
    halfWidthRad_.assign(n_, M_PI / 8);  // until the first fits measure them
    slope_ = options.fullScalePhaseRad;
    periodKnown_.assign(slope_.size(), true);
    lowRunLimit_ = static_cast<long>(options.lostAfterReadsPerRing) * n_;
}

double HoldLoop::driveOf(double code) const {
    const double x = code / codeMax_;
    return x * x;
}

double HoldLoop::codeFor(double drive) const {
    const double c = std::round(codeMax_ * std::sqrt(std::max(drive, 0.0)));
    return std::clamp(c, 0.0, codeLimit_);
}

std::vector<double> HoldLoop::codesFor(const std::vector<double>& drives) const {
    std::vector<double> codes(n_);
    for (int i = 0; i < n_; ++i) codes[i] = codeFor(drives[i]);
    return codes;
}

double HoldLoop::readCodes(const std::vector<double>& codes) {
    if (paced_) {
        // The wait is spent on the lock point as it stands now: a fit, a
        // common move or a pair move since the last read changed it, and the
        // heaters would otherwise keep the old one until this read.
        parkOnLockPoint();
        // spaced to follow the drift, never faster than the budget allows on average since the lock began
        const double budget = 1.0 / options_.maxReadsPerSecond;
        const double spaced = lastReadS_ + std::max(readIntervalS_, budget);
        const double average = locked_ ? lockStartS_ + result_.lockReads * budget : spaced;
        clock_.waitUntilS(std::max(spaced, average));
        lastReadS_ = clock_.nowS();
    }
    objective_.setCodes(codes);
    const double drop = objective_.read().drop;
    ++result_.reads;
    if (paced_) parkOnLockPoint();  // until the next read the heaters sit on the lock point, not on a probe
    if (locked_) {
        ++result_.lockReads;
        lowRun_ = drop < options_.lostFraction * result_.referenceDrop ? lowRun_ + 1 : 0;
    }
    return drop;
}

void HoldLoop::parkOnLockPoint() {
    const std::vector<double> lock = codesFor(drive_);
    if (objective_.codes() == lock) return;
    objective_.setCodes(lock);
    objective_.applySettings();
}

double ringLogCurvature(double halfWidthRad) { return 1.0 / (1.0 - std::cos(halfWidthRad)); }

double readingNoise(const std::vector<double>& readings) {
    const int k = static_cast<int>(readings.size());
    if (k < 2) return 0;
    // about a straight line through them when there are enough: the drift
    // during the readings (slow reads on hardware) is no noise
    const double mid = 0.5 * (k - 1);
    double mean = 0, slope = 0, spread = 0;
    for (double d : readings) mean += d / k;
    if (k >= 3) {
        double st = 0, tt = 0;
        for (int r = 0; r < k; ++r) st += (r - mid) * (readings[r] - mean), tt += (r - mid) * (r - mid);
        slope = st / tt;
    }
    for (int r = 0; r < k; ++r) {
        const double e = readings[r] - mean - slope * (r - mid);
        spread += e * e;
    }
    return std::sqrt(spread / (k >= 3 ? k - 2 : k - 1));
}

void HoldLoop::measureReference() {
    objective_.beginStage("hold-reference");
    const std::vector<double> codes = codesFor(drive_);
    std::vector<double> readings;
    for (int r = 0; r < options_.referenceReads; ++r) readings.push_back(readCodes(codes));
    double mean = 0;
    for (double d : readings) mean += d / readings.size();
    if (!(mean > 0)) throw DeviceError("hold: the drop reads zero at the start: nothing to hold");
    result_.referenceDrop = mean;
    // one ADC step at least: quantisation is noise the fits see too
    result_.noiseFraction = std::max(readingNoise(readings), 1e-6 * mean) / mean;
}

void HoldLoop::calibrate() {
    objective_.beginStage("hold-calibration");
    const double minSlope = options_.minFullScalePhaseRad, maxSlope = options_.maxFullScalePhaseRad;
    slope_.assign(n_, std::sqrt(minSlope * maxSlope));
    periodKnown_.assign(n_, false);
    const int step = options_.calibrationStepCodes;
    const std::vector<int> settings = Objective::sweepSettings(0, static_cast<int>(codeLimit_), step);
    for (int i = 0; i < n_; ++i) {
        objective_.setCodes(codesFor(drive_));
        const std::vector<Reading> sweep = objective_.sweepRing(i, 0, static_cast<int>(codeLimit_), step);
        result_.reads += static_cast<long>(sweep.size());
        result_.calibrationReads += static_cast<long>(sweep.size());
        std::vector<double> drive, drop;
        for (size_t k = 0; k < sweep.size() && k < settings.size(); ++k) {
            drive.push_back(driveOf(settings[k]));
            drop.push_back(sweep[k].drop);
        }
        calibrateRing(i, drive, drop);
    }
    objective_.setCodes(codesFor(drive_));
}

void HoldLoop::calibrateRing(int i, const std::vector<double>& drive, const std::vector<double>& drop) {
    const double minSlope = options_.minFullScalePhaseRad, maxSlope = options_.maxFullScalePhaseRad;
    const fast_detail::SlopedInverseSinusoid fit =
        fast_detail::fitInverseSinusoidAndSlope(drive, drop, minSlope, maxSlope);
    if (fit.fit.ok) halfWidthRad_[i] = std::clamp(fit.fit.halfWidthRad(), 0.01, M_PI);
    // The alias of the aligned peak, a period away, when the sweep reached it: the
    // period itself. (Crosstalk bends the sweep away from a pure sinusoid, so the
    // fitted slope is only the fallback.)
    const double home = drive_[i];
    const double nearest = kTwoPi / maxSlope * 0.9, farthest = kTwoPi / minSlope * 1.1;
    int best = -1;
    for (size_t k = 1; k + 1 < drive.size(); ++k) {
        const double away = std::fabs(drive[k] - home);
        if (away < nearest || away > farthest) continue;
        if (drop[k] < drop[k - 1] || drop[k] < drop[k + 1]) continue;  // a local maximum
        if (best < 0 || drop[k] > drop[best]) best = static_cast<int>(k);
    }
    const double top = *std::max_element(drop.begin(), drop.end());
    if (std::getenv("HOLD_DEBUG"))
        std::fprintf(stderr, "ring %d: home %g, alias %g (drop %g of top %g), fit ok %d slope %g\n", i + 1, home,
                     best >= 0 ? drive[best] : -1.0, best >= 0 ? drop[best] : 0.0, top, fit.fit.ok, fit.slopeRad);
    // A side lobe of the coupled filter can be a local maximum too: an alias
    // must also agree with the fitted period, within the band a relock's
    // measured jump is trusted in (0.8-1.25 of the period).
    const bool agrees = best >= 0 && (!fit.fit.ok || [&] {
        const double ratio = kTwoPi / std::fabs(drive[best] - home) / fit.slopeRad;
        return ratio > 0.8 && ratio < 1.25;
    }());
    if (best >= 0 && agrees && drop[best] > options_.aliasPeakFraction * top) {
        slope_[i] = kTwoPi / std::fabs(drive[best] - home);
        periodKnown_[i] = true;
    } else if (fit.fit.ok && fit.slopeRad > 1.02 * minSlope && fit.slopeRad < 0.98 * maxSlope) {
        slope_[i] = fit.slopeRad;
    }
}

double HoldLoop::ditherLoss() const {
    return std::min(options_.ditherNoiseMultiple * result_.noiseFraction, options_.maxProbeLossFraction);
}

double HoldLoop::edgeLoss() const {
    return std::min(options_.edgeNoiseMultiple * result_.noiseFraction, options_.maxProbeLossFraction);
}

double HoldLoop::fitRing(int i, double probeRad, double maxMoveRad) {
    const double c0 = codeFor(drive_[i]);
    const double u0 = driveOf(c0), du = probeRad / slope_[i];
    // three codes about probeRad apart in phase, at least one code apart, one-sided at an end
    double lo = codeFor(u0 - du), hi = codeFor(u0 + du);
    if (lo >= c0) lo = std::max(c0 - 1, 0.0);
    if (hi <= c0) hi = std::min(c0 + 1, codeLimit_);
    std::vector<double> probe = {lo, c0, hi};
    if (lo == c0) probe = {c0, hi, std::max(codeFor(driveOf(hi) + du), std::min(hi + 1, codeLimit_))};
    if (hi == c0) probe = {std::min(codeFor(driveOf(lo) - du), std::max(lo - 1, 0.0)), lo, c0};
    if (probe[0] == probe[1] || probe[1] == probe[2]) return 0;  // no range to probe in

    std::vector<double> theta, drop;
    std::vector<double> codes = codesFor(drive_);
    for (double c : probe) {
        codes[i] = c;
        theta.push_back(slope_[i] * driveOf(c));
        drop.push_back(readCodes(codes));
        if (c == c0 && locked_) noteLockReading(drop.back());
    }
    const InverseSinusoid fit = fitInverseSinusoid(theta, drop);
    const double theta0 = slope_[i] * u0;
    double move;
    if (fit.ok) {
        halfWidthRad_[i] = 0.8 * halfWidthRad_[i] + 0.2 * std::clamp(fit.halfWidthRad(), 0.01, M_PI);
        const double peakMove = wrapPhase(fit.bestPhaseRad() - theta0);
        move = std::clamp(peakMove, -maxMoveRad, maxMoveRad);
        // the peak with the others where they are, for the joint lock point (near it only: a quadratic)
        fitted_[i] = std::fabs(peakMove) <= halfWidthRad_[i];
        if (fitted_[i]) {
            codes[i] = c0;
            std::vector<double> base(n_);
            for (int j = 0; j < n_; ++j) base[j] = slope_[j] * driveOf(codes[j]);
            fits_[i] = FitRecord::alongRing(i, std::move(base), theta0 + peakMove);
        }
    } else {  // noise swamped the fit: the best of the three
        fitted_[i] = false;
        const int best = static_cast<int>(std::max_element(drop.begin(), drop.end()) - drop.begin());
        move = theta[best] - theta0;
    }
    drive_[i] = (theta0 + move) / slope_[i];  // may leave the range: the caller relocks
    return move;
}

double HoldLoop::ringProbeRad(int i) const { return phaseForLoss(ditherLoss(), halfWidthRad_[i]); }

double HoldLoop::codeStepRad(int i) const {
    const double c = std::max(codeFor(drive_[i]), 1.0);
    return slope_[i] * (driveOf(c + 0.5) - driveOf(c - 0.5));
}

std::vector<double> HoldLoop::shiftedCommon(double phaseRad) const {
    std::vector<double> d = drive_;
    for (int i = 0; i < n_; ++i) d[i] += phaseRad / slope_[i];
    return d;
}

double HoldLoop::edgeBalance(double offsetRad) {
    const double up = readCodes(codesFor(shiftedCommon(offsetRad + commonWidthRad_)));
    const double down = readCodes(codesFor(shiftedCommon(offsetRad - commonWidthRad_)));
    return up > 0 && down > 0 ? std::log(up / down) : 0.0;
}

double HoldLoop::commonLoss(double w) {
    const double top = readCodes(codesFor(drive_));
    const double up = readCodes(codesFor(shiftedCommon(w)));
    const double down = readCodes(codesFor(shiftedCommon(-w)));
    return top > 0 ? 1.0 - (up + down) / (2 * top) : 0.0;
}

void HoldLoop::measureCommonWidth() {
    // The common-mode offset at which the passband's edges read edgeLoss()
    // below its top, and no less than three codes of the steepest heater, so
    // that rounding each ring to its grid is small beside the shift.
    double steepest = 0;
    for (int i = 0; i < n_; ++i) steepest = std::max(steepest, codeStepRad(i));
    const double target = edgeLoss(), narrowest = steepest;
    double w = std::max(narrowest, *std::min_element(halfWidthRad_.begin(), halfWidthRad_.end()) / 2);
    double lo = 0, hi = 0, loss = 0;
    for (int iteration = 0; iteration < 12; ++iteration) {
        loss = commonLoss(w);
        if (loss > 0.7 * target && loss < 1.4 * target) break;
        if (loss < target)
            lo = w;
        else
            hi = w;
        if (hi > 0 && hi <= narrowest) break;  // steep already at the narrowest useful offset
        w = lo > 0 && hi > 0 ? std::sqrt(lo * hi) : (loss < target ? 2 * w : w / 2);
        w = std::clamp(w, narrowest, M_PI / 2);
    }
    commonWidthRad_ = w;
    // The top's shape: loss growing as offset^p, measured at 1.5 w. The edge
    // balance is then ln D(w - e) - ln D(-w - e) = 2 p loss e / w for a centre e away.
    const double wider = commonLoss(1.5 * w);
    loss = std::max(loss, 1e-9);
    const double p = std::clamp(std::log(std::max(wider, loss) / loss) / std::log(1.5), 2.0, 2.0 * n_);
    commonGainRad_ = w / (2 * p * loss);
    commonLossAtWidth_ = loss;
    commonShapePower_ = p;
    if (std::getenv("HOLD_DEBUG"))
        std::fprintf(stderr, "common width %g rad (narrowest %g), loss %g (target %g), at 1.5w %g, p %g, gain %g\n", w,
                     narrowest, loss, target, wider, p, commonGainRad_);
}

double HoldLoop::centreCommon() {
    if (!(commonGainRad_ > 0)) return 0;
    const double move = std::clamp(edgeBalance(0) * commonGainRad_, -commonWidthRad_, commonWidthRad_);
    drive_ = shiftedCommon(move);
    return move;
}

}  // namespace hold_detail

HoldResult holdAlignment(Objective& objective, HoldClock& clock, const HoldOptions& options) {
    hold_detail::HoldLoop loop(objective, clock, options);
    return loop.run();
}

}  // namespace ringalign
