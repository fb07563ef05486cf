// Narrow rings fitted with their neighbours (hold_loop.hpp, docs/hold.md,
// "Narrow rings with their neighbours"): where one code of a ring costs more
// than its dither, a code on a run of coupled neighbours together can cost
// the drop much less, and one fit along that run is a row of the joint model.
#include <algorithm>
#include <cmath>

#include "hold_loop.hpp"

namespace ringalign::hold_detail {

bool HoldLoop::fitRun(int owner, const FitRun& run) {
    const std::vector<double> lock = codesFor(drive_);
    std::vector<double> down = lock, up = lock;
    for (int k = run.first; k <= run.last; ++k) {
        down[k] -= 1;
        up[k] += 1;
        if (down[k] < 0 || up[k] > codeLimit_) return false;
    }
    const double dropDown = readCodes(down), dropLock = readCodes(lock), dropUp = readCodes(up);
    if (locked_) noteLockReading(dropLock);
    if (!(dropDown > 0 && dropLock > 0 && dropUp > 0)) return false;
    const double lDown = std::log(dropDown), lLock = std::log(dropLock), lUp = std::log(dropUp);
    const double curve = lDown - 2 * lLock + lUp;
    if (!(curve < 0)) return false;
    const double step = std::clamp((lDown - lUp) / (2 * curve), -1.5, 1.5);
    FitRecord fit;
    fit.baseRad.resize(n_);
    fit.directionRad.assign(n_, 0.0);
    for (int k = 0; k < n_; ++k) fit.baseRad[k] = slope_[k] * driveOf(lock[k]);
    for (int k = run.first; k <= run.last; ++k) fit.directionRad[k] = slope_[k] * (driveOf(up[k]) - driveOf(down[k])) / 2;
    fit.peakStep = step;
    for (int k = run.first; k <= run.last; ++k) drive_[k] = (fit.baseRad[k] + step * fit.directionRad[k]) / slope_[k];
    fits_[owner] = std::move(fit);
    fitted_[owner] = true;
    return true;
}

HoldLoop::FitRun HoldLoop::cheaperRun(int i, double* ratio) const {
    FitRun best;
    if (ratio) *ratio = 1.0;
    if (coupling_.rows() != n_) return best;
    // each ring's log-drop curvature along itself times its code's phase: a code's cost, and the coupling between
    std::vector<double> scale(n_);
    for (int k = 0; k < n_; ++k) scale[k] = codeStepRad(k) * std::sqrt(ringLogCurvature(halfWidthRad_[k]));
    auto cost = [&](int first, int last) {
        double c = 0;
        for (int a = first; a <= last; ++a)
            for (int b = first; b <= last; ++b) c += coupling_(a, b) * scale[a] * scale[b];
        return c;
    };
    const double alone = cost(i, i);
    // at least halve the cost (a run's parabola pins its peak less exactly
    // than a ring's own sinusoid); runs of two or three rings
    const int longest = 3;
    double bestCost = alone / 2;
    for (int first = std::max(0, i - longest + 1); first <= i; ++first)
        for (int last = std::max(i, first + 1); last < n_ && last - first + 1 <= longest; ++last) {
            if (last - first + 1 >= n_) continue;  // every ring: the common mode, the edge balance's
            const double c = cost(first, last);
            if (c < bestCost) bestCost = c, best = {first, last};
        }
    if (ratio && best.first >= 0) *ratio = alone / bestCost;
    return best;
}

std::vector<HoldLoop::FitRun> HoldLoop::runPlan() const {
    std::vector<FitRun> plan(n_), run(n_);
    std::vector<double> ratio(n_, 1.0);
    std::vector<int> order;
    for (int i = 0; i < n_; ++i) {
        if (codeStepRad(i) < ringProbeRad(i)) continue;  // a dither of its own fits: no code to save
        run[i] = cheaperRun(i, &ratio[i]);
        if (run[i].first >= 0) order.push_back(i);
    }
    std::sort(order.begin(), order.end(), [&](int a, int b) { return ratio[a] > ratio[b]; });
    std::vector<bool> alone(n_, false);
    for (int i : order) {
        if (alone[i]) continue;
        bool free = true;
        for (int k = run[i].first; k <= run[i].last; ++k) free = free && (k == i || plan[k].first < 0);
        if (!free) continue;
        plan[i] = run[i];
        for (int k = run[i].first; k <= run[i].last; ++k)
            if (k != i) alone[k] = true;
    }
    return plan;
}

}  // namespace ringalign::hold_detail
