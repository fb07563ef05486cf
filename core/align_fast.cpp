// The `fast` alignment method.
//
// The method sees only an Objective: settings per ring, one averaged reading of
// the drop and through detectors, a read counter. It rests on one exact fact of
// series-coupled ring filters: along one ring's round-trip phase theta, the
// others held, 1/drop = A + B cos(theta) + C sin(theta), and the through port
// is a ratio of two such sinusoids (align_fast_detail.hpp). A handful of
// readings along a ring therefore fixes that ring's whole response, where the
// paper sweeps all 256 codes.
//
// What a ring's setting does to its phase (the heater law): in ideal mode the
// settings span exactly one period linearly (the Objective's contract). On
// hardware the phase grows with heater power, code^2, with an efficiency that
// differs per ring and is not known, so the method works in "drive"
// s = (code/codeMax)^2 and estimates each ring's slope K (theta = K s + const)
// from its own readings. Crosstalk (a heater warms its neighbours) only moves
// the other rings' constants while one ring is being tuned, and cycling over
// the rings absorbs it.
//
// Stages:
// 1. through-pass. At a random detuning the drop is buried in noise (typically
//    55 dB under the aligned peak; even a whole one-ring sweep peaks ~43 dB
//    under), but the through port sits near 0 dB and shows the rings near the
//    input clearly. One sequential pass from the input side sends each ring to
//    a through extremum. DESIGN.md's Dishal order (minimum, maximum, minimum,
//    ...) lifts the drop to ~-10 dB with phases set directly, but thermal
//    crosstalk ruins it: tuning ring i warms the tuned ring i-1 by up to ~0.8
//    rad, and on simulated chips the median drop after the pass falls to -43
//    dB. Sending every ring to a through MINIMUM (with rings 1..i on resonance
//    the through is at a minimum along each of them, so a later ring's
//    crosstalk costs little) gives a median of -0.8 dB there, with a tail to
//    about -40 dB that the later stages must recover. Two more measures
//    against crosstalk: on hardware the heaters first go to a home power
//    (45 % of full) and each ring takes the code nearest home for its target,
//    so no ring moves by more than about half a period. With continuous
//    settings each ring's through readings are fitted by the exact ratio of
//    sinusoids: 5 readings when the slope is known, ~20 spread evenly in power
//    over the range when it is not. On hardware that fit fails: with the
//    earlier rings on resonance a ring's through dip is sharp (a fraction of a
//    radian), and its heater's crosstalk detunes the tuned neighbour as it
//    sweeps, tilting the background, so the exact model no longer holds. There
//    each ring is swept on board, coarsely over the whole range and finely
//    around the dip nearest home, and the dip's bottom is taken from the
//    readings; two dips one period apart give the heater's slope (rings with
//    one dip borrow the others'). Crosstalk-free, the through minimum of a ring
//    is at its resonance for ~90 % of the random states of the later rings.
//    Two cases are not, and each left the drop trapped where no single-ring
//    move gets out: (a) ring 2 sits near resonance while ring 1 is swept; the
//    pair's supermodes split ring 1's dip in two, neither at its resonance.
//    Ring 1 alone shows one dip per period, so a second dip that is no alias
//    means exactly this: ring 2 moves a third of a period and ring 1 is swept
//    again. (b) with rings 1..i-1 tuned, ring i at resonance and ring i half a
//    period off both make through minima, and the off one can be deeper. Only
//    the first passes light on, so once the drop stands out of its noise in a
//    sweep, the minimum where it peaks is the resonance.
// 2. drop-cycles. Per ring, readings at the current setting and either side,
//    a least-squares fit of 1/drop = A + B cos + C sin weighted by the drop's
//    own noise, and the ring goes to the fitted peak, unless a reading along
//    the line was higher (readings overrule a fit). On hardware the first
//    cycle reads each ring over its whole range and fits the heater slope as
//    well: the drop now shows one clear peak per period, which pins the slope
//    far better than the through port did. Codes span about one FSR and a bit,
//    so a phase can have two codes; the one nearest the current setting is
//    taken (a 2 pi jump would throw the neighbours' crosstalk about).
//    In ideal mode the fit is exact, so the reading at the new setting is the
//    fit's prediction and each ring costs two reads per cycle.
// 3. joint-newton. Ring-by-ring cycles crawl (each cycle takes only ~30 % off
//    the error: the rings are coupled and crosstalk skews the lines), so near
//    the optimum a full quadratic model of 1/drop in all rings is fitted from
//    1 + 2N + N(N-1) readings and a Newton step taken; later steps re-measure
//    only gradient and diagonal (chord method). In ideal mode two steps take
//    ||phi|| from ~0.05 to ~1e-4 rad. When the model shows no maximum (the drop
//    still weak), more cycles, the first wide, and a retry. Before this stage
//    and before the polish, a ring pinned at an end of its range moves to its
//    alias one period away.
// 4. grid-polish (integer codes only). The fits find a continuous optimum; on
//    the 8-bit grid the best code combination is found by a hill-climb of
//    single-code steps from the best reading, each judged by a real reading.
// 5. edge-escape (integer codes, only when needed). A ring left within a
//    fraction of a radian of an end of its range may want to go beyond it;
//    its alias a period away is tried, the others re-tuned around it, and the
//    branch with the stronger drop kept.
// A hard run (more than ~40 reads per ring after the pass: the drop sat in a
// state that no single-ring move improves, such as rings 3 and 5 both off with
// ring 4 on resonance between them) is run again from another home power,
// whose pass takes another path; the best result is kept.
//
// The best reading seen is tracked throughout; on abort (Objective::read()
// throws AlignmentAborted) those settings are applied and the result says so.
#include <cstdlib>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

#include <Eigen/Dense>

#include "align_fast_detail.hpp"
#include "alignment.hpp"
#include "filter_response.hpp"

namespace ringalign {

namespace fast_detail {

namespace {
constexpr double kTwoPi = 2.0 * M_PI;
constexpr double kGoldenRatio = 0.6180339887498949;
}  // namespace

double InverseSinusoid::inverseAt(double thetaRad) const {
    return a + b * std::cos(thetaRad) + c * std::sin(thetaRad);
}

double InverseSinusoid::bestPhaseRad() const { return wrapPhase(std::atan2(c, b) + M_PI); }

double InverseSinusoid::contrast() const {
    const double r = std::hypot(b, c);
    return (a + r) / (a - r);
}

InverseSinusoid fitInverseSinusoid(const std::vector<double>& thetaRad, const std::vector<double>& drop) {
    InverseSinusoid fit;
    const int m = static_cast<int>(thetaRad.size());
    if (m < 3 || static_cast<int>(drop.size()) != m) return fit;
    Eigen::MatrixXd basis(m, 3);
    Eigen::VectorXd d(m);
    for (int k = 0; k < m; ++k) {
        basis(k, 0) = 1.0;
        basis(k, 1) = std::cos(thetaRad[k]);
        basis(k, 2) = std::sin(thetaRad[k]);
        d(k) = drop[k];
    }
    // Linear start: drop^2 (model - 1/drop) has the drop's own noise, so the
    // readings in the peak count and those buried in noise do not.
    const Eigen::MatrixXd weighted = d.array().square().matrix().asDiagonal() * basis;
    Eigen::Vector3d p = weighted.colPivHouseholderQr().solve(d);
    if (!p.allFinite()) return fit;

    // Gauss-Newton on drop - 1/model, halving steps that leave the model non-positive
    // at a reading or do not lower the residual.
    auto residual = [&](const Eigen::Vector3d& q, Eigen::VectorXd& r) {
        const Eigen::VectorXd model = basis * q;
        if ((model.array() <= 0).any()) return std::numeric_limits<double>::infinity();
        r = d - model.cwiseInverse();
        return r.squaredNorm();
    };
    Eigen::VectorXd r(m);
    double cost = residual(p, r);
    for (int iteration = 0; iteration < 20 && std::isfinite(cost); ++iteration) {
        const Eigen::VectorXd model = basis * p;
        const Eigen::MatrixXd jacobian = model.array().square().inverse().matrix().asDiagonal() * basis;
        // r = d - 1/model;  d(1/model)/dp = -basis/model^2, so the step solves jacobian * step = -r
        Eigen::Vector3d step = jacobian.colPivHouseholderQr().solve(-r);
        if (!step.allFinite()) break;
        bool accepted = false;
        for (int halving = 0; halving < 30; ++halving) {
            Eigen::VectorXd trialR(m);
            const Eigen::Vector3d trial = p + step;
            const double trialCost = residual(trial, trialR);
            if (trialCost <= cost) {
                const double gain = cost - trialCost;
                p = trial;
                r = trialR;
                cost = trialCost;
                accepted = gain > 1e-14 * cost;
                break;
            }
            step *= 0.5;
        }
        if (!accepted) break;
    }
    fit.a = p(0);
    fit.b = p(1);
    fit.c = p(2);
    fit.ok = std::isfinite(cost) && fit.a > std::hypot(fit.b, fit.c);
    return fit;
}

double SinusoidRatio::at(double thetaRad) const {
    const double cs = std::cos(thetaRad), sn = std::sin(thetaRad);
    return (p0 + p1 * cs + p2 * sn) / (1.0 + q1 * cs + q2 * sn);
}

double SinusoidRatio::extremePhaseRad(bool wantMaximum) const {
    // d/dtheta of N/D vanishes where N'D - N D' = 0, which is itself
    // alpha + beta cos + gamma sin = 0 (the second harmonics cancel): two roots.
    const double alpha = p2 * q1 - p1 * q2;
    const double beta = p2 - p0 * q2;
    const double gamma = p0 * q1 - p1;
    const double amplitude = std::hypot(beta, gamma);
    double best = 0, bestValue = 0;
    bool have = false;
    auto consider = [&](double theta) {
        const double v = at(theta) * (wantMaximum ? 1.0 : -1.0);
        if (!have || v > bestValue) {
            best = theta;
            bestValue = v;
            have = true;
        }
    };
    if (amplitude > 0 && std::fabs(alpha) <= amplitude) {
        const double base = std::atan2(gamma, beta);
        const double spread = std::acos(-alpha / amplitude);
        consider(base + spread);
        consider(base - spread);
    } else {
        for (int k = 0; k < 64; ++k) consider(kTwoPi * k / 64);  // flat or degenerate: any sample
    }
    return wrapPhase(best);
}

namespace {

// The linearised ratio fit, each row divided by the previous denominator.
bool solveRatio(const std::vector<double>& theta, const std::vector<double>& thru, const Eigen::VectorXd& rowWeight,
                Eigen::Matrix<double, 5, 1>& p) {
    const int m = static_cast<int>(theta.size());
    Eigen::MatrixXd a(m, 5);
    Eigen::VectorXd rhs(m);
    for (int k = 0; k < m; ++k) {
        const double cs = std::cos(theta[k]), sn = std::sin(theta[k]), w = rowWeight(k);
        a.row(k) << w, w * cs, w * sn, -w * thru[k] * cs, -w * thru[k] * sn;
        rhs(k) = w * thru[k];
    }
    p = a.colPivHouseholderQr().solve(rhs);
    return p.allFinite();
}

SinusoidRatio toRatio(const Eigen::Matrix<double, 5, 1>& p) {
    SinusoidRatio r;
    r.p0 = p(0);
    r.p1 = p(1);
    r.p2 = p(2);
    r.q1 = p(3);
    r.q2 = p(4);
    return r;
}

double ratioCost(const SinusoidRatio& r, const std::vector<double>& theta, const std::vector<double>& thru) {
    double sum = 0;
    for (size_t k = 0; k < theta.size(); ++k) {
        const double e = thru[k] - r.at(theta[k]);
        sum += e * e;
    }
    return sum;
}

SinusoidRatio fitRatio(const std::vector<double>& theta, const std::vector<double>& thru, int iterations) {
    SinusoidRatio fit;
    const int m = static_cast<int>(theta.size());
    if (m < 5 || static_cast<int>(thru.size()) != m) return fit;
    Eigen::VectorXd weight = Eigen::VectorXd::Ones(m);
    Eigen::Matrix<double, 5, 1> p;
    for (int iteration = 0; iteration < iterations; ++iteration) {
        if (!solveRatio(theta, thru, weight, p)) return fit;
        // denominator positive everywhere: |(q1, q2)| < 1
        if (std::hypot(p(3), p(4)) >= 1.0) break;
        for (int k = 0; k < m; ++k) weight(k) = 1.0 / (1.0 + p(3) * std::cos(theta[k]) + p(4) * std::sin(theta[k]));
    }
    fit = toRatio(p);
    fit.ok = p.allFinite() && std::hypot(fit.q1, fit.q2) < 1.0;
    fit.rms = std::sqrt(ratioCost(fit, theta, thru) / m);
    return fit;
}

}  // namespace

SinusoidRatio fitSinusoidRatio(const std::vector<double>& thetaRad, const std::vector<double>& thru) {
    return fitRatio(thetaRad, thru, 4);
}

namespace {

// The slope in [minSlope, maxSlope] with the least cost(slope): a scan fine
// enough that the phase at the largest drive moves < 0.1 rad per step, then
// golden section in the best step's bracket. NaN when no slope fits.
template <typename Cost>
double bestSlope(double maxDrive, double minSlope, double maxSlope, Cost cost) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    if (!(maxDrive > 0) || !(maxSlope > minSlope) || !(minSlope > 0)) return nan;
    const int steps = std::max(2, static_cast<int>(std::ceil((maxSlope - minSlope) * maxDrive / 0.1)));
    double best = nan, bestCost = std::numeric_limits<double>::infinity();
    for (int k = 0; k <= steps; ++k) {
        const double slope = minSlope + (maxSlope - minSlope) * k / steps;
        const double c = cost(slope);
        if (c < bestCost) {
            bestCost = c;
            best = slope;
        }
    }
    if (!std::isfinite(bestCost)) return nan;
    const double width = (maxSlope - minSlope) / steps;
    double lo = std::max(minSlope, best - width), hi = std::min(maxSlope, best + width);
    double x1 = hi - kGoldenRatio * (hi - lo), x2 = lo + kGoldenRatio * (hi - lo);
    double f1 = cost(x1), f2 = cost(x2);
    for (int iteration = 0; iteration < 40 && hi - lo > 1e-7 * best; ++iteration) {
        if (f1 < f2) {
            hi = x2;
            x2 = x1;
            f2 = f1;
            x1 = hi - kGoldenRatio * (hi - lo);
            f1 = cost(x1);
        } else {
            lo = x1;
            x1 = x2;
            f1 = f2;
            x2 = lo + kGoldenRatio * (hi - lo);
            f2 = cost(x2);
        }
    }
    if (std::min(f1, f2) <= bestCost) best = f1 < f2 ? x1 : x2;
    return best;
}

double largestMagnitude(const std::vector<double>& values) {
    double m = 0;
    for (double v : values) m = std::max(m, std::fabs(v));
    return m;
}

}  // namespace

SlopedSinusoidRatio fitSinusoidRatioAndSlope(const std::vector<double>& drive, const std::vector<double>& thru,
                                             double minSlopeRad, double maxSlopeRad) {
    SlopedSinusoidRatio best;
    if (drive.size() < 6 || thru.size() != drive.size()) return best;
    std::vector<double> theta(drive.size());
    auto fitAt = [&](double slope, int iterations) {
        for (size_t k = 0; k < drive.size(); ++k) theta[k] = slope * drive[k];
        return fitRatio(theta, thru, iterations);
    };
    const double slope = bestSlope(largestMagnitude(drive), minSlopeRad, maxSlopeRad, [&](double k) {
        const SinusoidRatio r = fitAt(k, 3);
        return r.ok ? r.rms : std::numeric_limits<double>::infinity();
    });
    if (!std::isfinite(slope)) return best;
    best.slopeRad = slope;
    best.ratio = fitAt(slope, 6);
    return best;
}

SlopedInverseSinusoid fitInverseSinusoidAndSlope(const std::vector<double>& drive, const std::vector<double>& drop,
                                                 double minSlopeRad, double maxSlopeRad) {
    SlopedInverseSinusoid best;
    if (drive.size() < 4 || drop.size() != drive.size()) return best;
    std::vector<double> theta(drive.size());
    auto fitAt = [&](double slope) {
        for (size_t k = 0; k < drive.size(); ++k) theta[k] = slope * drive[k];
        return fitInverseSinusoid(theta, drop);
    };
    const double slope = bestSlope(largestMagnitude(drive), minSlopeRad, maxSlopeRad, [&](double k) {
        const InverseSinusoid f = fitAt(k);
        if (!f.ok) return std::numeric_limits<double>::infinity();
        double cost = 0;
        for (size_t i = 0; i < drive.size(); ++i) {
            const double e = drop[i] - f.dropAt(theta[i]);
            cost += e * e;
        }
        return cost;
    });
    if (!std::isfinite(slope)) return best;
    best.slopeRad = slope;
    best.fit = fitAt(slope);
    return best;
}

}  // namespace fast_detail

namespace {

using namespace fast_detail;
using Clock = std::chrono::steady_clock;
constexpr double kTwoPi = 2.0 * M_PI;

// One run of the method: the objective, what is known about each ring, the
// settings now applied and the best reading seen.
class FastRun {
public:
    FastRun(Objective& objective, const FastOptions& options, AlignmentResult& result)
        : obj_(objective),
          opt_(options),
          result_(result),
          rings_(objective.ringCount()),
          codeMax_(objective.codeMax()),
          integer_(objective.integerCodes()) {
        power_ = options.heaterLaw == FastOptions::HeaterLaw::Power ||
                 (options.heaterLaw == FastOptions::HeaterLaw::Automatic && integer_);
        // Linear law: the settings span one period. Power law: unknown until
        // the through pass (or the first drop cycle) has measured it.
        slopeRad_.assign(rings_, power_ ? 0.0 : kTwoPi);
        // Every reading, also those inside an on-board sweep that an abort
        // cuts short, counts for the best settings seen.
        outerObserver_ = obj_.readObserver();
        obj_.setReadObserver([this](const std::string& stage, const std::vector<double>& applied, const Reading& r) {
            noteReading(applied, r);
            if (outerObserver_) outerObserver_(stage, applied, r);
        });
    }
    ~FastRun() { obj_.setReadObserver(outerObserver_); }
    FastRun(const FastRun&) = delete;
    FastRun& operator=(const FastRun&) = delete;

    void run(const std::vector<double>& startCodes) {
        attempt(startCodes, opt_.homeDriveFraction);
        // A run that needed far more than the usual work after the pass took a
        // hard path: a trapped state that cost retries and long polish walks,
        // or one it never left. The pass from another home power takes another
        // path (FastOptions::retryAfterReadsPerRing); the best run is kept.
        const bool retries = power_ && integer_ && opt_.retryAfterReadsPerRing > 0;
        size_t retried = 0;
        while (retries && retried < opt_.retryHomeDriveFractions.size() &&
               readsAfterPass_ > static_cast<long>(opt_.retryAfterReadsPerRing) * rings_) {
            stagePrefix_ = retried == 0 ? "retry " : "retry " + std::to_string(retried + 1) + " ";
            attempt(startCodes, opt_.retryHomeDriveFractions[retried++]);
            stagePrefix_.clear();
        }
        if (retried > 0 && bestReading_.drop > currentReading().drop) {
            applyWithReading(bestCodes_, bestReading_);
        }
        finish();
    }

    // On abort: the best settings seen, applied without another reading.
    void applyBest() {
        if (!bestCodes_.empty()) obj_.setCodes(bestCodes_);
        result_.codes = obj_.codes();
        result_.finalReading = bestReading_;
    }

private:
    void attempt(const std::vector<double>& startCodes, double homeDriveFraction) {
        attemptBestCodes_.clear();
        std::vector<double> start = startCodes;
        start.resize(rings_, 0.0);
        // Heaters start at the home power: any phase is then within half a
        // period, and a ring's tuning warms its tuned neighbours the least.
        if (power_) {
            homeSetting_ = codeForDrive(homeDriveFraction);
            if (integer_) homeSetting_ = std::round(homeSetting_);
            start.assign(rings_, homeSetting_);
        }
        obj_.setCodes(start);
        codes_ = obj_.codes();
        haveCurrent_ = false;

        const bool slopeKnown = !power_;
        if (opt_.throughPass || !slopeKnown) {
            beginStage("through-pass");
            for (int ring = 0; ring < rings_; ++ring) {
                if (integer_)
                    throughDipStep(ring);
                else
                    throughStep(ring);
            }
            if (integer_) {  // rings whose dip showed no alias borrow the others' slope
                const double slope = fallbackSlope();
                for (double& k : slopeRad_)
                    if (!(k > 0)) k = slope;
            }
            // The pass ends where the through minima are. When a later ring's
            // minimum was not its resonance, the drop there is buried although
            // a setting read on the way gave a far stronger one: start there.
            if (integer_ && attemptBestReading_.drop > opt_.restartFromBestDropRatio * currentReading().drop) {
                applyWithReading(attemptBestCodes_, attemptBestReading_);
            }
            endStage();
        }
        const long readsAtPassEnd = obj_.readCount();

        beginStage("drop-cycles");
        const int beforeJoint = power_ ? opt_.cyclesBeforeJointUnknownSlope : opt_.cyclesBeforeJointKnownSlope;
        dropCycles(opt_.maxJointSteps > 0 ? std::min(beforeJoint, opt_.maxCycles) : opt_.maxCycles, true);
        endStage();

        // A ring pinned at an end of its range cannot follow its optimum any
        // further; its alias one period away can. The jump warms (or cools) the
        // neighbours by 2 pi times the crosstalk, so cycle again after it.
        if (power_ && recentreEdges()) dropCycles(2, false);

        if (opt_.maxJointSteps > 0) {
            beginStage("joint-newton");
            // Far from the optimum the quadratic model can fail: cycle more, retry once.
            // Not near a maximum yet (on hardware: the drop may still be weak):
            // cycle again, the first cycle wide, and retry.
            for (int retry = 0; retry < opt_.jointRetries && !jointStage(); ++retry)
                dropCycles(power_ ? 3 : opt_.maxCycles, power_);
            endStage();
        }

        if (power_ && recentreEdges()) dropCycles(2, false);

        if (integer_) {
            beginStage("grid-polish");
            polish();
            endStage();
        }
        if (power_ && integer_) escapeEdges();
        readsAfterPass_ = obj_.readCount() - readsAtPassEnd;
    }

    double drive(double code) const {
        const double x = code / codeMax_;
        return power_ ? x * x : x;
    }
    double codeForDrive(double s) const {
        s = std::clamp(s, 0.0, 1.0);
        return codeMax_ * (power_ ? std::sqrt(s) : s);
    }

    void beginStage(const std::string& name) {
        obj_.beginStage(stagePrefix_ + name);
        stage_ = stagePrefix_ + name;
    }
    void endStage() {
        const Reading& r = currentReading();
        result_.stages.push_back({stage_, obj_.readCount() - readsAtStart_, codes_, r});
    }

    struct Samples {
        std::vector<double> code, drive;
        std::vector<Reading> reading;
        void add(double c, double s, const Reading& r) {
            code.push_back(c);
            drive.push_back(s);
            reading.push_back(r);
        }
        bool has(double c) const { return std::find(code.begin(), code.end(), c) != code.end(); }
    };

    // Applies settings, reads, remembers the best; returns the applied settings' reading.
    Reading readAt(const std::vector<double>& codes, std::vector<double>* applied = nullptr) {
        obj_.setCodes(codes);
        std::vector<double> actual = obj_.codes();
        const Reading r = obj_.read();
        if (applied) *applied = std::move(actual);
        return r;
    }
    void noteReading(const std::vector<double>& applied, const Reading& r) {
        if (attemptBestCodes_.empty() || r.drop > attemptBestReading_.drop) {
            attemptBestReading_ = r;
            attemptBestCodes_ = applied;
        }
        if (bestCodes_.empty() || r.drop > bestReading_.drop) {
            bestReading_ = r;
            bestCodes_ = applied;
        }
    }

    // The highest setting ring `ring` can take (the station's limit), found
    // without a reading.
    double topSetting(int ring) {
        std::vector<double> request = codes_;
        request[ring] = codeMax_;
        obj_.setCodes(request);
        const double top = obj_.codes()[ring];
        obj_.setCodes(codes_);
        return top;
    }

    // An on-board sweep of ring `ring` (others held) over first..last by step;
    // returns the settings swept with their readings. Leaves the ring there.
    Samples sweepLine(int ring, int first, int last, int step) {
        Samples samples;
        obj_.setCodes(codes_);
        const std::vector<Reading> readings = obj_.sweepRing(ring, first, last, step);
        const std::vector<int> settings = Objective::sweepSettings(first, last, step);
        for (size_t k = 0; k < readings.size() && k < settings.size(); ++k)
            samples.add(settings[k], drive(settings[k]), readings[k]);
        codes_ = obj_.codes();
        haveCurrent_ = false;
        return samples;
    }

    // The reading at codes_, taken once per setting.
    const Reading& currentReading() { return currentReading(false); }
    // measured: a real reading, not a fit's prediction (the through port, the final reading)
    const Reading& currentReading(bool measured) {
        if (!haveCurrent_ || (measured && currentPredicted_)) {
            currentPredicted_ = false;
            current_ = readAt(codes_, &codes_);
            haveCurrent_ = true;
        }
        return current_;
    }

    // The drive of ring `ring` whose phase is `offsetRad` from the current one,
    // moved by whole periods into the range where possible.
    double driveAtOffset(int ring, double offsetRad) const {
        const double slope = slopeRad_[ring];
        const double period = kTwoPi / slope;
        double s = drive(codes_[ring]) + offsetRad / slope;
        while (s > 1.0 && s - period >= 0.0) s -= period;
        while (s < 0.0 && s + period <= 1.0) s += period;
        return std::clamp(s, 0.0, 1.0);
    }


    // Reads ring `ring` at each requested setting (others held), skipping repeats.
    void sampleRing(int ring, const std::vector<double>& settings, Samples& samples) {
        for (double setting : settings) {
            std::vector<double> request = codes_;
            request[ring] = integer_ ? std::round(setting) : setting;
            if (samples.has(request[ring])) continue;
            std::vector<double> applied;
            const Reading r = readAt(request, &applied);
            if (samples.has(applied[ring])) continue;  // clamped onto a setting already read
            samples.add(applied[ring], drive(applied[ring]), r);
        }
    }

    // The setting whose predicted value is highest: the fitted optimum's phase
    // in every period that the range holds (rounded both ways on integer
    // codes) and the two range ends; ties go to the setting nearest the current.
    template <typename Predict>
    double chooseSetting(int ring, double bestPhaseRad, double nearSetting, Predict predict) const {
        const double slope = slopeRad_[ring];
        const double period = kTwoPi / slope;
        std::vector<double> candidates = {0.0, codeMax_};
        double s = bestPhaseRad / slope;
        s -= std::floor(s / period) * period;  // smallest non-negative drive at that phase
        for (; s <= 1.0; s += period) {
            const double c = codeForDrive(s);
            if (integer_) {
                candidates.push_back(std::floor(c));
                candidates.push_back(std::min(codeMax_, std::ceil(c)));
            } else {
                candidates.push_back(c);
            }
        }
        double best = nearSetting, bestValue = -std::numeric_limits<double>::infinity();
        for (double c : candidates) {
            // a branch being tried stays within half a period of where it is
            if (branchLocked_ && std::fabs(drive(c) - drive(nearSetting)) > 0.5 * period) continue;
            const double v = predict(slope * drive(c));
            const double tolerance = 1e-9 * std::fabs(v);
            if (v > bestValue + tolerance ||
                (v >= bestValue - tolerance && std::fabs(c - nearSetting) < std::fabs(best - nearSetting))) {
                best = c;
                bestValue = std::max(v, bestValue);
            }
        }
        return best;
    }

    // Moves ring `ring` to its setting and marks whether a reading there exists.
    double moveRing(int ring, double setting, const Samples& samples) {
        const double before = codes_[ring];
        codes_[ring] = setting;
        haveCurrent_ = false;
        for (size_t k = 0; k < samples.code.size(); ++k)
            if (samples.code[k] == setting) {  // a reading of exactly this setting: reuse it
                applyWithReading(codes_, samples.reading[k]);
            }
        if (integer_) return std::fabs(setting - before);
        return std::fabs(wrapPhase(slopeRad_[ring] * (drive(setting) - drive(before))));
    }

    // Stage 1 for one ring: through minimum for rings 1, 3, 5, ..., maximum for 2, 4, ...
    void throughStep(int ring) {
        const bool wantMaximum = opt_.throughTarget == FastOptions::ThroughTarget::Alternating && ring % 2 == 1;
        Samples samples;
        const Reading& here = currentReading(true);
        samples.add(codes_[ring], drive(codes_[ring]), here);
        SinusoidRatio fit;
        if (slopeRad_[ring] > 0) {
            const int m = std::max(5, opt_.throughSamplesKnownSlope);
            std::vector<double> settings;
            for (int k = 1; k < m; ++k) settings.push_back(codeForDrive(driveAtOffset(ring, kTwoPi * k / m)));
            sampleRing(ring, settings, samples);
            std::vector<double> theta;
            for (double s : samples.drive) theta.push_back(slopeRad_[ring] * s);
            fit = fitSinusoidRatio(theta, thruOf(samples));
        } else {
            const int m = std::max(6, opt_.throughSamplesUnknownSlope);
            std::vector<double> settings;
            for (int k = 0; k < m; ++k) settings.push_back(codeForDrive(static_cast<double>(k) / (m - 1)));
            sampleRing(ring, settings, samples);
            const SlopedSinusoidRatio sloped = fitSinusoidRatioAndSlope(
                samples.drive, thruOf(samples), opt_.minFullScalePhaseRad, opt_.maxFullScalePhaseRad);
            fit = sloped.ratio;
            slopeRad_[ring] = sloped.ratio.ok ? sloped.slopeRad : fallbackSlope();
        }
        double setting;
        if (fit.ok) {
            const double phase = fit.extremePhaseRad(wantMaximum);
            setting = chooseSetting(ring, phase, homeSetting_,
                                    [&](double theta) { return wantMaximum ? fit.at(theta) : -fit.at(theta); });
        } else {
            setting = bestSampled(samples, [&](const Reading& r) { return wantMaximum ? r.thru : -r.thru; });
        }
        moveRing(ring, setting, samples);
    }

    // Stage 1 on hardware: ring `ring`'s through dip, from on-board sweeps.
    // With rings 1..i-1 on resonance, ring i's resonance is a sharp dip of the
    // through port (a fraction of a radian wide) on a background that the
    // heater's crosstalk tilts, which defeats a global fit. So: a coarse sweep
    // over the whole range finds the dips (two of them, one period apart, give
    // the heater's slope), a fine sweep around the dip nearest home finds its
    // bottom, and a parabola through the lowest readings refines it.
    // Applies settings whose reading is already known (taken earlier, not a prediction).
    void applyWithReading(const std::vector<double>& codes, const Reading& reading) {
        obj_.setCodes(codes);
        codes_ = obj_.codes();
        current_ = reading;
        haveCurrent_ = true;
        currentPredicted_ = false;
    }

    void setRingAndApply(int ring, double setting) {
        codes_[ring] = setting;
        obj_.setCodes(codes_);
        codes_ = obj_.codes();
        haveCurrent_ = false;
    }

    // The coarse sweep of one ring over its whole range and the dips it shows.
    struct CoarseDips {
        Samples coarse;
        std::vector<double> dipDrive;  // the ring's resonance and its aliases, in drive
        int reference = -1;            // the coarse sample taken as the resonance
        bool split = false;            // a dip of some depth that is no alias (FastOptions::throughSplitDepthFraction)
    };
    CoarseDips coarseDips(int ring, int top, int coarseStep) {
        CoarseDips d;
        const std::vector<double> lineCentre = codes_;
        d.coarse = sweepLine(ring, 0, top, coarseStep);
        codes_ = lineCentre;
        const Samples& coarse = d.coarse;
        const int m = static_cast<int>(coarse.code.size());
        if (m < 3) return d;
        const std::vector<double> thru = thruOf(coarse);
        const double background = upperMedian(thru);
        const int deepest = static_cast<int>(std::min_element(thru.begin(), thru.end()) - thru.begin());
        const double depth = background - thru[deepest];
        if (!(depth > 0)) return d;
        std::vector<int> minima, deepMinima;  // local minima; those of some depth (dips, aliases, splits)
        for (int k = 0; k < m; ++k) {
            const bool lower = (k == 0 || thru[k] < thru[k - 1]) && (k == m - 1 || thru[k] <= thru[k + 1]);
            if (!lower) continue;
            minima.push_back(k);
            if (background - thru[k] >= opt_.throughSplitDepthFraction * depth) deepMinima.push_back(k);
        }
        // The drop near each minimum (the coarse step can straddle its peak).
        const std::vector<double> drop = dropOf(coarse);
        auto dropNear = [&](int k) {
            double v = drop[k];
            if (k > 0) v = std::max(v, drop[k - 1]);
            if (k < m - 1) v = std::max(v, drop[k + 1]);
            return v;
        };
        const double dropBackground = std::max(upperMedian(drop), 0.0);
        // Which minimum is the ring's resonance: the deepest, unless the drop,
        // once it stands out of its background, clearly peaks at another (with
        // the earlier rings tuned, ring i at resonance and ring i a half period
        // off both make through minima; only the first passes light on).
        int strongest = deepest;
        for (int k : minima)
            if (dropNear(k) > dropNear(strongest)) strongest = k;
        const double ratio = opt_.throughDropInformsRatio;
        const bool dropInforms = dropNear(strongest) > ratio * dropBackground;
        const int reference = dropInforms && dropNear(strongest) > ratio * dropNear(deepest) ? strongest : deepest;
        d.reference = reference;
        const double refDepth = background - thru[reference];
        // Aliases of the reference: one period away, the same resonance. By the
        // drop where it shows (a heater's crosstalk makes the through depths of
        // aliases differ), else by depth.
        for (int k : dropInforms ? minima : deepMinima) {
            const bool alias = dropInforms ? dropNear(k) * ratio > dropNear(reference) && dropNear(k) > ratio * dropBackground
                                           : std::fabs(background - thru[k] - refDepth) <=
                                                 (1.0 - opt_.throughAliasDepthFraction) * depth;
            if (!alias) {
                if (!dropInforms) d.split = true;
                continue;
            }
            double s = coarse.drive[k];
            if (k > 0 && k < m - 1) s = parabolaVertex(coarse.drive[k - 1], coarse.drive[k], coarse.drive[k + 1], thru[k - 1], thru[k], thru[k + 1]);
            d.dipDrive.push_back(s);
        }
        return d;
    }

    void throughDipStep(int ring) {
        const int coarseStep = std::max(1, opt_.throughCoarseStepCodes);
        const int fineStep = std::max(1, opt_.throughFineStepCodes);
        const int top = static_cast<int>(topSetting(ring));
        CoarseDips dips = coarseDips(ring, top, coarseStep);
        // ring 1 only: a later ring's sweep has tuned rings before it, whose own
        // features are legitimate second dips (FastOptions::throughSplitDepthFraction)
        if (dips.split && ring == 0 && rings_ > 1) {
            const double before = codes_[1];
            const double s = drive(before), d = opt_.throughSplitDetuneDrive, top1 = drive(topSetting(1));
            setRingAndApply(1, settingForDrive(s + d <= top1 ? s + d : std::max(0.0, s - d)));
            CoarseDips detuned = coarseDips(ring, top, coarseStep);
            if (!detuned.split)
                dips = std::move(detuned);
            else
                setRingAndApply(1, before);
        }
        if (dips.reference < 0) return;
        const Samples& coarse = dips.coarse;
        const std::vector<double>& dipDrive = dips.dipDrive;
        const int reference = dips.reference;
        const std::vector<double> lineCentre = codes_;
        if (dipDrive.size() >= 2) {
            // neighbouring dips one period apart
            double spacing = std::numeric_limits<double>::infinity();
            for (size_t k = 1; k < dipDrive.size(); ++k) spacing = std::min(spacing, dipDrive[k] - dipDrive[k - 1]);
            const double slope = kTwoPi / spacing;
            if (slope >= opt_.minFullScalePhaseRad && slope <= opt_.maxFullScalePhaseRad) slopeRad_[ring] = slope;
        }
        // the dip nearest home
        double chosen = coarse.code[reference];
        double bestDistance = std::numeric_limits<double>::infinity();
        for (double s : dipDrive) {
            const double c = codeForDrive(s);
            if (std::fabs(c - homeSetting_) < bestDistance) {
                bestDistance = std::fabs(c - homeSetting_);
                chosen = std::round(c);
            }
        }
        const int first = std::max(0, static_cast<int>(chosen) - coarseStep);
        const int last = std::min(top, static_cast<int>(chosen) + coarseStep);
        const Samples fine = sweepLine(ring, first, last, fineStep);
        codes_ = lineCentre;
        const std::vector<double> fineThru = thruOf(fine);
        const int n = static_cast<int>(fine.code.size());
        const int low = static_cast<int>(std::min_element(fineThru.begin(), fineThru.end()) - fineThru.begin());
        double setting = fine.code[low];
        if (low > 0 && low < n - 1)
            setting = std::round(parabolaVertex(fine.code[low - 1], fine.code[low], fine.code[low + 1], fineThru[low - 1], fineThru[low], fineThru[low + 1]));
        setting = std::clamp(setting, 0.0, static_cast<double>(top));
        moveRing(ring, setting, fine);
    }

    static double parabolaVertex(double x0, double x1, double x2, double y0, double y1, double y2) {
        const double d1 = (y1 - y0) / (x1 - x0), d2 = (y2 - y1) / (x2 - x1);
        const double curvature = (d2 - d1) / (x2 - x0);
        if (!(curvature > 0)) return x1;
        return std::clamp(0.5 * (x0 + x1) - d1 / (2 * curvature), std::min(x0, x2), std::max(x0, x2));
    }

    // Stage 2 for one ring; returns how far it moved (codes or phase).
    double dropStep(int ring, bool wide) {
        Samples samples;
        const Reading& here = currentReading();
        samples.add(codes_[ring], drive(codes_[ring]), here);
        std::vector<double> settings;
        const bool measureSlope = wide && power_;
        if (measureSlope) {
            // the whole range, evenly in power: the fit also measures the slope
            const int m = std::max(4, opt_.firstCycleSamples);
            for (int k = 0; k < m; ++k) settings.push_back(codeForDrive(static_cast<double>(k) / (m - 1)));
        } else if (wide) {
            const int m = std::max(3, opt_.firstCycleSamplesKnownSlope);
            for (int k = 1; k < m; ++k) settings.push_back(codeForDrive(driveAtOffset(ring, kTwoPi * k / m)));
        } else {
            const double offset = power_ ? opt_.probeOffsetUnknownSlopeRad : opt_.probeOffsetKnownSlopeRad;
            for (double sign : {-1.0, 1.0}) {
                double c = codeForDrive(driveAtOffset(ring, sign * offset));
                // on the integer grid a probe must be at least one code away
                if (integer_ && std::round(c) == codes_[ring]) c = codes_[ring] + sign;
                if (c >= 0 && c <= codeMax_) settings.push_back(c);
            }
        }
        sampleRing(ring, settings, samples);
        std::vector<double> theta, drop;
        for (size_t k = 0; k < samples.code.size(); ++k) {
            theta.push_back(slopeRad_[ring] * samples.drive[k]);
            drop.push_back(samples.reading[k].drop);
        }
        InverseSinusoid fit;
        if (measureSlope) {
            const SlopedInverseSinusoid sloped = fitInverseSinusoidAndSlope(
                samples.drive, drop, opt_.minFullScalePhaseRad, opt_.maxFullScalePhaseRad);
            if (sloped.fit.ok) slopeRad_[ring] = sloped.slopeRad;
            fit = sloped.fit;
        } else {
            fit = fitInverseSinusoid(theta, drop);
        }
        double setting;
        if (fit.ok) {
            setting = chooseSetting(ring, fit.bestPhaseRad(), codes_[ring], [&](double t) { return fit.dropAt(t); });
        } else {
            setting = bestSampled(samples, [](const Reading& r) { return r.drop; });
        }
        double moved = moveRing(ring, setting, samples);
        // Readings overrule a fit: if the fitted peak reads lower than the best
        // reading along the line, take that reading's setting (the read here is
        // the next line's centre, so this costs nothing).
        if (!haveCurrent_ && (integer_ || !opt_.predictSettledDrop)) {
            const double bestSetting = bestSampled(samples, [](const Reading& r) { return r.drop; });
            double bestDrop = -std::numeric_limits<double>::infinity();
            for (size_t k = 0; k < samples.code.size(); ++k)
                if (samples.code[k] == bestSetting) bestDrop = samples.reading[k].drop;
            if (currentReading().drop < bestDrop) {
                codes_[ring] = samples.code[0];  // the line's centre, for the move's size
                moved = moveRing(ring, bestSetting, samples);
            }
        }
        // Continuous settings: the fit, exact there, predicts the reading at the
        // new setting, and the next ring's line needs only that value.
        if (!haveCurrent_ && fit.ok && !integer_ && opt_.predictSettledDrop) {
            obj_.setCodes(codes_);
            codes_ = obj_.codes();
            current_ = {fit.dropAt(slopeRad_[ring] * drive(codes_[ring])), std::numeric_limits<double>::quiet_NaN()};
            haveCurrent_ = true;
            currentPredicted_ = true;
        }
        return moved;
    }

    // Stage 3: Newton steps on 1/drop in phase-scaled drive y_i = K_i s_i
    // (phase is linear in drive, crosstalk included). The first step fits a
    // full quadratic model by least squares to readings at the centre, at +-h
    // along each ring and at +-(h, h) along each pair of rings (the symmetric
    // pair design cancels the third-order error of a one-sided difference);
    // later steps re-measure only the gradient and the diagonal along the axes
    // and keep the cross terms (a chord method: cheap, and the cross terms
    // hardly change near the optimum). All fits use the settings actually
    // applied, so rounding and clamping are accounted for. Returns false when
    // the model is unusable (not a maximum of the drop, degenerate).
    bool jointStage() {
        const int n = rings_;
        Eigen::MatrixXd hess;
        bool haveHessian = false;
        for (int step = 0; step < opt_.maxJointSteps; ++step) {
            const std::vector<double> centre = codes_;
            const Reading here = currentReading();
            if (!(here.drop > 0)) return false;
            std::vector<double> y0(n);
            for (int i = 0; i < n; ++i) y0[i] = slopeRad_[i] * drive(centre[i]);
            const double h = power_ ? opt_.jointProbeUnknownSlopeRad : opt_.jointProbeKnownSlopeRad;
            std::vector<std::vector<double>> offsets;
            for (int i = 0; i < n; ++i)
                for (double sign : {1.0, -1.0}) {
                    std::vector<double> d(n, 0.0);
                    d[i] = sign * h;
                    offsets.push_back(d);
                }
            if (!haveHessian)
                for (int i = 0; i < n; ++i)
                    for (int j = i + 1; j < n; ++j)
                        for (double sign : {1.0, -1.0}) {
                            std::vector<double> d(n, 0.0);
                            d[i] = d[j] = sign * h;
                            offsets.push_back(d);
                        }
            // rows: displacement (in y) of each applied setting and 1/drop there
            std::vector<Eigen::VectorXd> displacement;
            std::vector<double> value;
            auto record = [&](const std::vector<double>& applied, double drop) {
                Eigen::VectorXd d(n);
                for (int i = 0; i < n; ++i) d(i) = slopeRad_[i] * drive(applied[i]) - y0[i];
                displacement.push_back(d);
                value.push_back(1.0 / drop);
            };
            record(centre, here.drop);
            for (const auto& offset : offsets) {
                std::vector<double> applied;
                const Reading r = readAt(probeSettings(centre, offset), &applied);
                if (!(r.drop > 0)) return false;
                record(applied, r.drop);
            }
            Eigen::VectorXd g(n);
            if (!haveHessian) {
                // f = c + g.d + 1/2 d'Hd, all of c, g, H unknown
                const int terms = 1 + n + n * (n + 1) / 2;
                Eigen::MatrixXd design(static_cast<int>(value.size()), terms);
                for (int row = 0; row < design.rows(); ++row) {
                    const Eigen::VectorXd& d = displacement[row];
                    int col = 0;
                    design(row, col++) = 1.0;
                    for (int i = 0; i < n; ++i) design(row, col++) = d(i);
                    for (int i = 0; i < n; ++i)
                        for (int j = i; j < n; ++j) design(row, col++) = (i == j ? 0.5 : 1.0) * d(i) * d(j);
                }
                const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
                if (qr.rank() < terms) return false;
                const Eigen::VectorXd q = qr.solve(Eigen::Map<const Eigen::VectorXd>(value.data(), value.size()));
                g = q.segment(1, n);
                hess.resize(n, n);
                int col = 1 + n;
                for (int i = 0; i < n; ++i)
                    for (int j = i; j < n; ++j) hess(i, j) = hess(j, i) = q(col++);
                haveHessian = true;
            } else {
                // cross terms kept: f - 1/2 sum_{i != j} H_ij d_i d_j = c + g.d + 1/2 sum_i H_ii d_i^2
                const int terms = 1 + 2 * n;
                Eigen::MatrixXd design(static_cast<int>(value.size()), terms);
                Eigen::VectorXd rhs(design.rows());
                for (int row = 0; row < design.rows(); ++row) {
                    const Eigen::VectorXd& d = displacement[row];
                    const double cross = 0.5 * (d.dot(hess * d) - d.dot(hess.diagonal().cwiseProduct(d)));
                    design(row, 0) = 1.0;
                    for (int i = 0; i < n; ++i) {
                        design(row, 1 + i) = d(i);
                        design(row, 1 + n + i) = 0.5 * d(i) * d(i);
                    }
                    rhs(row) = value[row] - cross;
                }
                const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(design);
                if (qr.rank() < terms) return false;
                const Eigen::VectorXd q = qr.solve(rhs);
                g = q.segment(1, n);
                for (int i = 0; i < n; ++i) hess(i, i) = q(1 + n + i);
            }
            const Eigen::LLT<Eigen::MatrixXd> llt(hess);
            if (llt.info() != Eigen::Success) return false;  // not near a maximum of the drop
            // Take the step; while it reads worse than the centre, shorten it.
            // Exact readings: halve it. Noisy ones: damp it (Levenberg,
            // H + lambda I), which shortens it most along the flat directions,
            // where a model fitted to noisy readings is least sure.
            const double meanCurvature = hess.diagonal().mean();
            bool accepted = false;
            Eigen::VectorXd move = -llt.solve(g);
            for (int attempt = 0; attempt < 3 && !accepted; ++attempt) {
                if (attempt > 0 && power_) {
                    const double lambda = (attempt == 1 ? 0.1 : 1.0) * meanCurvature;
                    move = -(hess + lambda * Eigen::MatrixXd::Identity(n, n)).llt().solve(g);
                } else if (attempt > 0) {
                    move *= 0.5;
                }
                const double largest = move.cwiseAbs().maxCoeff();
                if (!std::isfinite(largest)) return false;
                if (largest > opt_.jointMaxStepRad) move *= opt_.jointMaxStepRad / largest;
                std::vector<double> request = centre;
                for (int i = 0; i < n; ++i) request[i] = settingForDrive(drive(centre[i]) + move(i) / slopeRad_[i]);
                if (request == centre) break;  // rounds to no change: nothing left for Newton to do
                std::vector<double> applied;
                const Reading r = readAt(request, &applied);
                if (r.drop > here.drop) {
                    codes_ = applied;
                    current_ = r;
                    haveCurrent_ = true;
                    currentPredicted_ = false;
                    accepted = true;
                }
            }
            if (!accepted) {
                applyWithReading(centre, here);
                // On the grid: converged as far as readings can tell. With
                // continuous settings a step that fails is a model that fails.
                return integer_;
            }
            if (move.cwiseAbs().maxCoeff() < opt_.convergedPhaseRad) return true;  // the step taken
        }
        return true;
    }

    // Up to `cycles` cycles of dropStep over the rings (the first wide if asked),
    // stopping early once no ring moves by more than the convergence limit.
    void dropCycles(int cycles, bool firstWide) {
        const double limit = integer_ ? opt_.convergedCodes : opt_.convergedPhaseRad;
        for (int cycle = 0; cycle < cycles; ++cycle) {
            double largestMove = 0;  // in codes (integer) or phase (continuous)
            for (int ring = 0; ring < rings_; ++ring)
                largestMove = std::max(largestMove, dropStep(ring, firstWide && cycle == 0));
            if ((cycle > 0 || !firstWide) && largestMove <= limit) break;
        }
    }

    bool recentreEdges() {
        const std::vector<double> request = aliasesAcrossEdges(opt_.edgeMarginRad);
        if (request == codes_) return false;
        codes_ = request;
        haveCurrent_ = false;
        return true;
    }

    // The settings with every ring within `marginRad` of an end of its range
    // moved to its alias one period away, where that lands within the range
    // and as far from its ends.
    std::vector<double> aliasesAcrossEdges(double marginRad) {
        std::vector<double> request = codes_;
        for (int ring = 0; ring < rings_; ++ring) {
            const double period = kTwoPi / slopeRad_[ring];
            const double margin = marginRad / slopeRad_[ring];
            const double top = drive(topSetting(ring));
            const double s = drive(codes_[ring]);
            if (s <= margin && s + period <= top - margin) request[ring] = settingForDrive(s + period);
            if (s >= top - margin && s - period >= margin) request[ring] = settingForDrive(s - period);
        }
        return request;
    }

    double settingForDrive(double s) const {
        const double c = codeForDrive(s);
        return integer_ ? std::round(c) : c;
    }

    // The settings for a probe displaced by `offset` (phase) from `centre`: at
    // least one code on the integer grid, mirrored when beyond the range.
    std::vector<double> probeSettings(const std::vector<double>& centre, const std::vector<double>& offset) const {
        std::vector<double> request = centre;
        for (int i = 0; i < rings_; ++i) {
            if (offset[i] == 0) continue;
            const double target = drive(centre[i]) + offset[i] / slopeRad_[i];
            double c = settingForDrive(target);
            if (integer_ && c == centre[i]) c += offset[i] > 0 ? 1 : -1;
            if (c > codeMax_ || c < 0) {
                c = settingForDrive(drive(centre[i]) - offset[i] / slopeRad_[i]);
                if (integer_ && c == centre[i]) c += offset[i] > 0 ? -1 : 1;
            }
            request[i] = std::clamp(c, 0.0, codeMax_);
        }
        return request;
    }

    // After the polish: a ring left at an end of its range may have its optimum
    // beyond that end, out of reach of every local step (a neighbour's crosstalk
    // or a slope misjudged by a few per cent put it there). Its alias one period
    // away is in range: try that branch, re-tune the others around it, and keep
    // whichever branch reads the stronger drop.
    void escapeEdges() {
        const std::vector<double> request = aliasesAcrossEdges(opt_.edgeEscapeMarginRad);
        if (request == codes_) return;
        beginStage("edge-escape");
        codes_ = request;
        haveCurrent_ = false;
        branchLocked_ = true;
        dropCycles(3, false);
        if (opt_.maxJointSteps > 0) jointStage();
        branchLocked_ = false;
        polishFrom(codes_, currentReading());
        polish();  // from the best of both branches
        endStage();
    }

    // Stage 3: single-code steps from the best reading while they improve it.
    void polish() { polishFrom(attemptBestCodes_, attemptBestReading_); }
    void polishFrom(std::vector<double> best, Reading bestReading) {
        // Directions: each ring alone, then all rings together by the same
        // phase. A passband a little off the target sits on a ridge: every ring
        // alone reads worse, the common shift better.
        const bool common = power_ && rings_ > 1;
        for (int pass = 0; pass < opt_.maxPolishPasses; ++pass) {
            bool improved = false;
            for (int direction = 0; direction < rings_ + (common ? 1 : 0); ++direction) {
                for (double step : {1.0, -1.0}) {
                    // keep stepping the same way while it pays
                    for (;;) {
                        std::vector<double> trial = best;
                        if (direction < rings_) {
                            trial[direction] += step;
                            if (trial[direction] < 0 || trial[direction] > codeMax_) break;
                        } else {
                            trial = commonStep(best, step);
                        }
                        std::vector<double> applied;
                        const Reading r = readAt(trial, &applied);
                        if (applied == best || !(r.drop > bestReading.drop)) break;
                        best = applied;
                        bestReading = r;
                        improved = true;
                    }
                }
            }
            if (!improved) break;
        }
        applyWithReading(best, bestReading);
    }

    // Every ring moved by the same phase, about one code of the ring whose code
    // step is coarsest there, so each ring moves by at least one code.
    std::vector<double> commonStep(const std::vector<double>& codes, double sign) const {
        double phaseStep = 0;
        for (int i = 0; i < rings_; ++i) {
            const double c = std::min(codes[i], codeMax_ - 1);
            phaseStep = std::max(phaseStep, slopeRad_[i] * (drive(c + 1) - drive(c)));
        }
        std::vector<double> trial = codes;
        for (int i = 0; i < rings_; ++i)
            trial[i] = std::clamp(settingForDrive(drive(codes[i]) + sign * phaseStep / slopeRad_[i]), 0.0, codeMax_);
        return trial;
    }

    void finish() {
        obj_.setCodes(codes_);  // a probe may have been the last setting applied
        codes_ = obj_.codes();
        result_.codes = codes_;
        result_.finalReading = currentReading(true);
    }

    template <typename Score>
    static double bestSampled(const Samples& samples, Score score) {
        size_t best = 0;
        for (size_t k = 1; k < samples.code.size(); ++k)
            if (score(samples.reading[k]) > score(samples.reading[best])) best = k;
        return samples.code[best];
    }

    static std::vector<double> thruOf(const Samples& samples) {
        std::vector<double> thru;
        for (const Reading& r : samples.reading) thru.push_back(r.thru);
        return thru;
    }
    static std::vector<double> dropOf(const Samples& samples) {
        std::vector<double> drop;
        for (const Reading& r : samples.reading) drop.push_back(r.drop);
        return drop;
    }
    // The middle value (the upper of the two middle ones for an even count).
    static double upperMedian(std::vector<double> values) {
        std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
        return values[values.size() / 2];
    }

    // A ring whose through fit failed borrows the other rings' slope (the
    // heaters are nominally alike), else the middle of the search range.
    double fallbackSlope() const {
        std::vector<double> known;
        for (double s : slopeRad_)
            if (s > 0) known.push_back(s);
        if (known.empty()) return 0.5 * (opt_.minFullScalePhaseRad + opt_.maxFullScalePhaseRad);
        return upperMedian(known);
    }

public:
    long readsAtStart_ = 0;

private:
    Objective& obj_;
    Objective::ReadObserver outerObserver_;
    const FastOptions& opt_;
    AlignmentResult& result_;
    int rings_;
    double codeMax_;
    bool integer_;
    bool power_ = false;
    std::vector<double> slopeRad_;  // phase per unit drive, per ring
    double homeSetting_ = 0;        // the through pass prefers settings near this
    std::vector<double> codes_;     // applied settings
    Reading current_;
    bool haveCurrent_ = false;
    bool currentPredicted_ = false;  // current_ is a fit's prediction, not a reading
    bool branchLocked_ = false;      // settings stay in the period they are in
    std::vector<double> bestCodes_;  // over the whole run
    Reading bestReading_;
    std::vector<double> attemptBestCodes_;  // since the current attempt's start
    Reading attemptBestReading_;
    long readsAfterPass_ = 0;
    std::string stagePrefix_;
    std::string stage_;
};

}  // namespace

AlignmentResult alignFast(Objective& objective, const FastOptions& options, const std::vector<double>& startCodes) {
    const auto t0 = Clock::now();
    AlignmentResult result;
    FastRun run(objective, options, result);
    run.readsAtStart_ = objective.readCount();
    try {
        run.run(startCodes);
    } catch (const AlignmentAborted&) {
        result.aborted = true;
        run.applyBest();
    }
    result.reads = objective.readCount() - run.readsAtStart_;
    result.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    return result;
}

}  // namespace ringalign
