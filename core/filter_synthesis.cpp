#include "filter_synthesis.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include <Eigen/Dense>
#include <nlopt.hpp>

#include "error.hpp"
#include "filter_response.hpp"
#include "spectrum.hpp"

namespace ringalign {

namespace {

constexpr double kappaMin = 1e-4;
constexpr double kappaMax = 0.99;  // randomChip clamps there too
// The `ringalign spectrum` default sweep: 2.5 FSR in 20001 points.
constexpr double cliSpanFsr = 2.5;
constexpr int cliPoints = 20001;

std::string fixed(double v, int digits) {
    std::ostringstream s;
    s.setf(std::ios::fixed);
    s.precision(digits);
    s << v;
    return s.str();
}

double rippleEpsilon(double rippleDb) { return std::sqrt(std::pow(10.0, rippleDb / 10.0) - 1.0); }

// 3 dB edge of the normalised prototype (1 for Butterworth, > 1 for Chebyshev).
double threeDbEdge(const DesignSpec& spec) {
    if (spec.response == ResponseShape::Butterworth) return 1.0;
    return std::cosh(std::acosh(1.0 / rippleEpsilon(spec.rippleDb)) / spec.rings);
}

}  // namespace

ResponseShape responseShapeFromName(const std::string& name) {
    if (name == "butterworth") return ResponseShape::Butterworth;
    if (name == "chebyshev") return ResponseShape::Chebyshev;
    throw InputError("unknown response '" + name + "' (butterworth or chebyshev)");
}

std::string responseShapeName(ResponseShape shape) {
    return shape == ResponseShape::Butterworth ? "butterworth" : "chebyshev";
}

void DesignSpec::validate() const {
    auto fail = [](const std::string& what) { throw InputError("design spec: " + what); };
    auto positive = [](double v) { return v > 0 && std::isfinite(v); };
    if (rings < 1 || rings > 16) fail("rings must be between 1 and 16, is " + std::to_string(rings));
    // metrics.hpp measures ripple inside the 1 dB band: a 1 dB ripple would hide itself
    if (response == ResponseShape::Chebyshev && !(rippleDb > 0 && rippleDb <= 0.9))
        fail("ripple_db must be in (0, 0.9] dB for a Chebyshev response, is " + fixed(rippleDb, 4));
    if (!positive(bandwidth3dbNm)) fail("bandwidth_3db_nm must be positive");
    if ((fsrNm > 0) == (ringLengthUm > 0)) fail("give exactly one of fsr_nm and ring_length_um (positive)");
    if (!std::isfinite(fsrNm) || !std::isfinite(ringLengthUm)) fail("fsr_nm and ring_length_um must be finite");
    if (!(lossDbPerCm >= 0 && lossDbPerCm <= 1000)) fail("loss_db_per_cm must be in [0, 1000]");
    if (!positive(lambda0Nm)) fail("lambda0_nm must be positive");
    if (!positive(neff)) fail("neff must be positive");
    if (!positive(ng)) fail("ng must be positive");
    const double fsr = fsrNm > 0 ? fsrNm : lambda0Nm * lambda0Nm / (ng * ringLengthUm * 1e3);
    if (!(bandwidth3dbNm < fsr))
        fail("bandwidth_3db_nm " + fixed(bandwidth3dbNm, 4) + " nm must be under the FSR (" + fixed(fsr, 4) + " nm)");
}

std::vector<double> lowpassPrototype(ResponseShape shape, int n, double rippleDb) {
    if (n < 1) throw InputError("low-pass prototype needs at least 1 ring");
    std::vector<double> g(n + 2, 1.0);
    auto a = [n](int k) { return std::sin((2 * k - 1) * M_PI / (2.0 * n)); };
    if (shape == ResponseShape::Butterworth) {
        for (int k = 1; k <= n; ++k) g[k] = 2.0 * a(k);
        return g;
    }
    if (!(rippleDb > 0)) throw InputError("Chebyshev prototype needs a positive ripple");
    // Matthaei, Young & Jones: beta = ln coth(R / 17.37), gamma = sinh(beta / 2N)
    const double beta = std::log(1.0 / std::tanh(rippleDb / (40.0 / std::log(10.0))));
    const double gamma = std::sinh(beta / (2.0 * n));
    auto b = [&](int k) { return gamma * gamma + std::pow(std::sin(k * M_PI / n), 2); };
    g[1] = 2.0 * a(1) / gamma;
    for (int k = 2; k <= n; ++k) g[k] = 4.0 * a(k - 1) * a(k) / (b(k - 1) * g[k - 1]);
    g[n + 1] = n % 2 ? 1.0 : std::pow(1.0 / std::tanh(beta / 4.0), 2);
    return g;
}

double specRingLengthUm(const DesignSpec& spec) {
    if (spec.ringLengthUm > 0) return spec.ringLengthUm;
    const double lengthUm = spec.lambda0Nm * spec.lambda0Nm / (spec.ng * spec.fsrNm) * 1e-3;
    // A whole number of wavelengths puts a resonance on lambda0, where the
    // spectrum is centred; only when that moves the FSR by <= 0.5 %.
    const double order = std::round(spec.neff * lengthUm * 1e3 / spec.lambda0Nm);
    const double snappedUm = order * spec.lambda0Nm / spec.neff * 1e-3;
    return order >= 1 && std::fabs(snappedUm / lengthUm - 1.0) <= 0.005 ? snappedUm : lengthUm;
}

namespace {

// sin() arguments of the closed-form couplings (Little 1997, in units of the
// FSR): bus (1 - t^2)/t = 2 sin(pi B / g0 g1), inner kappa = sin(pi B / sqrt(g_i g_i+1)),
// B the prototype-edge band over the FSR. Exact for one ring and for the
// splitting of two coupled rings; beyond pi/2 no coupler can do it.
std::vector<double> couplingArguments(const DesignSpec& spec, const std::vector<double>& g, double fsrNm) {
    const int n = spec.rings;
    const double band = spec.bandwidth3dbNm / threeDbEdge(spec) / fsrNm;
    std::vector<double> arg(n + 1);
    arg[0] = M_PI * band / (g[0] * g[1]);
    arg[n] = M_PI * band / (g[n] * g[n + 1]);
    for (int i = 1; i < n; ++i) arg[i] = M_PI * band / std::sqrt(g[i] * g[i + 1]);
    // equal terminations: the coupler pairs (i, N - i) share one value
    for (int i = 0; i <= n / 2; ++i) arg[i] = arg[n - i] = 0.5 * (arg[i] + arg[n - i]);
    return arg;
}

double kappaFromArgument(double arg, bool bus) {
    if (!(arg < M_PI / 2)) return kappaMax;
    if (!bus) return std::clamp(std::sin(arg), kappaMin, kappaMax);
    const double s = 2.0 * std::sin(arg);
    const double t = 0.5 * (std::sqrt(s * s + 4.0) - s);
    return std::clamp(std::sqrt(1.0 - t * t), kappaMin, kappaMax);
}

double specFsrNm(const DesignSpec& spec) {
    return spec.fsrNm > 0 ? spec.fsrNm : spec.lambda0Nm * spec.lambda0Nm / (spec.ng * spec.ringLengthUm * 1e3);
}

FilterDesign designWith(const DesignSpec& spec, std::vector<double> kappa) {
    FilterDesign d;
    d.name = spec.name;
    d.kappa = std::move(kappa);
    d.ringLengthUm = specRingLengthUm(spec);
    d.neff = spec.neff;
    d.ng = spec.ng;
    d.lambda0Nm = spec.lambda0Nm;
    d.lossDbPerCm = spec.lossDbPerCm;
    return d;
}

// The resonance of an unperturbed ring nearest lambda0 (a few Newton steps on the phase).
double resonanceNearNm(const FilterDesign& d) {
    const double order = std::round(d.roundTripPhaseRad(d.lambda0Nm) / (2 * M_PI));
    double wavelengthNm = d.lambda0Nm;
    for (int k = 0; k < 4; ++k) {
        const double slope = -2 * M_PI * d.ng * d.ringLengthUm * 1e3 / (wavelengthNm * wavelengthNm);
        wavelengthNm -= (d.roundTripPhaseRad(wavelengthNm) - 2 * M_PI * order) / slope;
    }
    return wavelengthNm;
}

}  // namespace

std::vector<double> prototypeCouplings(const DesignSpec& spec) {
    spec.validate();
    const std::vector<double> g = lowpassPrototype(spec.response, spec.rings, spec.rippleDb);
    const std::vector<double> arg = couplingArguments(spec, g, specFsrNm(spec));
    std::vector<double> kappa(arg.size());
    for (size_t i = 0; i < arg.size(); ++i) {
        if (!(arg[i] < M_PI / 2))
            throw InputError("design spec: the 3 dB band of " + fixed(spec.bandwidth3dbNm, 4) +
                             " nm is too wide for the FSR with " + std::to_string(spec.rings) +
                             " rings: coupler " + std::to_string(i) + " would need kappa >= 1");
        kappa[i] = kappaFromArgument(arg[i], i == 0 || i + 1 == arg.size());
    }
    return kappa;
}

std::vector<double> alignedDropCurvatures(const FilterDesign& design) {
    const FilterResponse response(design);
    const int n = design.ringCount();
    constexpr double h = 1e-3;  // rad: well inside any passband, far above roundoff
    std::vector<double> p(n, 0.0);
    auto dropDb = [&](int a, double da, int b, double db) {
        p.assign(n, 0.0);
        p[a] += da;
        p[b] += db;
        return powerToDb(response.dropPower(p));
    };
    Eigen::MatrixXd hessian(n, n);
    for (int a = 0; a < n; ++a)
        for (int b = a; b < n; ++b)
            hessian(a, b) = hessian(b, a) =
                (dropDb(a, h, b, h) - dropDb(a, h, b, -h) - dropDb(a, -h, b, h) + dropDb(a, -h, b, -h)) / (4 * h * h);
    const Eigen::VectorXd eigen = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(hessian).eigenvalues();
    return std::vector<double>(eigen.data(), eigen.data() + n);
}

PassbandMetrics designFigures(const FilterDesign& design) {
    const double fsr = design.fsrEstimateNm();
    const Spectrum s = computeSpectrum(FilterResponse(design), design.lambda0Nm - 0.5 * cliSpanFsr * fsr,
                                       design.lambda0Nm + 0.5 * cliSpanFsr * fsr, cliPoints);
    return measurePassband(s);
}

namespace {

// Least squares on the design's figures (in units of their tolerances) plus,
// with a smaller weight, the shape of the prototype's response in dB: the
// figures alone leave a family of coupling sets for N >= 3, the shape picks
// the one with the prototype's skirts.
class Refinement {
public:
    Refinement(const DesignSpec& spec, const SynthesisTolerances& tol, FilterDesign design)
        : spec_(spec), tol_(tol), design_(std::move(design)) {
        const double fsr = design_.fsrEstimateNm();
        centreNm_ = resonanceNearNm(design_);
        const double halfSpan = std::min(1.25 * spec.bandwidth3dbNm, 0.45 * fsr);
        startNm_ = centreNm_ - halfSpan;
        stopNm_ = centreNm_ + halfSpan;
        prototypeDb_ = prototypeShapeDb(fsr);
    }

    // Refines design().kappa in place, keeping kappa_i = kappa_{N-i}.
    void run(double shapeWeight, int maxEvaluations) {
        shapeWeight_ = shapeWeight;
        const int n = design_.ringCount();
        const int free = n / 2 + 1;
        std::vector<double> x(free), lo(free, std::log(kappaMin)), hi(free, std::log(kappaMax));
        for (int i = 0; i < free; ++i) x[i] = std::log(design_.kappa[i]);
        nlopt::opt nm(nlopt::LN_NELDERMEAD, static_cast<unsigned>(free));
        nm.set_lower_bounds(lo);
        nm.set_upper_bounds(hi);
        nm.set_initial_step(0.05);  // 5 % of each coupling
        nm.set_maxeval(maxEvaluations);
        nm.set_xtol_rel(1e-7);
        nm.set_ftol_abs(1e-9);
        nm.set_min_objective(
            [](unsigned, const double* v, double*, void* self) {
                auto* r = static_cast<Refinement*>(self);
                return r->cost(std::vector<double>(v, v + r->design_.ringCount() / 2 + 1));
            },
            this);
        double best = cost(x);
        std::vector<double> bestX = x;
        try {
            double value = best;
            nm.optimize(x, value);
            if (value < best) bestX = x;
        } catch (const std::exception&) {
            // roundoff and NLopt failures: keep the start if nothing better came back
        }
        design_.kappa = kappaOf(bestX);
    }

    const FilterDesign& design() const { return design_; }

private:
    const DesignSpec& spec_;
    SynthesisTolerances tol_;
    FilterDesign design_;
    double centreNm_ = 0, startNm_ = 0, stopNm_ = 0, shapeWeight_ = 0;
    static constexpr int points_ = 801;
    static constexpr double floorDb_ = -40;  // the stopband far down is not the shape's business
    std::vector<double> prototypeDb_;

    std::vector<double> kappaOf(const std::vector<double>& x) const {
        const int n = design_.ringCount();
        std::vector<double> kappa(n + 1);
        for (int i = 0; i <= n / 2; ++i) kappa[i] = kappa[n - i] = std::exp(x[i]);
        return kappa;
    }

    // |H|^2 of the prototype at each window sample, detuning mapped by
    // x = sin(phi/2) / sin(phi_edge/2) (periodic in the FSR, as the ring is).
    std::vector<double> prototypeShapeDb(double fsrNm) const {
        const double edgeHalfPhase = M_PI * spec_.bandwidth3dbNm / threeDbEdge(spec_) / fsrNm;
        const double eps2 = spec_.response == ResponseShape::Chebyshev ? std::pow(rippleEpsilon(spec_.rippleDb), 2) : 1.0;
        const double order = std::round(design_.roundTripPhaseRad(centreNm_) / (2 * M_PI));
        std::vector<double> out(points_);
        for (int p = 0; p < points_; ++p) {
            const double wavelengthNm = startNm_ + (stopNm_ - startNm_) * p / (points_ - 1);
            const double phi = design_.roundTripPhaseRad(wavelengthNm) - 2 * M_PI * order;
            const double x = std::fabs(std::sin(phi / 2) / std::sin(edgeHalfPhase / 2));
            const int n = spec_.rings;
            const double tn = x <= 1 ? std::cos(n * std::acos(x)) : std::cosh(n * std::acosh(x));
            const double power = spec_.response == ResponseShape::Chebyshev ? 1.0 / (1.0 + eps2 * tn * tn)
                                                                            : 1.0 / (1.0 + std::pow(x, 2 * n));
            out[p] = std::max(powerToDb(power), floorDb_);
        }
        return out;
    }

    // Over-coupling that offsets the loss's rounding leaves a dip too shallow
    // for the figures to see but a saddle for alignment: curvatures must stay
    // below 0, measured against the steepest one (scale-free).
    double dipPenalty() const {
        if (spec_.response == ResponseShape::Chebyshev && spec_.rings % 2 == 0) return 0.0;  // dips by nature
        const std::vector<double> c = alignedDropCurvatures(design_);
        const double relative = c.back() / std::max(std::fabs(c.front()), 1e-12);
        return relative > -1e-3 ? std::pow((relative + 1e-3) / 0.02, 2) : 0.0;
    }

    double cost(const std::vector<double>& x) {
        design_.kappa = kappaOf(x);
        const Spectrum s = computeSpectrum(FilterResponse(design_), startNm_, stopNm_, points_);
        const PassbandMetrics m = measurePassband(s, centreNm_);
        // a band edge or the ripple band out of the window: far off, but finite for the simplex
        const double bwError =
            std::isfinite(m.bw3dbNm) ? (m.bw3dbNm / spec_.bandwidth3dbNm - 1) / tol_.bandwidthFraction : 100.0;
        const double rippleError =
            std::isfinite(m.rippleDb) ? (m.rippleDb - spec_.targetRippleDb()) / tol_.rippleDb : 100.0;
        double shape = 0;
        if (shapeWeight_ > 0) {
            const double peak = *std::max_element(s.dropDb.begin(), s.dropDb.end());
            for (int p = 0; p < points_; ++p) {
                const double d = std::max(s.dropDb[p] - peak, floorDb_) - prototypeDb_[p];
                shape += d * d;
            }
            shape /= points_;
        }
        return bwError * bwError + rippleError * rippleError + shapeWeight_ * shape + dipPenalty();
    }
};

struct Check {
    bool bandwidth = false, ripple = false, fsr = false;
    bool all() const { return bandwidth && ripple && fsr; }
};

Check check(const DesignSpec& spec, const SynthesisTolerances& tol, const PassbandMetrics& m, double fsrNm) {
    Check c;
    c.bandwidth = std::fabs(m.bw3dbNm / spec.bandwidth3dbNm - 1) <= tol.bandwidthFraction;
    c.ripple = std::fabs(m.rippleDb - spec.targetRippleDb()) <= tol.rippleDb;
    c.fsr = std::fabs(m.fsrNm / fsrNm - 1) <= tol.fsrFraction;
    return c;
}

// The closed-form couplings of a prototype with `rippleDb` (the spec's, or a
// larger one: loss rounds the ripple off the edges, so a lossy odd-order
// Chebyshev needs its couplings over-designed, as predistortion does).
std::vector<double> closedForm(const DesignSpec& spec, double rippleDb, const std::vector<double>& g) {
    DesignSpec s = spec;
    s.rippleDb = rippleDb;
    const std::vector<double> arg = couplingArguments(s, g, specFsrNm(spec));
    std::vector<double> kappa;
    for (size_t i = 0; i < arg.size(); ++i) kappa.push_back(kappaFromArgument(arg[i], i == 0 || i + 1 == arg.size()));
    return kappa;
}

// From one start: the refinement with the shape, then (if a figure is still
// out) without it.
FilterDesign refineFrom(const DesignSpec& spec, const SynthesisTolerances& tol, std::vector<double> kappa,
                        double targetFsrNm, PassbandMetrics& achieved) {
    Refinement refinement(spec, tol, designWith(spec, std::move(kappa)));
    const int evaluations = 120 * (spec.rings / 2 + 1);
    refinement.run(1.0, evaluations);
    achieved = designFigures(refinement.design());
    if (check(spec, tol, achieved, targetFsrNm).all()) return refinement.design();
    refinement.run(0.0, evaluations);
    achieved = designFigures(refinement.design());
    return refinement.design();
}

// Fills everything but the reason.
SynthesisResult refineAndMeasure(const DesignSpec& spec, const SynthesisTolerances& tol) {
    SynthesisResult r;
    r.prototypeG = lowpassPrototype(spec.response, spec.rings, spec.rippleDb);
    r.targetFsrNm = specFsrNm(spec);
    r.initialKappa = closedForm(spec, spec.rippleDb, r.prototypeG);
    r.design = refineFrom(spec, tol, r.initialKappa, r.targetFsrNm, r.achieved);
    r.met = check(spec, tol, r.achieved, r.targetFsrNm).all();
    for (double overDesign : {2.0, 4.0}) {
        if (r.met || spec.response != ResponseShape::Chebyshev || spec.rippleDb * overDesign > 3.0) break;
        const double ripple = spec.rippleDb * overDesign;
        const std::vector<double> start =
            closedForm(spec, ripple, lowpassPrototype(spec.response, spec.rings, ripple));
        PassbandMetrics achieved;
        FilterDesign design = refineFrom(spec, tol, start, r.targetFsrNm, achieved);
        if (check(spec, tol, achieved, r.targetFsrNm).all()) {
            r.design = std::move(design);
            r.achieved = achieved;
            r.met = true;
        }
    }
    return r;
}

std::string whyNotMet(const DesignSpec& spec, const SynthesisTolerances& tol, const SynthesisResult& r) {
    const PassbandMetrics& m = r.achieved;
    const Check c = check(spec, tol, m, r.targetFsrNm);
    std::vector<std::string> parts;
    if (!c.bandwidth)
        parts.push_back("3 dB band " + fixed(m.bw3dbNm, 4) + " nm instead of " + fixed(spec.bandwidth3dbNm, 4) + " nm");
    if (!c.ripple)
        parts.push_back("ripple " + fixed(m.rippleDb, 3) + " dB instead of " + fixed(spec.targetRippleDb(), 3) + " dB");
    if (!c.fsr) parts.push_back("FSR " + fixed(m.fsrNm, 4) + " nm instead of " + fixed(r.targetFsrNm, 4) + " nm");
    std::string reason;
    for (const std::string& p : parts) reason += (reason.empty() ? "" : ", ") + p;

    const std::vector<double> arg = couplingArguments(spec, r.prototypeG, r.targetFsrNm);
    const double widest = *std::max_element(arg.begin(), arg.end());
    const bool atLimit = std::any_of(r.design.kappa.begin(), r.design.kappa.end(),
                                     [](double k) { return k >= kappaMax * 0.999; });
    if (spec.rings == 1 && spec.response == ResponseShape::Chebyshev)
        return reason + ": a single ring has no ripple (ask for butterworth, or 2 rings or more)";
    if (spec.bandwidth3dbNm >= 0.5 * r.targetFsrNm)
        return reason + ": the band is too wide for the FSR, neighbouring passbands merge above half the FSR";
    if (widest >= M_PI / 2 || atLimit)
        return reason + ": the band is too wide for the FSR with " + std::to_string(spec.rings) +
               " rings, a coupler would need kappa >= 1 (the closed form allows a 3 dB band up to about " +
               fixed(spec.bandwidth3dbNm * M_PI / 2 / widest, 4) + " nm)";
    if (spec.bandwidth3dbNm < 20 * cliSpanFsr * r.targetFsrNm / (cliPoints - 1))
        return reason + ": the band is too narrow for the 20001-point spectrum over 2.5 FSR to resolve";
    if (spec.lossDbPerCm > 0) {
        DesignSpec lossless = spec;
        lossless.lossDbPerCm = 0;
        if (refineAndMeasure(lossless, tol).met)
            return reason + ": a loss of " + fixed(spec.lossDbPerCm, 1) +
                   " dB/cm is too high for this band (the rings' own loss rounds the passband; lossless it is met)";
    }
    return reason + ": the refinement found no couplings that meet it";
}

}  // namespace

SynthesisResult synthesizeDesign(const DesignSpec& spec, const SynthesisTolerances& tolerances) {
    spec.validate();
    SynthesisResult r = refineAndMeasure(spec, tolerances);
    if (!r.met) r.reason = whyNotMet(spec, tolerances, r);
    return r;
}

nlohmann::json SynthesisResult::toJson() const {
    return {{"met", met},
            {"reason", reason},
            {"design", nlohmann::json::parse(designToJson(design))},
            {"achieved", metricsJson(achieved)},
            {"target_fsr_nm", targetFsrNm},
            {"prototype_g", prototypeG},
            {"initial_kappa", initialKappa}};
}

}  // namespace ringalign
