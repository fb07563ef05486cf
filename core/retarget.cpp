#include "retarget.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "align_fast_detail.hpp"  // fitInverseSinusoid
#include "common_centre.hpp"
#include "error.hpp"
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
    if (o.polishPasses < 0 || o.centreRounds < 0)
        throw InputError("re-targeting: polish passes and centring rounds cannot be negative");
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

// Codes and ring phases under a calibration: each heater's own phase
// s_j (c / cmax)^2, the rings' through the crosstalk matrix.
struct HeaterMap {
    int n = 0;
    std::vector<double> fullScaleRad;
    Eigen::MatrixXd crosstalk, inverseCrosstalk;
    double codeMax = 1, topDrive = 1;

    HeaterMap(const Calibration& calibration, double fullScaleV, double codeMaxIn, double codeLimit)
        : n(calibration.ringCount()), fullScaleRad(calibration.fullScalePhaseRad(fullScaleV)), codeMax(codeMaxIn) {
        crosstalk = calibration.hasCrosstalk() ? calibration.crosstalk : Eigen::MatrixXd::Identity(n, n);
        inverseCrosstalk = crosstalk.inverse();
        topDrive = (codeLimit / codeMax) * (codeLimit / codeMax);
    }
    Eigen::VectorXd ownRad(const std::vector<double>& codes) const {
        Eigen::VectorXd h(n);
        for (int j = 0; j < n; ++j) h[j] = fullScaleRad[j] * (codes[j] / codeMax) * (codes[j] / codeMax);
        return h;
    }
    // the phase one code moves heater j's own ring by at this code (at least code 1): 2 s c / cmax^2
    double phasePerCodeRad(int j, double code) const {
        return 2.0 * fullScaleRad[j] * std::max(code, 1.0) / (codeMax * codeMax);
    }
    // the drive each heater needs for these own phases (may lie outside [0, topDrive])
    double driveFor(int j, double ownPhaseRad) const { return ownPhaseRad / fullScaleRad[j]; }
    double codeFor(double drive) const { return codeMax * std::sqrt(std::clamp(drive, 0.0, topDrive)); }
    // codes that move every ring's phase by shift[i] from `codes`, clamped into the range
    std::vector<double> shifted(const std::vector<double>& codes, const Eigen::VectorXd& shiftRad) const {
        const Eigen::VectorXd h = ownRad(codes) + inverseCrosstalk * shiftRad;
        std::vector<double> out(n);
        for (int j = 0; j < n; ++j) out[j] = codeFor(driveFor(j, h[j]));
        return out;
    }
    // how far each ring's phase moved from one setting to another
    std::vector<double> ringShiftRad(const std::vector<double>& from, const std::vector<double>& to) const {
        const Eigen::VectorXd d = crosstalk * (ownRad(to) - ownRad(from));
        return std::vector<double>(d.data(), d.data() + n);
    }
};

// The heaters' physics of a re-targeting: their phase now, the phase the
// target needs, the crosstalk to undo.
struct RetargetPhysics {
    HeaterMap map;
    int n = 0;
    Eigen::VectorXd ownRad;  // each heater's own phase at the start codes
    double shiftRad = 0;     // every ring's phase change the new target asks for

    PeriodSetting at(const std::vector<int>& periods) const {
        Eigen::VectorXd want = Eigen::VectorXd::Constant(n, shiftRad);
        for (int i = 0; i < n; ++i) want[i] += kTwoPi * periods[i];
        const Eigen::VectorXd h = ownRad + map.inverseCrosstalk * want;
        PeriodSetting s{0, 0, std::vector<double>(n)};
        for (int j = 0; j < n; ++j) {
            const double drive = map.driveFor(j, h[j]);
            s.excess += std::max(0.0, -drive) + std::max(0.0, drive - map.topDrive);
            s.codes[j] = map.codeFor(drive);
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
    validate(o, o.design.ringCount());
    RetargetPhysics p{HeaterMap(o.calibration, o.fullScaleV, codeMax, codeLimit), 0, {}, 0};
    p.n = p.map.n;
    // a longer wavelength lowers every ring's round-trip phase by 2 pi dlambda / FSR: the heaters make it up
    const double fsrNm = o.design.lambda0Nm * o.design.lambda0Nm / (o.design.ng * o.design.ringLengthUm * 1e3);
    p.shiftRad = kTwoPi * (o.toTargetNm - o.fromTargetNm) / fsrNm;
    p.ownRad = p.map.ownRad(o.startCodes);
    return bestPeriods(p).codes;
}

namespace {

// Every ring moved alike until the passband's edges, every ring +w and -w
// from the setting, read alike (common_centre.hpp). The first balance, with
// the setting's own reading, also gives the scale by which the calibration's
// common move is wrong, and the later probes are set by it. Up to `rounds`
// balances of two readings each, the last one not acted on; the setting
// whose offset came out nearest zero is applied on return, with its reading.
std::vector<double> centreCommonMode(Objective& objective, const HeaterMap& map, const FilterResponse& response,
                                     std::vector<double> codes, Reading& here, int rounds) {
    // the edges at the design's half drop, and at least three codes of the steepest
    // heater there, so that rounding each ring to its grid is small beside the probe
    auto steepestRad = [&] {
        double s = 0;
        for (int j = 0; j < map.n; ++j) s = std::max(s, map.phasePerCodeRad(j, codes[j]));
        return s;
    };
    // a heater held at an end of its range cannot take its share of a common
    // move (and the run's limits name it): no centring then
    const double topCode = map.codeFor(map.topDrive);
    for (double c : codes)
        if (c <= 0 || c >= topCode) return codes;
    const double halfWidthRad = response.alignedCommonHalfWidthRad();
    double scale = 1;
    std::vector<double> best = codes;
    Reading bestReading = here;
    double bestOffset = std::numeric_limits<double>::infinity();
    for (int round = 0; round < rounds; ++round) {
        // the probe as the calibration's phases count it
        const double w = std::clamp(halfWidthRad / scale, 3 * steepestRad(), M_PI / 2);
        std::vector<double> upCodes, downCodes;
        auto readShifted = [&](double shiftRad, std::vector<double>& applied) {
            objective.setCodes(map.shifted(codes, Eigen::VectorXd::Constant(map.n, shiftRad)));
            applied = objective.codes();
            return objective.read().drop;
        };
        const double up = readShifted(w, upCodes), down = readShifted(-w, downCodes);
        if (!(up > 0) || !(down > 0) || !(here.drop > 0)) break;  // an edge in the noise floor
        const std::vector<double> upShift = map.ringShiftRad(codes, upCodes),
                                  downShift = map.ringShiftRad(codes, downCodes);
        double offset = 0;
        if (round == 0) {
            const CommonOffset found =
                commonOffsetFromEdges(response, upShift, downShift, up / here.drop, down / here.drop, M_PI / 2);
            if (!found.explained) break;  // not near the passband's top: nothing to centre
            offset = found.offsetRad;
            scale = found.probeScale;
        } else {
            offset = commonOffsetFromBalance(response, upShift, downShift, std::log(up / down), M_PI / 2, scale);
        }
        if (std::fabs(offset) >= bestOffset) break;  // the last move did not help
        bestOffset = std::fabs(offset);
        best = codes;
        bestReading = here;
        if (round == rounds - 1) break;
        // the calibration's phases are `scale` times too small: move by -offset / scale of them
        objective.setCodes(map.shifted(codes, Eigen::VectorXd::Constant(map.n, -offset / scale)));
        const std::vector<double> next = objective.codes();
        if (next == codes) break;
        codes = next;
        here = objective.read();
    }
    objective.setCodes(best);
    here = bestReading;
    return objective.codes();
}

// One pass over every ring: three readings across its setting fix the exact
// sinusoid of 1/drop along its phase, and the ring goes to its peak when the
// reading there is no lower. Probes half a half-width of phase either side
// (narrower on later passes).
void polishPass(Objective& objective, const FilterResponse& response, const HeaterMap& map, double codeLimit, int pass,
                std::vector<double>& codes, Reading& here) {
    const std::vector<double>& fullScale = map.fullScaleRad;
    const double codeMax = map.codeMax;
    const int n = objective.ringCount();
    for (int i = 0; i < n; ++i) {
        // probes half a half-width of phase either side (narrower on the second pass)
        const double stepRad = 0.5 * response.alignedHalfWidthRad(i) / (pass + 1);
        const double step = std::max(1.0, std::round(stepRad / map.phasePerCodeRad(i, codes[i])));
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
}
}  // namespace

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
        const FilterResponse response(o.design);
        const HeaterMap map(o.calibration, o.fullScaleV, codeMax, codeLimit);
        // The common mode is centred after the first pass, when the rings are
        // near enough for the edges to read; the second pass takes out what
        // the centring's rounding to codes moved between them.
        for (int pass = 0; pass < o.polishPasses; ++pass) {
            scaffold.beginStage(pass == 0 ? "retarget-polish" : "retarget-refine");
            polishPass(objective, response, map, codeLimit, pass, codes, here);
            objective.setCodes(codes);
            scaffold.endStage(objective.codes(), here);
            if (pass == 0 && o.centreRounds > 0) {
                scaffold.beginStage("retarget-centre");
                // r rounds read 3 r - 1 times: within 10 N reads in all on two rings too
                const int rounds = std::min(o.centreRounds, 4 * n / 3);
                codes = centreCommonMode(objective, map, response, objective.codes(), here, rounds);
                scaffold.endStage(codes, here);
            }
        }
        objective.setCodes(codes);
        result.codes = objective.codes();
        result.finalReading = here;
    });
    return result;
}

}  // namespace ringalign
