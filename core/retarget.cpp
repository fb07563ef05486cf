#include "retarget.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "error.hpp"
#include "align_fast_detail.hpp"  // fitInverseSinusoid
#include "filter_response.hpp"
#include "run_scaffold.hpp"

namespace ringalign {

namespace {

constexpr double kTwoPi = 2.0 * M_PI;

void validate(const RetargetOptions& o, int rings) {
    o.design.validate();
    if (o.design.ringCount() != rings || static_cast<int>(o.startCodes.size()) != rings ||
        o.calibration.ringCount() != rings)
        throw InputError("re-targeting: the design, the start codes and the calibration need one entry per ring");
    if (!(o.fullScaleV > 0) || !(o.fromTargetNm > 0) || !(o.toTargetNm > 0))
        throw InputError("re-targeting: needs positive wavelengths and the heaters' full-scale voltage");
}

}  // namespace

namespace {

// One choice of whole periods per ring (-1, 0, +1) and the setting it needs.
struct PeriodSetting {
    double excess = std::numeric_limits<double>::infinity();  // drive beyond the heaters' range
    double power = std::numeric_limits<double>::infinity();
    std::vector<double> codes;  // clamped into the range
    // in range and with less power; else nearer the range
    bool better(const PeriodSetting& o) const {
        if (excess > 1e-9 || o.excess > 1e-9) return excess < o.excess - 1e-12;
        return power < o.power;
    }
};

// The heaters' physics of a re-targeting: their phase now, the phase the
// target needs, the crosstalk to undo.
struct RetargetPhysics {
    int n = 0;
    std::vector<double> fullScaleRad;
    Eigen::MatrixXd inverseCrosstalk;
    Eigen::VectorXd ownRad;  // each heater's own phase at the start codes
    double shiftRad = 0;     // every ring's phase change the new target asks for
    double topDrive = 1, codeMax = 1;

    PeriodSetting at(const std::vector<int>& periods) const {
        Eigen::VectorXd want = Eigen::VectorXd::Constant(n, shiftRad);
        for (int i = 0; i < n; ++i) want[i] += kTwoPi * periods[i];
        const Eigen::VectorXd h = ownRad + inverseCrosstalk * want;
        PeriodSetting s{0, 0, std::vector<double>(n)};
        for (int j = 0; j < n; ++j) {
            const double drive = h[j] / fullScaleRad[j];
            s.excess += std::max(0.0, -drive) + std::max(0.0, drive - topDrive);
            s.codes[j] = codeMax * std::sqrt(std::clamp(drive, 0.0, topDrive));
            s.power += drive;
        }
        return s;
    }
};

// Every combination up to 8 rings (3^8 = 6561); beyond, one ring's period
// at a time from none moved, while it helps.
PeriodSetting bestPeriods(const RetargetPhysics& p) {
    std::vector<int> periods(p.n, 0);
    PeriodSetting best = p.at(periods);
    if (p.n <= 8) {
        const int combos = static_cast<int>(std::pow(3, p.n));
        for (int m = 0; m < combos; ++m) {
            for (int i = 0, c = m; i < p.n; ++i, c /= 3) periods[i] = c % 3 - 1;
            const PeriodSetting s = p.at(periods);
            if (s.better(best)) best = s;
        }
        return best;
    }
    for (bool improved = true; improved;) {
        improved = false;
        for (int i = 0; i < p.n; ++i)
            for (int c : {-1, 0, 1}) {
                std::vector<int> trial = periods;
                trial[i] = c;
                const PeriodSetting s = p.at(trial);
                if (s.better(best)) best = s, periods = trial, improved = true;
            }
    }
    return best;
}

}  // namespace

// Each ring's target phase may move by whole periods: the combination that
// keeps every heater in range with the least power. Out of reach within the
// limit: the nearest one (least drive beyond the range), clamped into it; the
// run then falls short, and its limits name the rings held at an end.
std::vector<double> predictRetargetCodes(const RetargetOptions& o, double codeMax, double codeLimit) {
    RetargetPhysics p;
    p.n = o.design.ringCount();
    validate(o, p.n);
    p.fullScaleRad = o.calibration.fullScalePhaseRad(o.fullScaleV);
    const Eigen::MatrixXd x =
        o.calibration.hasCrosstalk() ? o.calibration.crosstalk : Eigen::MatrixXd::Identity(p.n, p.n);
    p.inverseCrosstalk = x.inverse();
    // a longer wavelength lowers every ring's round-trip phase by 2 pi dlambda / FSR: the heaters make it up
    const double fsrNm = o.design.lambda0Nm * o.design.lambda0Nm / (o.design.ng * o.design.ringLengthUm * 1e3);
    p.shiftRad = kTwoPi * (o.toTargetNm - o.fromTargetNm) / fsrNm;
    p.ownRad.resize(p.n);
    for (int j = 0; j < p.n; ++j) {
        const double r = o.startCodes[j] / codeMax;
        p.ownRad[j] = p.fullScaleRad[j] * r * r;
    }
    p.topDrive = (codeLimit / codeMax) * (codeLimit / codeMax);
    p.codeMax = codeMax;
    return bestPeriods(p).codes;
}

AlignmentResult retarget(Objective& objective, const RetargetOptions& o) {
    const int n = objective.ringCount();
    validate(o, n);
    const double codeMax = objective.codeMax();
    // the limit as the station applies it
    std::vector<double> probe(n, codeMax);
    objective.setCodes(probe);
    const std::vector<double> limits = objective.codes();
    const double codeLimit = *std::min_element(limits.begin(), limits.end());
    AlignmentResult result;
    RunScaffold scaffold(objective, result);
    scaffold.run([&] {
        scaffold.beginStage("retarget-predict");
        std::vector<double> codes = predictRetargetCodes(o, codeMax, codeLimit);
        objective.setCodes(codes);
        codes = objective.codes();
        Reading here = objective.read();
        scaffold.endStage(codes, here);
        // the polish probes a quarter of a ring's half-width of phase either side
        const FilterResponse response(o.design);
        const std::vector<double> fullScale = o.calibration.fullScalePhaseRad(o.fullScaleV);
        scaffold.beginStage("retarget-polish");
        for (int pass = 0; pass < o.polishPasses; ++pass)
            for (int i = 0; i < n; ++i) {
                // probes half a half-width of phase either side (narrower on the second pass)
                const double stepRad = 0.5 * response.alignedHalfWidthRad(i) / (pass + 1);
                // phase per code at this setting: 2 s c / cmax^2
                const double perCode = 2.0 * fullScale[i] * std::max(codes[i], 1.0) / (codeMax * codeMax);
                const double step = std::max(1.0, std::round(stepRad / perCode));
                std::vector<double> trial = codes;
                auto phaseAt = [&](double c) { return fullScale[i] * (c / codeMax) * (c / codeMax); };
                std::vector<double> theta = {phaseAt(codes[i])}, drop = {here.drop};
                for (double c : {codes[i] - step, codes[i] + step}) {
                    trial[i] = std::clamp(c, 0.0, codeLimit);
                    objective.setCodes(trial);
                    const double applied = objective.codes()[i];
                    if (applied == codes[i]) continue;
                    theta.push_back(phaseAt(applied));
                    drop.push_back(objective.read().drop);
                }
                // along one ring 1/drop is exactly a sinusoid of its phase: three
                // readings fix it, and its peak is where the ring is on resonance
                double best = codes[i];
                const fast_detail::InverseSinusoid fit = fast_detail::fitInverseSinusoid(theta, drop);
                if (theta.size() >= 3 && fit.ok) {
                    double target = fit.bestPhaseRad();
                    target += 2 * M_PI * std::round((theta[0] - target) / (2 * M_PI));  // the period it is in
                    if (target >= 0) best = std::clamp(codeMax * std::sqrt(target / fullScale[i]), 0.0, codeLimit);
                }
                trial[i] = std::round(best);
                if (trial[i] != codes[i]) {
                    objective.setCodes(trial);
                    const Reading r = objective.read();
                    if (r.drop >= here.drop) {
                        codes = objective.codes();
                        here = r;
                    }
                }
            }
        objective.setCodes(codes);
        result.codes = objective.codes();
        result.finalReading = here;
        scaffold.endStage(result.codes, here);
    });
    return result;
}

}  // namespace ringalign
