#include "study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <map>
#include <mutex>
#include <random>
#include <thread>

#include "chip_station.hpp"
#include "error.hpp"
#include "filter_synthesis.hpp"
#include "ideal_objective.hpp"

namespace ringalign {

StudyMode studyModeFromName(const std::string& name) {
    if (name == "ideal") return StudyMode::Ideal;
    if (name == "hardware") return StudyMode::Hardware;
    throw InputError("unknown study mode '" + name + "' (ideal or hardware)");
}

std::string studyModeName(StudyMode mode) { return mode == StudyMode::Ideal ? "ideal" : "hardware"; }

PaperOptions idealPaperOptions() {
    PaperOptions o;
    o.coordinateDescentCycles = 10;
    o.nelderMeadIterations = 400;
    return o;
}

void CrosstalkRange::validate() const {
    if (!(low >= 0 && low <= high && high < 1))
        throw InputError("study: crosstalk must be a fraction in [0, 1) or a range LO-HI within it, got " +
                         std::to_string(low) + "-" + std::to_string(high));
}

std::uint64_t trialSeed(std::uint64_t studySeed, int trial) {
    std::uint64_t z = studySeed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(trial) + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

std::uint64_t trialDesignSeed(std::uint64_t studySeed, int trial) {
    // another SplitMix64 stream than the trial's own, which seeds starts and chips
    return trialSeed(studySeed ^ 0xD35167A5EEDULL, trial);
}

namespace {

// `design`: the trial's filter as designed, which `fast` models (its chip, on
// hardware, differs from it as randomChip draws).
AlignmentOptions methodOptions(const StudyOptions& o, const FilterDesign& design) {
    AlignmentOptions a;
    a.method = o.method;
    a.paper = o.paperOptionsGiven ? o.paper : o.mode == StudyMode::Ideal ? idealPaperOptions() : PaperOptions{};
    a.fast = o.fast;
    if (!a.fast.model.design) a.fast.model.design = design;
    return a;
}

StudyTrial idealTrial(const StudyOptions& o, const FilterResponse& response, int trial) {
    std::mt19937_64 rng(trialSeed(o.seed, trial));
    std::uniform_real_distribution<double> uniform(-M_PI, M_PI);
    std::vector<double> start(response.ringCount());
    for (double& p : start) p = uniform(rng);
    IdealObjective objective(response, start);
    const AlignmentResult r = align(objective, methodOptions(o, response.design()));
    StudyTrial t;
    t.reads = r.reads;
    t.stages = r.stages;
    t.phaseErrorRad = objective.phaseErrorRad();
    t.success = !r.aborted && t.phaseErrorRad <= o.successPhaseRad;
    return t;
}

StudyTrial hardwareTrial(const StudyOptions& o, const FilterDesign& design, int trial) {
    const std::uint64_t seed = trialSeed(o.seed, trial);
    ChipSpec spec = randomChip(seed, design);
    double crosstalk = 0;
    if (o.crosstalk) {  // its own stream: the chip is the one the seed makes, but for its crosstalk
        std::mt19937_64 rng(seed ^ 0xC2055741CULL);
        crosstalk = std::uniform_real_distribution<double>(o.crosstalk->low, o.crosstalk->high)(rng);
        setNearestNeighbourCrosstalk(spec, crosstalk);
    }
    ChipStation station(std::move(spec), o.targetNm, seed ^ 0x5EEDULL);
    const AlignmentResult r = align(station, methodOptions(o, design));
    const SimulatedChip& chip = *station.simulatedChip();
    StudyTrial t;
    t.reads = r.reads;
    t.stages = r.stages;
    t.phaseErrorRad = chip.phaseErrorRad(o.targetNm, r.codes);
    t.dropShortfallDb = chip.dropShortfallDb(o.targetNm, r.codes);
    t.success = !r.aborted && t.dropShortfallDb <= o.successToleranceDb;
    t.crosstalk = crosstalk;
    return t;
}

void checkOptions(const StudyOptions& o) {
    if (o.trials < 1) throw InputError("study: --trials must be at least 1");
    if (o.threads < 1) throw InputError("study: --threads must be at least 1");
    if (o.randomDesigns) o.designRanges.validate();
    if (o.crosstalk) {
        if (o.mode != StudyMode::Hardware) throw InputError("study: crosstalk is a hardware-mode chip's (--mode hardware)");
        o.crosstalk->validate();
    }
}

// The one design of a design-file study, with what every trial records of it.
struct GivenDesign {
    FilterDesign design;
    bool flat = true;
};

GivenDesign givenDesign(const StudyOptions& o) {
    GivenDesign g{loadDesign(o.design)};
    const double ripple = designFigures(g.design).rippleDb;
    g.flat = !(ripple > RandomDesignRanges{}.flatRippleDb);  // NaN (no 1 dB band in the sweep): flat
    return g;
}

StudyTrial trialOn(const StudyOptions& o, const FilterDesign& design, const FilterResponse* response, int trial) {
    if (o.mode == StudyMode::Ideal)
        return response ? idealTrial(o, *response, trial) : idealTrial(o, FilterResponse(design), trial);
    return hardwareTrial(o, design, trial);
}

// Trial i of a random-design study: its own design, then the trial as usual.
StudyTrial randomDesignTrial(const StudyOptions& o, int trial) {
    const RandomDesign d = randomDesign(trialDesignSeed(o.seed, trial), o.designRanges);
    StudyTrial t = trialOn(o, d.design, nullptr, trial);
    t.rings = d.design.ringCount();
    t.response = responseShapeName(d.spec.response);
    t.flat = d.flat;
    return t;
}

StudyTrial givenDesignTrial(const StudyOptions& o, const GivenDesign& g, const FilterResponse& response, int trial) {
    StudyTrial t = trialOn(o, g.design, &response, trial);
    t.rings = g.design.ringCount();
    t.response = "design";
    t.flat = g.flat;
    return t;
}

// Nearest-rank percentile of sorted values.
template <class T>
double percentile(const std::vector<T>& sorted, double fraction) {
    const size_t rank = static_cast<size_t>(std::ceil(fraction * sorted.size()));
    return static_cast<double>(sorted[std::min(sorted.size(), std::max<size_t>(rank, 1)) - 1]);
}

}  // namespace

StudyTrial runStudyTrial(const StudyOptions& o, int trial) {
    checkOptions(o);
    if (o.randomDesigns) return randomDesignTrial(o, trial);
    const GivenDesign g = givenDesign(o);
    return givenDesignTrial(o, g, FilterResponse(g.design), trial);
}

StudyFigures studyFigures(const std::vector<const StudyTrial*>& trials) {
    StudyFigures f;
    f.trials = static_cast<int>(trials.size());
    if (trials.empty()) return f;
    std::vector<long> reads;
    std::vector<double> errors, perRing;
    int successes = 0;
    for (const StudyTrial* t : trials) {
        reads.push_back(t->reads);
        errors.push_back(t->phaseErrorRad);
        perRing.push_back(static_cast<double>(t->reads) / std::max(t->rings, 1));
        successes += t->success;
    }
    std::sort(reads.begin(), reads.end());
    std::sort(errors.begin(), errors.end());
    std::sort(perRing.begin(), perRing.end());
    f.successRate = static_cast<double>(successes) / f.trials;
    f.readsMedian = percentile(reads, 0.5);
    f.readsP95 = percentile(reads, 0.95);
    f.readsMax = reads.back();
    f.phaseErrorMedian = percentile(errors, 0.5);
    f.phaseErrorMax = errors.back();
    f.readsMedianPerRing = percentile(perRing, 0.5);
    return f;
}

namespace {

// Runs trial(i) for every i on the study's threads; the first exception stops them all.
template <class Trial>
void runTrials(const StudyOptions& o, std::vector<StudyTrial>& out, const Trial& trial) {
    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto worker = [&] {
        for (;;) {
            const int i = next.fetch_add(1);
            if (i >= o.trials) return;
            try {
                out[i] = trial(i);
            } catch (...) {
                std::lock_guard<std::mutex> lock(failureMutex);
                if (!failure) failure = std::current_exception();
                next.store(o.trials);  // stop the others
                return;
            }
        }
    };
    const int threads = std::min(o.threads, o.trials);
    std::vector<std::thread> pool;
    for (int k = 1; k < threads; ++k) pool.emplace_back(worker);
    worker();
    for (std::thread& t : pool) t.join();
    if (failure) std::rethrow_exception(failure);
}

void groupFigures(StudyResult& result) {
    std::map<int, std::vector<const StudyTrial*>> byRings;
    std::vector<const StudyTrial*> flat, rippled;
    for (const StudyTrial& t : result.perTrial) {
        byRings[t.rings].push_back(&t);
        (t.flat ? flat : rippled).push_back(&t);
    }
    for (const auto& [rings, trials] : byRings) result.byRings.emplace_back(rings, studyFigures(trials));
    if (!flat.empty()) result.byResponse.emplace_back("flat", studyFigures(flat));
    if (!rippled.empty()) result.byResponse.emplace_back("rippled", studyFigures(rippled));
}

}  // namespace

StudyResult runStudy(const StudyOptions& o) {
    checkOptions(o);
    const auto start = std::chrono::steady_clock::now();
    StudyResult result;
    result.trials = o.trials;
    result.crosstalk = o.crosstalk;
    result.perTrial.resize(o.trials);
    if (o.randomDesigns) {
        runTrials(o, result.perTrial, [&](int i) { return randomDesignTrial(o, i); });
    } else {
        const GivenDesign g = givenDesign(o);
        const FilterResponse response(g.design);
        runTrials(o, result.perTrial, [&](int i) { return givenDesignTrial(o, g, response, i); });
    }
    std::vector<const StudyTrial*> all;
    for (const StudyTrial& t : result.perTrial) all.push_back(&t);
    const StudyFigures f = studyFigures(all);
    result.successRate = f.successRate;
    result.readsMedian = f.readsMedian;
    result.readsP95 = f.readsP95;
    result.readsMax = f.readsMax;
    result.phaseErrorMedian = f.phaseErrorMedian;
    result.phaseErrorMax = f.phaseErrorMax;
    groupFigures(result);
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

namespace {

nlohmann::json figuresJson(const StudyFigures& f) {
    return {{"trials", f.trials},
            {"success_rate", f.successRate},
            {"reads_median", f.readsMedian},
            {"reads_p95", f.readsP95},
            {"reads_max", f.readsMax},
            {"phase_error_median", f.phaseErrorMedian},
            {"phase_error_max", f.phaseErrorMax},
            {"reads_median_per_ring", f.readsMedianPerRing}};
}

}  // namespace

namespace {

nlohmann::json byRingsJson(const std::vector<std::pair<int, StudyFigures>>& groups) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [rings, f] : groups) {
        nlohmann::json j = figuresJson(f);
        j["rings"] = rings;
        out.push_back(j);
    }
    return out;
}

nlohmann::json byResponseJson(const std::vector<std::pair<std::string, StudyFigures>>& groups) {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& [response, f] : groups) {
        nlohmann::json j = figuresJson(f);
        j["response"] = response;
        out.push_back(j);
    }
    return out;
}

}  // namespace

nlohmann::json StudyResult::toJson() const {
    nlohmann::json j = {{"trials", trials},
            {"success_rate", successRate},
            {"reads_median", readsMedian},
            {"reads_p95", readsP95},
            {"reads_max", readsMax},
            {"phase_error_median", phaseErrorMedian},
            {"phase_error_max", phaseErrorMax},
            {"seconds", seconds},
            {"by_rings", byRingsJson(byRings)},
            {"by_response", byResponseJson(byResponse)}};
    if (crosstalk) j["crosstalk"] = {{"low", crosstalk->low}, {"high", crosstalk->high}};
    return j;
}

}  // namespace ringalign
