// The design-based model of the `fast` model stage and its least-squares fit
// (docs/fast-method.md#model-stage).
#include "fast_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>

#include <Eigen/Dense>

#include "fast_trig.hpp"
#include "filter_response.hpp"

namespace ringalign::fast_detail {

std::vector<double> ModelParameters::phasesRad(const std::vector<double>& drive) const {
    const size_t n = offsetRad.size();
    std::vector<double> own(n), phase(n);
    for (size_t i = 0; i < n; ++i) own[i] = slopeRad[i] * drive[i];
    for (size_t i = 0; i < n; ++i) {
        double neighbours = 0;
        if (i > 0) neighbours += own[i - 1];
        if (i + 1 < n) neighbours += own[i + 1];
        phase[i] = offsetRad[i] + own[i] + neighbourCrosstalk * neighbours;
    }
    return phase;
}

FilterModel::FilterModel(const FilterDesign& design) : design_(design) {}

FilterDesign FilterModel::chipDesign(const ModelParameters& p) const {
    FilterDesign d = design_;
    const int n = d.ringCount();
    // a wild step must not leave the physical range (kappa in (0, 1), loss >= 0)
    const double scale = std::isfinite(p.innerKappaScale) ? p.innerKappaScale : 1.0;
    for (int k = 1; k < n; ++k) d.kappa[k] = std::clamp(design_.kappa[k] * scale, 1e-4, 0.9999);
    d.lossDbPerCm = design_.lossDbPerCm * (std::isfinite(p.lossScale) ? std::clamp(p.lossScale, 0.0, 100.0) : 1.0);
    return d;
}

FilterResponse FilterModel::response(const ModelParameters& p) const { return FilterResponse(chipDesign(p)); }

Reading FilterModel::predict(const ModelParameters& p, const std::vector<double>& drive) const {
    const FilterResponse response(chipDesign(p));
    const std::vector<double> phase = p.phasesRad(drive);
    return {p.dropGain * response.dropPower(phase.data()), p.thruGain * response.thruPower(phase.data())};
}

double FilterModel::alignedDrop(const ModelParameters& p) const {
    return FilterResponse(chipDesign(p)).alignedDropPower();
}

namespace {

// The free parameters of a config as one vector, and back.
std::vector<double*> freeParameters(ModelParameters& p, const ModelFitConfig& c) {
    std::vector<double*> x;
    for (double& v : p.offsetRad) x.push_back(&v);
    if (c.fitSlopes)
        for (double& v : p.slopeRad) x.push_back(&v);
    if (c.fitInnerKappa) x.push_back(&p.innerKappaScale);
    if (c.fitLoss) x.push_back(&p.lossScale);
    if (c.fitCrosstalk) x.push_back(&p.neighbourCrosstalk);
    return x;
}

double meanSquare(const std::vector<double>& r) {
    double s = 0;
    for (double v : r) s += v * v;
    return r.empty() ? 0.0 : s / r.size();
}

// The gains that best fit readings to transmissions: the through's by linear
// least squares, the drop's by a few fixed-point steps on the log residuals.
void solveGains(const std::vector<ModelObservation>& obs, const std::vector<double>& drop,
                const std::vector<double>& thru, const ModelFitConfig& c, ModelParameters& p) {
    double num = 0, den = 0;
    for (size_t k = 0; k < obs.size(); ++k) {
        num += obs[k].reading.thru * thru[k];
        den += thru[k] * thru[k];
    }
    if (den > 0 && num > 0) p.thruGain = num / den;
    for (int step = 0; step < 4 && !obs.empty(); ++step) {
        double logSum = 0, weight = 0;
        for (size_t k = 0; k < obs.size(); ++k) {
            // d residual / d log gain: how much this reading pins the gain
            const double w = p.dropGain * drop[k] / (p.dropGain * drop[k] + c.dropFloor);
            logSum += w * (std::log(obs[k].reading.drop + c.dropFloor) - std::log(p.dropGain * drop[k] + c.dropFloor));
            weight += w * w;
        }
        if (weight > 0) p.dropGain *= std::exp(logSum / weight);
    }
}

// Physical bounds: no negative loss or crosstalk, slopes the heaters can have.
void project(ModelParameters& p, const ModelFitConfig& c) {
    p.lossScale = std::max(p.lossScale, 0.0);
    p.neighbourCrosstalk = std::max(p.neighbourCrosstalk, 0.0);
    p.innerKappaScale = std::max(p.innerKappaScale, 1e-3);
    if (c.maxSlopeRad > c.minSlopeRad)
        for (double& k : p.slopeRad) k = std::clamp(k, c.minSlopeRad, c.maxSlopeRad);
}

// Offsets per ring tried by a scan, and scans over all rings: finer than
// a resonance's width is not needed, the fit that follows finishes it.
constexpr int kScanPoints = 64;
constexpr int kScanSweeps = 6;

// The fit with the drop's floor lowered in steps: a high floor smooths the
// valleys that buried readings cut into the cost, a low one then uses them.
ModelFit fitContinued(const FilterModel& model, const std::vector<ModelObservation>& obs, const ModelParameters& p,
                      const ModelFitConfig& config) {
    ModelFit f{p, 0, 0};
    for (double raise : {1e4, 1e2, 1.0}) {
        ModelFitConfig c = config;
        c.dropFloor = config.dropFloor * raise;
        if (raise > 1) c.targetRms = 0;
        f = model.fit(obs, f.parameters, c);
    }
    return f;
}

}  // namespace

namespace {

// Each observation's ring phasors, in one array (ring index fastest).
void phasors(const std::vector<ModelObservation>& obs, const ModelParameters& p, int n, std::vector<double>& cs,
             std::vector<double>& sn) {
    std::vector<double> phase(obs.size() * n);
    for (size_t k = 0; k < obs.size(); ++k) {
        const std::vector<double> ph = p.phasesRad(obs[k].drive);
        std::copy(ph.begin(), ph.end(), phase.begin() + k * n);
    }
    cs.resize(phase.size());
    sn.resize(phase.size());
    sinCosBatch(phase.data(), sn.data(), cs.data(), static_cast<int>(phase.size()));
}

void transmission(const FilterResponse& response, const double* c, const double* s, double& drop, double& thru) {
    std::complex<double> d0, n0;
    response.denominator(c, s, d0, n0);
    const double d2 = std::norm(d0);
    drop = response.dropNumerator() / d2;
    thru = std::norm(n0) / d2;
}

void residualPair(const ModelObservation& o, const ModelParameters& p, const ModelFitConfig& c, double drop,
                  double thru, double* out) {
    out[0] = std::log((o.reading.drop + c.dropFloor) / (p.dropGain * drop + c.dropFloor));
    out[1] = (o.reading.thru - p.thruGain * thru) / c.thruScale;
}

}  // namespace

void FilterModel::residuals(const std::vector<ModelObservation>& obs, ModelParameters& p, const ModelFitConfig& c,
                            std::vector<double>& out) const {
    const FilterResponse resp = response(p);
    const int n = ringCount();
    const size_t m = obs.size();
    std::vector<double> drop(m), thru(m), cs, sn;
    phasors(obs, p, n, cs, sn);
    for (size_t k = 0; k < m; ++k) transmission(resp, &cs[k * n], &sn[k * n], drop[k], thru[k]);
    if (c.fitGains) solveGains(obs, drop, thru, c, p);
    out.resize(2 * m);
    for (size_t k = 0; k < m; ++k) residualPair(obs[k], p, c, drop[k], thru[k], &out[2 * k]);
}

// The columns of the offsets and slopes: the rings' phasors turned by a
// small angle (to first order, without another sine per reading).
int FilterModel::phaseJacobian(const std::vector<ModelObservation>& obs, const ModelParameters& p,
                               const ModelFitConfig& c, const std::vector<double>& r, Eigen::MatrixXd& jac) const {
    const FilterResponse resp = response(p);
    const int n = ringCount();
    std::vector<double> cs, sn, cc(n), ss(n);
    phasors(obs, p, n, cs, sn);
    constexpr double h = 1e-7;
    double pair[2], drop, thru;
    auto column = [&](size_t k, int col, const std::vector<std::pair<int, double>>& turns) {
        std::copy(&cs[k * n], &cs[k * n] + n, cc.begin());
        std::copy(&sn[k * n], &sn[k * n] + n, ss.begin());
        for (const auto& [ring, angle] : turns) {
            cc[ring] = cs[k * n + ring] - sn[k * n + ring] * angle;
            ss[ring] = sn[k * n + ring] + cs[k * n + ring] * angle;
        }
        transmission(resp, cc.data(), ss.data(), drop, thru);
        residualPair(obs[k], p, c, drop, thru, pair);
        jac(2 * k, col) = (pair[0] - r[2 * k]) / h;
        jac(2 * k + 1, col) = (pair[1] - r[2 * k + 1]) / h;
    };
    for (size_t k = 0; k < obs.size(); ++k) {
        for (int j = 0; j < n; ++j) column(k, j, {{j, h}});
        if (!c.fitSlopes) continue;
        for (int j = 0; j < n; ++j) {  // slope j turns ring j, and its neighbours by the crosstalk
            const double own = h * obs[k].drive[j];
            std::vector<std::pair<int, double>> turns = {{j, own}};
            if (j > 0) turns.push_back({j - 1, p.neighbourCrosstalk * own});
            if (j + 1 < n) turns.push_back({j + 1, p.neighbourCrosstalk * own});
            column(k, n + j, turns);
        }
    }
    return c.fitSlopes ? 2 * n : n;
}

ModelFit FilterModel::fit(const std::vector<ModelObservation>& obs, const ModelParameters& start,
                          const ModelFitConfig& c) const {
    ModelFit best{start, 0, 0};
    std::vector<double> r, rTrial, rStep;
    residuals(obs, best.parameters, c, r);
    double cost = meanSquare(r);
    double lambda = 1e-3;
    for (int it = 0; it < c.maxIterations && cost > c.targetRms * c.targetRms; ++it) {
        best.iterations = it + 1;
        ModelParameters p = best.parameters;
        std::vector<double*> x = freeParameters(p, c);
        const int q = static_cast<int>(x.size());
        Eigen::MatrixXd jac(r.size(), q);
        for (int j = phaseJacobian(obs, p, c, r, jac); j < q; ++j) {  // forward differences: the model is cheap
            const double saved = *x[j];
            const double h = 1e-7 * std::max(1.0, std::fabs(saved));
            *x[j] = saved + h;
            ModelParameters probe = p;  // gains held: they are re-solved at each accepted step
            ModelFitConfig fixedGains = c;
            fixedGains.fitGains = false;
            residuals(obs, probe, fixedGains, rStep);
            for (size_t k = 0; k < r.size(); ++k) jac(k, j) = (rStep[k] - r[k]) / h;
            *x[j] = saved;
        }
        const Eigen::Map<const Eigen::VectorXd> rv(r.data(), r.size());
        const Eigen::MatrixXd jtj = jac.transpose() * jac;
        const Eigen::VectorXd jtr = jac.transpose() * rv;
        bool accepted = false;
        for (int tries = 0; tries < 12 && !accepted; ++tries) {
            Eigen::MatrixXd a = jtj;
            for (int j = 0; j < q; ++j) a(j, j) += lambda * (jtj(j, j) + 1e-12);
            const Eigen::VectorXd step = a.ldlt().solve(-jtr);
            if (!step.allFinite()) {
                lambda *= 4;
                continue;
            }
            ModelParameters trial = p;
            std::vector<double*> xt = freeParameters(trial, c);
            for (int j = 0; j < q; ++j) *xt[j] += step[j];
            project(trial, c);
            residuals(obs, trial, c, rTrial);
            const double trialCost = meanSquare(rTrial);
            if (std::isfinite(trialCost) && trialCost < cost) {
                accepted = true;
                const bool stalled = cost - trialCost < 1e-10 * cost;
                best.parameters = trial;
                r.swap(rTrial);
                cost = trialCost;
                lambda = std::max(lambda / 3, 1e-9);
                if (stalled) it = c.maxIterations;
            } else {
                lambda *= 4;
            }
        }
        if (!accepted) break;
    }
    for (double& o : best.parameters.offsetRad) o = wrapPhase(o);
    best.rms = std::sqrt(cost);
    return best;
}

void scanOffsets(const FilterModel& model, const std::vector<ModelObservation>& obs, ModelParameters& p,
                 const ModelFitConfig& config, int gridPoints, int sweeps, const SlopeGrid& slopes) {
    if (config.fitGains) {  // the scan holds the gains: solve them for the start
        std::vector<double> r;
        model.residuals(obs, p, config, r);
    }
    const FilterResponse response = model.response(p);
    const int n = model.ringCount();
    const size_t m = obs.size();
    std::vector<double> cs(m * n), sn(m * n), phase(m * n);
    for (size_t k = 0; k < m; ++k) {
        const std::vector<double> ph = p.phasesRad(obs[k].drive);
        for (int i = 0; i < n; ++i) {
            phase[k * n + i] = ph[i];
            cs[k * n + i] = std::cos(ph[i]);
            sn[k * n + i] = std::sin(ph[i]);
        }
    }
    using C = std::complex<double>;
    std::vector<C> dA(m), dB(m), nA(m), nB(m);
    const double floorV = config.dropFloor;
    for (int sweep = 0; sweep < sweeps; ++sweep) {
        bool moved = false;
        for (int i = 0; i < n; ++i) {
            // d0 and n0 are linear in ring i's exp(-j phi): two evaluations per reading give them all
            for (size_t k = 0; k < m; ++k) {
                double* c = &cs[k * n];
                double* s = &sn[k * n];
                const double c0 = c[i], s0 = s[i];
                C d1, n1, d2, n2;
                c[i] = 1, s[i] = 0;
                response.denominator(c, s, d1, n1);
                c[i] = -1;
                response.denominator(c, s, d2, n2);
                c[i] = c0, s[i] = s0;
                dA[k] = 0.5 * (d1 + d2), dB[k] = 0.5 * (d1 - d2);
                nA[k] = 0.5 * (n1 + n2), nB[k] = 0.5 * (n1 - n2);
            }
            // candidates: (offset shift, slope) pairs; the slope grid only when asked
            std::vector<double> slopeCandidates = {p.slopeRad[i]};
            for (int q = 0; q < slopes.count; ++q)
                slopeCandidates.push_back(slopes.minRad + (slopes.maxRad - slopes.minRad) * q / std::max(1, slopes.count - 1));
            double bestCost = std::numeric_limits<double>::infinity(), bestShift = 0, bestSlope = p.slopeRad[i];
            for (double slope : slopeCandidates) {
                for (int g = 0; g < gridPoints; ++g) {
                    const double shift = 2 * M_PI * g / gridPoints;
                    double sum = 0;
                    for (size_t k = 0; k < m && sum < bestCost; ++k) {
                        const double turn = shift + (slope - p.slopeRad[i]) * obs[k].drive[i];
                        const C z = std::polar(1.0, -(phase[k * n + i] + turn));
                        const double d2 = std::norm(dA[k] + dB[k] * z);
                        const double drop = p.dropGain * response.dropNumerator() / d2;
                        const double thru = p.thruGain * std::norm(nA[k] + nB[k] * z) / d2;
                        const double rd = std::log((obs[k].reading.drop + floorV) / (drop + floorV));
                        const double rt = (obs[k].reading.thru - thru) / config.thruScale;
                        sum += rd * rd + rt * rt;
                    }
                    // ties keep the current setting (the first candidate)
                    if (sum < bestCost * (1 - 1e-12)) {
                        bestCost = sum;
                        bestShift = shift;
                        bestSlope = slope;
                    }
                }
            }
            if (bestShift == 0 && bestSlope == p.slopeRad[i]) continue;
            moved = true;
            p.offsetRad[i] += bestShift;
            for (size_t k = 0; k < m; ++k) {
                phase[k * n + i] += bestShift + (bestSlope - p.slopeRad[i]) * obs[k].drive[i];
                cs[k * n + i] = std::cos(phase[k * n + i]);
                sn[k * n + i] = std::sin(phase[k * n + i]);
            }
            p.slopeRad[i] = bestSlope;
        }
        if (!moved) break;
    }
}

ModelFit fitFromStarts(const FilterModel& model, const std::vector<ModelObservation>& obs,
                       const ModelParameters& start, const ModelFitConfig& config, int randomStarts,
                       std::uint64_t seed, const SlopeGrid& slopes) {
    ModelParameters first = start;
    if (slopes.count > 0) scanOffsets(model, obs, first, config, kScanPoints, kScanSweeps, slopes);
    ModelFit best = model.fit(obs, first, config);
    // A scan of each ring's offset over its period (the others held) gets
    // out of the valleys where one ring sits on the wrong feature.
    if (best.rms > config.targetRms) {
        ModelParameters scanned = best.parameters;
        scanOffsets(model, obs, scanned, config, kScanPoints, kScanSweeps, slopes);
        const ModelFit f = fitContinued(model, obs, scanned, config);
        if (f.rms < best.rms) best = f;
    }
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> phase(-M_PI, M_PI);
    std::bernoulli_distribution redraw(0.5);
    for (int k = 0; k < randomStarts && best.rms > config.targetRms; ++k) {
        // some starts keep part of the first guess (most rings are usually
        // right), the others redraw every offset
        ModelParameters p = start;
        const bool all = k % 2 == 1;
        for (double& o : p.offsetRad)
            if (all || redraw(rng)) o = phase(rng);
        scanOffsets(model, obs, p, config, kScanPoints, kScanSweeps, slopes);
        const ModelFit f = fitContinued(model, obs, p, config);
        if (f.rms < best.rms) best = f;
    }
    return best;
}

}  // namespace ringalign::fast_detail
