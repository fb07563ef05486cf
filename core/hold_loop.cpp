// The hold's loop: a common-mode balance and one fit per ring each cycle,
// relocks at the ends of the heaters' range, and a re-alignment when the
// filter is lost (hold.hpp, docs/hold.md).
#include <algorithm>
#include <cmath>

#include "alignment.hpp"
#include "hold_loop.hpp"
#include "spectrum.hpp"

namespace ringalign::hold_detail {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
}

HoldResult HoldLoop::run() {
    try {
        measureReference();
        if (slope_.empty()) calibrate();
        crosstalk_.assign(n_, std::vector<double>(n_, 0.0));
        objective_.beginStage("hold");
        paced_ = true;
        lastReadS_ = clock_.nowS();
        recentre();
        // two rounds of fits measure every ring's width at the aligned point, then the common mode's
        for (int pass = 0; pass < 2; ++pass)
            for (int i = 0; i < n_; ++i) {
                fitRing(i, ringProbeRad(i), halfWidthRad_[i]);
                keepInRange(i);
            }
        measureCommonWidth();
        locked_ = true;
        lockStartS_ = clock_.nowS();
        if (options_.lockStarted) options_.lockStarted();
        while (!options_.keepGoing || options_.keepGoing()) {
            lockCycle();
            if (lowRun_ >= lowRunLimit_ && lostForGood()) break;
        }
        objective_.setCodes(codesFor(drive_));  // end on the lock point, not on a probe
    } catch (const AlignmentAborted&) {
        result_.aborted = true;
    }
    result_.seconds = locked_ ? clock_.nowS() - lockStartS_ : 0;
    result_.codes = objective_.codes();
    result_.fullScalePhaseRad = slope_;
    return result_;
}

void HoldLoop::noteLockReading(double drop) {
    // The reference follows the lock up: taken right after an alignment on a
    // drifting chip (slow reads) it can sit well below what the lock then holds.
    lockReadingAverage_ = lockReadingAverage_ > 0 ? 0.9 * lockReadingAverage_ + 0.1 * drop : drop;
    result_.referenceDrop = std::max(result_.referenceDrop, lockReadingAverage_);
    // against the best since the last balance, not the start's reference:
    // at another temperature the grid's best may read a little lower for good
    bestLockSinceBalance_ = std::max(bestLockSinceBalance_, drop);
    if (drop < bestLockSinceBalance_ * (1 - commonLossAtWidth_)) lockReadLow_ = true;
    if (drop > 0)
        result_.worstReadingShortfallDb =
            std::max(result_.worstReadingShortfallDb, powerToDb(result_.referenceDrop) - powerToDb(drop));
}

void HoldLoop::lockCycle() {
    objective_.beginStage("hold");
    const std::vector<double> before = drive_;
    const double startS = clock_.nowS();
    const long readsAtStart = result_.reads;
    jumped_.assign(n_, false);
    fitted_.assign(n_, false);
    ++result_.cycles;
    // the wavelength direction first
    if (commonBalanceDue()) balanceCommonMode();
    for (int i = 0; i < n_; ++i) keepInRange(i);
    const std::vector<FitRun> plan = runPlan();
    for (int i = 0; i < n_; ++i) {
        if (options_.keepGoing && !options_.keepGoing()) return;  // time is up: end within a fit
        // a narrow ring (a code more than its dither) along the run of neighbours it moves most cheaply with
        if (!(plan[i].first >= 0 && fitRun(i, plan[i]))) fitRing(i, ringProbeRad(i), halfWidthRad_[i]);
        keepInRange(i);
    }
    if (options_.keepGoing && !options_.keepGoing()) return;
    jointLockPoint();
    // The pair polish when the drift leaves room in the read budget: this
    // cycle's reads at the pace the drift wants must also hold the polish's
    // at the budget's rate (at 3 K/s they would starve the fits).
    const long polishReads = 2 * (n_ - 1) + 1;
    const long fitReads = result_.reads - readsAtStart;
    if (options_.keepGoing && !options_.keepGoing()) return;
    if (fitReads * readIntervalS_ >= (fitReads + polishReads) / options_.maxReadsPerSecond) polishPairs();
    paceReads(before, startS, readsAtStart);
}

void HoldLoop::paceReads(const std::vector<double>& before, double startS, long readsAtStart) {
    // Each ring's drift rate (drive per second; a relock's jump is a period,
    // not a motion): smoothed over about ten cycles, so the code grid's
    // one-code flips around the peak average out and the trend remains.
    const double cycleS = clock_.nowS() - startS;
    const long cycleReads = result_.reads - readsAtStart;
    if (!(cycleS > 0) || cycleReads <= 0) return;
    if (driftRate_.empty()) driftRate_.assign(n_, 0.0);
    double fastest = 0, finest = M_PI;
    for (int i = 0; i < n_; ++i) {
        const double moved = drive_[i] - before[i];
        if (!jumped_[i] && std::fabs(moved * slope_[i]) < M_PI) driftRate_[i] += 0.1 * (moved / cycleS - driftRate_[i]);
        fastest = std::max(fastest, std::fabs(driftRate_[i] * slope_[i]));
        finest = std::min(finest, std::max(ringProbeRad(i), codeStepRad(i)));  // the probe as made: >= one code
    }
    // Pace the reads so the rings drift about half a probe per cycle: slow
    // drift, few reads (each probe costs a little drop); fast drift, up to the budget.
    const double wanted = fastest > 0 ? finest / 2 / fastest / cycleReads : 1.0;
    readIntervalS_ = std::min(wanted, options_.slowestReadIntervalS);
}

void HoldLoop::balanceCommonMode() {
    ++result_.commonBalances;
    // after a step it may take a few balances
    double moved = 0;
    for (int k = 0; k < 4; ++k) {
        const double m = centreCommon();
        moved += m;
        if (std::fabs(m) < commonWidthRad_ / 3) break;
    }
    // how fast the centre drifts, from what the balances found
    const double nowS = clock_.nowS();
    if (lastBalanceS_ >= 0 && nowS > lastBalanceS_) {
        // signed, smoothed over about five balances: corrections back and
        // forth (the fits' moves shift the centre too) are no drift, and
        // taken as drift they called for a balance every few cycles
        const double velocity = moved / (nowS - lastBalanceS_);
        commonVelocityRadPerS_ += 0.2 * (velocity - commonVelocityRadPerS_);
    }
    lastBalanceS_ = nowS;
    lockReadLow_ = false;
    bestLockSinceBalance_ = 0;
}

bool HoldLoop::commonBalanceDue() const {
    // Without a design to trust the lock point is each ring's nearest code,
    // and balancing every cycle keeps its common error down (docs/hold.md,
    // "When to balance": measured on maximally flat designs' chips).
    if (coupling_.rows() != n_) return true;
    if (lastBalanceS_ < 0 || lockReadLow_ || !(commonLossAtWidth_ > 0)) return true;
    // the centre offset that costs a dither's loss: loss grows as offset^p from the edge probes' offset
    const double tolerance =
        commonWidthRad_ * std::pow(std::min(ditherLoss() / commonLossAtWidth_, 1.0), 1.0 / commonShapePower_);
    const double cycleS = readIntervalS_ * (3 * n_ + 2);
    return std::fabs(commonVelocityRadPerS_) * (clock_.nowS() - lastBalanceS_ + cycleS) >= tolerance;
}

void HoldLoop::polishPairs() {
    // Neighbours together by one code each way. Two coupled rings detuned
    // alike move the passband more than they cut it: the drop's valley runs
    // along (1, 1), and on the code grid one-ring fits stop where no single
    // code helps though a pair does (a lock point 0.1-0.2 dB down, its
    // probes past 0.2 dB). Opposite moves cut across the valley: measured,
    // they only cost. A move is kept when it reads better than the lock
    // point by two noise sigmas.
    std::vector<double> lock = codesFor(drive_);
    double here = readCodes(lock);
    for (int i = 0; i + 1 < n_; ++i)
        for (int d : {1, -1}) {
            std::vector<double> c = lock;
            c[i] = std::clamp(c[i] + d, 0.0, codeLimit_);
            c[i + 1] = std::clamp(c[i + 1] + d, 0.0, codeLimit_);
            if (c == lock) continue;
            const double r = readCodes(c);
            if (r > here * (1 + 2 * result_.noiseFraction)) {
                drive_[i] = driveOf(c[i]);
                drive_[i + 1] = driveOf(c[i + 1]);
                lock = c;
                here = r;
                break;
            }
        }
}

void HoldLoop::jointLockPoint() {
    if (coupling_.rows() != n_ || options_.jointSteps == 0) return;
    for (int i = 0; i < n_; ++i)
        if (!fitted_[i] || drive_[i] < 0 || drive_[i] > driveLimit_) return;
    // each ring's curvature along itself from its measured width
    std::vector<double> curvature(n_);
    for (int i = 0; i < n_; ++i) curvature[i] = ringLogCurvature(halfWidthRad_[i]);
    const JointModel model = jointModel(coupling_, curvature, fits_);
    if (!model.ok) return;
    const std::vector<double> codes = codesFor(drive_);
    const std::vector<double> best = descendJointModel(model, slope_, codeMax_, codeLimit_, codes, options_.jointSteps);
    for (int i = 0; i < n_; ++i)
        if (best[i] != codes[i]) drive_[i] = driveOf(best[i]);
}

void HoldLoop::keepInRange(int i) {
    const double u = drive_[i];
    const double margin = options_.endMarginRad / slope_[i], period = kTwoPi / slope_[i];
    // (only with a measured period: a sweep for the alias is no quick move)
    const bool heading = !driftRate_.empty() && periodKnown_[i];
    // Early, while the ring still follows: within the margin of an end and
    // heading there, when its alias lands clear of the other end. A relock
    // moves the neighbours by their crosstalk; they need room too.
    if (heading && u < margin && driftRate_[i] < 0 && u + period < driveLimit_ - margin) return relock(i, true);
    if (heading && u > driveLimit_ - margin && driftRate_[i] > 0 && u - period > margin) return relock(i, false);
    if (u >= 0 && u <= driveLimit_) return;
    // held at the end while that costs little; beyond, the alias a period away
    const double deficitRad = slope_[i] * (u < 0 ? -u : u - driveLimit_);
    if (deficitRad < phaseForLoss(ditherLoss(), halfWidthRad_[i])) return;
    relock(i, u < 0);
}

void HoldLoop::relock(int i, bool upward) {
    const long readsBefore = result_.reads;
    const double startS = clock_.nowS();
    if (!moveToAlias(i, upward)) return;
    result_.relocks.push_back({i, startS - lockStartS_, upward, result_.reads - readsBefore});
    if (options_.relocked) options_.relocked(i);
}

bool HoldLoop::moveToAlias(int i, bool upward) {
    // a jump and the fits after it are no drift: not taught to the rates
    if (!jumped_.empty()) {
        jumped_[i] = true;
        for (int j : {i - 1, i + 1})
            if (j >= 0 && j < n_) jumped_[j] = true;
    }
    const double period = kTwoPi / slope_[i];
    const double from = drive_[i];
    const double to = from + (upward ? period : -period);
    const bool known = periodKnown_[i];
    if (known && (to < 0 || to > driveLimit_)) return false;  // the range holds no alias here: held at the end
    objective_.beginStage("relock");
    paced_ = false;  // as quickly as the station reads; the budget holds on average
    const std::vector<double> neighboursBefore = drive_;
    const double jumpRad = upward ? kTwoPi : -kTwoPi;
    if (known) {
        drive_[i] = to;
        // what this ring's last jumps did to its neighbours through crosstalk, taken out ahead
        for (int j : {i - 1, i + 1})
            if (j >= 0 && j < n_) drive_[j] -= crosstalk_[j][i] * jumpRad / slope_[j];
    } else if (!findAlias(i, from, upward)) {
        paced_ = true;
        objective_.beginStage("hold");
        return false;
    }
    // Ring i first: a jump by a period measured a little off lands beside the
    // peak, so one wide fit, then narrow ones.
    for (int k = 0; k < 4; ++k) {
        const double probe = k == 0 && known ? halfWidthRad_[i] / 2 : ringProbeRad(i);
        if (std::fabs(fitRing(i, probe, M_PI / 2)) < halfWidthRad_[i] / 8 && k > 0) break;
    }
    // A period of heating warms the neighbours by their crosstalk: they follow, then ring i again.
    for (int pass = 0; pass < 2; ++pass)
        for (int j : {i - 1, i + 1, i})
            if (j >= 0 && j < n_) fitRing(j, ringProbeRad(j), halfWidthRad_[j]);
    // the jump as measured is this heater's period; the neighbours' moves, its crosstalk into them
    const double measured = std::fabs(drive_[i] - from);
    const double lo = known ? 0.8 * period : 0.9 * kTwoPi / options_.maxFullScalePhaseRad;
    const double hi = known ? 1.25 * period : 1.1 * kTwoPi / options_.minFullScalePhaseRad;
    if (known && !(measured > lo && measured < hi)) {
        // The fits did not stay on the alias: the period was wrong (a side
        // lobe of the calibration sweep taken for the alias). Jumping by it
        // again would only bounce the ring between branches; the next relock
        // of this ring sweeps for its alias and measures the period.
        periodKnown_[i] = false;
    } else if (measured > lo && measured < hi) {
        slope_[i] = kTwoPi / measured;
        periodKnown_[i] = true;
        for (int j : {i - 1, i + 1})
            if (j >= 0 && j < n_) {
                const double x = -(drive_[j] - neighboursBefore[j]) * slope_[j] / jumpRad;
                if (x > 0 && x < options_.maxCrosstalk) crosstalk_[j][i] = x;
            }
    }
    fitted_.assign(n_, false);  // the fits before the jump hold the old branch and period
    paced_ = true;
    lastReadS_ = clock_.nowS();
    objective_.beginStage("hold");
    return true;
}

void HoldLoop::recentre() {
    // Each ring on the branch with the most room to either end: the lock can
    // then follow the widest swing before it must relock.
    for (int i = 0; i < n_; ++i) {
        if (!periodKnown_[i]) continue;
        const double u = drive_[i], period = kTwoPi / slope_[i];
        auto room = [&](double d) { return d < 0 || d > driveLimit_ ? -1.0 : std::min(d, driveLimit_ - d); };
        const double margin = options_.endMarginRad / slope_[i];
        if (room(u + period) > room(u) + margin)
            moveToAlias(i, true);
        else if (room(u - period) > room(u) + margin)
            moveToAlias(i, false);
    }
}

bool HoldLoop::findAlias(int i, double from, bool upward) {
    // where the alias can be, for any heater slope the chip is specified for
    const double nearest = kTwoPi / options_.maxFullScalePhaseRad, farthest = kTwoPi / options_.minFullScalePhaseRad;
    const double lo = std::max(upward ? from + nearest : from - farthest, 0.0);
    const double hi = std::min(upward ? from + farthest : from - nearest, driveLimit_);
    if (!(lo < hi)) return false;
    const int first = static_cast<int>(codeFor(lo)), last = static_cast<int>(codeFor(hi));
    if (first >= last) return false;
    // steps of at most half a half-width at the window's top, where a code moves the phase most
    const double phasePerCode = options_.maxFullScalePhaseRad * 2.0 * last / (codeMax_ * codeMax_);
    const int step = std::max(1, static_cast<int>(halfWidthRad_[i] / 2 / phasePerCode));
    objective_.setCodes(codesFor(drive_));
    const std::vector<Reading> sweep = objective_.sweepRing(i, first, last, step);
    result_.reads += static_cast<long>(sweep.size());
    result_.lockReads += static_cast<long>(sweep.size());
    const std::vector<int> settings = Objective::sweepSettings(first, last, step);
    size_t best = 0;
    for (size_t k = 1; k < sweep.size() && k < settings.size(); ++k)
        if (sweep[k].drop > sweep[best].drop) best = k;
    objective_.setCodes(codesFor(drive_));
    // The jump's heat detunes the neighbours by their crosstalk (not known
    // before a ring's first relock), so the alias can read far below the
    // reference until they are fitted: the calibration sweep's criterion.
    if (sweep.empty() || sweep[best].drop < options_.aliasPeakFraction * result_.referenceDrop)
        return false;  // no alias there that lights the filter: the ring stays at its end
    drive_[i] = driveOf(settings[best]);
    objective_.setCodes(codesFor(drive_));
    return true;
}

bool HoldLoop::lostForGood() {
    // The drop stayed far below the reference: the filter is lost. Align again from here.
    ++result_.realignments;
    locked_ = paced_ = false;
    objective_.beginStage("realign");
    AlignmentOptions a;
    a.method = AlignmentMethod::Fast;
    a.startCodes = objective_.codes();
    const AlignmentResult aligned = align(objective_, a);
    if (aligned.aborted) throw AlignmentAborted();
    result_.reads += aligned.reads;
    for (int i = 0; i < n_; ++i) drive_[i] = driveOf(aligned.codes[i]);
    lowRun_ = 0;
    paced_ = true;
    objective_.beginStage("hold");
    const double drop = readCodes(codesFor(drive_));
    locked_ = true;
    if (drop < options_.lostFraction * result_.referenceDrop) {
        result_.lost = true;
        return true;
    }
    return false;
}

}  // namespace ringalign::hold_detail
