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

std::vector<double> predictRetargetCodes(const RetargetOptions& o, double codeMax, double codeLimit) {
    const int n = o.design.ringCount();
    validate(o, n);
    const std::vector<double> fullScale = o.calibration.fullScalePhaseRad(o.fullScaleV);
    const Eigen::MatrixXd x = o.calibration.hasCrosstalk() ? o.calibration.crosstalk : Eigen::MatrixXd::Identity(n, n);
    const Eigen::MatrixXd inverse = x.inverse();
    // a longer wavelength lowers every ring's round-trip phase by 2 pi dlambda / FSR: the heaters make it up
    const double fsrNm = o.design.lambda0Nm * o.design.lambda0Nm / (o.design.ng * o.design.ringLengthUm * 1e3);
    const double shiftRad = kTwoPi * (o.toTargetNm - o.fromTargetNm) / fsrNm;
    Eigen::VectorXd own(n);
    for (int j = 0; j < n; ++j) {
        const double r = o.startCodes[j] / codeMax;
        own[j] = fullScale[j] * r * r;
    }
    const double topDrive = codeLimit / codeMax;
    // each ring's target phase may move by whole periods: the combination that
    // keeps every heater in range with the least power
    std::vector<double> best;
    double bestPower = std::numeric_limits<double>::infinity();
    const int choices = 3, combos = n <= 8 ? static_cast<int>(std::pow(choices, n)) : 1;
    for (int m = 0; m < combos; ++m) {
        Eigen::VectorXd want = Eigen::VectorXd::Constant(n, shiftRad);
        for (int i = 0, c = m; i < n; ++i, c /= choices) want[i] += kTwoPi * (c % choices - 1);
        const Eigen::VectorXd h = own + inverse * want;
        std::vector<double> codes(n);
        double power = 0;
        bool ok = true;
        for (int j = 0; j < n && ok; ++j) {
            const double drive = h[j] / fullScale[j];
            if (drive < -1e-9 || std::sqrt(std::max(drive, 0.0)) > topDrive + 1e-9) ok = false;
            codes[j] = codeMax * std::sqrt(std::max(drive, 0.0));
            power += drive;
        }
        if (ok && power < bestPower) bestPower = power, best = codes;
    }
    if (best.empty()) throw InputError("re-targeting: no heater setting reaches the new target within the limit");
    return best;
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
        const double peak = response.alignedDropPower();
        std::vector<double> phase(n, 0.0);
        const std::vector<double> fullScale = o.calibration.fullScalePhaseRad(o.fullScaleV);
        scaffold.beginStage("retarget-polish");
        for (int pass = 0; pass < o.polishPasses; ++pass)
            for (int i = 0; i < n; ++i) {
                double lo = 0, hi = M_PI;
                for (int k = 0; k < 40; ++k) {
                    phase[i] = 0.5 * (lo + hi);
                    (response.dropPower(phase) > 0.5 * peak ? lo : hi) = phase[i];
                }
                phase[i] = 0;
                // probes half a half-width of phase either side (narrower on the second pass)
                const double stepRad = 0.5 * lo / (pass + 1);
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
