// The `paper` method, as Mak et al. (2015) ran it: coordinate descent whose
// line search is a brute sweep over every setting of one ring, cycling the
// rings, to climb out of the noise; then Nelder-Mead (here NLopt's
// LN_NELDERMEAD; the paper used SciPy's) to converge. On hardware the simplex's
// floating-point outputs are rounded to integer DAC codes and saturated to the
// range, as the paper did; in ideal mode they stay continuous.
#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <nlopt.hpp>

#include "alignment.hpp"
#include "error.hpp"
#include "run_scaffold.hpp"

namespace ringalign {

namespace {

// NLopt counts objective evaluations, SciPy (the paper's) counted simplex
// iterations; the paper's own run took 346 evaluations for 216 iterations.
constexpr double kEvaluationsPerIteration = 346.0 / 216.0;

class PaperRun {
public:
    PaperRun(Objective& objective, const PaperOptions& options, AlignmentResult& result, RunScaffold& scaffold)
        : obj_(objective), options_(options), result_(result), scaffold_(scaffold) {}

    // Fills the result's codes and final reading; an abort is the scaffold's.
    void run(const std::vector<double>& startCodes) {
        const int n = obj_.ringCount();
        obj_.setCodes(startCodes.empty() ? std::vector<double>(n, 0.0) : startCodes);
        best_.codes = obj_.codes();
        coordinateDescent();
        nelderMead();
        // The simplex's best point is the result (it may be below a noisy sweep maximum).
        obj_.setCodes(best_.codes);
        result_.codes = obj_.codes();
        result_.finalReading = best_.reading;
    }

private:
    struct Point {
        std::vector<double> codes;
        Reading reading{-std::numeric_limits<double>::infinity(), 0};
    };

    Objective& obj_;
    PaperOptions options_;
    AlignmentResult& result_;
    RunScaffold& scaffold_;
    Point best_;

    void coordinateDescent() {
        scaffold_.beginStage("coordinate-descent");
        const int n = obj_.ringCount();
        const int last = static_cast<int>(std::floor(obj_.codeMax()));
        std::vector<double> codes = obj_.codes();
        Point here{codes, {}};
        for (int cycle = 0; cycle < options_.coordinateDescentCycles; ++cycle)
            for (int ring = 0; ring < n; ++ring) {
                const std::vector<Reading> sweep = obj_.sweepRing(ring, 0, last);
                const auto top = std::max_element(sweep.begin(), sweep.end(),
                                                  [](const Reading& a, const Reading& b) { return a.drop < b.drop; });
                codes[ring] = static_cast<double>(top - sweep.begin());
                obj_.setCodes(codes);
                codes = obj_.codes();
                here = {codes, *top};
            }
        if (scaffold_.haveBest()) best_ = {scaffold_.bestCodes(), scaffold_.bestReading()};
        if (options_.coordinateDescentCycles > 0) scaffold_.endStage(here.codes, here.reading);
    }

    void nelderMead() {
        if (options_.nelderMeadIterations <= 0) return;
        scaffold_.beginStage("nelder-mead");
        const int n = obj_.ringCount();
        const double range = obj_.codeMax();
        const bool integer = obj_.integerCodes();
        // Continue from where the sweeps left the filter (the best point of the last sweep).
        std::vector<double> x = obj_.codes();
        Point stageBest{x, {}};
        stageBest.reading.drop = -std::numeric_limits<double>::infinity();

        nlopt::opt nm(nlopt::LN_NELDERMEAD, static_cast<unsigned>(n));
        if (integer) {  // hardware: saturated at the DAC range, as the paper did
            nm.set_lower_bounds(std::vector<double>(n, 0.0));
            nm.set_upper_bounds(std::vector<double>(n, range));
        }  // ideal mode: phases are periodic, the objective wraps settings
        nm.set_initial_step(std::vector<double>(n, options_.nelderMeadInitialStepFraction * range));
        nm.set_maxeval(std::max(1, static_cast<int>(std::lround(options_.nelderMeadIterations *
                                                                 kEvaluationsPerIteration))));
        // Converged once the simplex is finer than what the settings can resolve.
        nm.set_xtol_abs(integer ? 0.5 : 1e-6 * range);

        struct Context {
            PaperRun* run;
            Point* stageBest;
            bool integer;
            std::vector<double> settings;
            std::exception_ptr error;
        } ctx{this, &stageBest, integer, std::vector<double>(n), nullptr};

        auto f = [](unsigned dims, const double* xs, double*, void* data) -> double {
            auto* c = static_cast<Context*>(data);
            for (unsigned i = 0; i < dims; ++i) c->settings[i] = c->integer ? std::round(xs[i]) : xs[i];
            try {
                c->run->obj_.setCodes(c->settings);
                const Reading r = c->run->obj_.read();
                const std::vector<double> applied = c->run->obj_.codes();
                if (r.drop > c->stageBest->reading.drop) *c->stageBest = {applied, r};
                return r.drop;
            } catch (...) {
                // NLopt would swallow the exception's type: keep it, stop, rethrow below.
                c->error = std::current_exception();
                throw nlopt::forced_stop();
            }
        };
        nm.set_max_objective(f, &ctx);
        double value = 0;
        try {
            nm.optimize(x, value);
        } catch (const nlopt::forced_stop&) {
        } catch (const std::runtime_error&) {
            // nlopt::roundoff_limited and NLopt failures: keep the best point seen
        }
        if (ctx.error) std::rethrow_exception(ctx.error);
        best_ = stageBest;
        scaffold_.endStage(stageBest.codes, stageBest.reading);
    }
};

}  // namespace

AlignmentResult alignPaper(Objective& objective, const PaperOptions& options, const std::vector<double>& startCodes) {
    if (options.coordinateDescentCycles < 0 || options.nelderMeadIterations < 0)
        throw InputError("paper method: cycles and iterations must be zero or positive");
    if (!(options.nelderMeadInitialStepFraction > 0 && options.nelderMeadInitialStepFraction <= 1))
        throw InputError("paper method: the Nelder-Mead initial step must be a fraction of the range in (0, 1]");
    if (!startCodes.empty() && static_cast<int>(startCodes.size()) != objective.ringCount())
        throw InputError("start settings: " + std::to_string(startCodes.size()) + " given for " +
                         std::to_string(objective.ringCount()) + " rings");
    AlignmentResult result;
    RunScaffold scaffold(objective, result);
    PaperRun run(objective, options, result, scaffold);
    scaffold.run([&] { run.run(startCodes); });
    return result;
}

}  // namespace ringalign
