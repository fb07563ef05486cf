#include "study.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <mutex>
#include <random>
#include <thread>

#include "chip_station.hpp"
#include "error.hpp"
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

std::uint64_t trialSeed(std::uint64_t studySeed, int trial) {
    std::uint64_t z = studySeed + 0x9E3779B97F4A7C15ULL * (static_cast<std::uint64_t>(trial) + 1);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

namespace {

AlignmentOptions methodOptions(const StudyOptions& o) {
    AlignmentOptions a;
    a.method = o.method;
    a.paper = o.paperOptionsGiven ? o.paper : o.mode == StudyMode::Ideal ? idealPaperOptions() : PaperOptions{};
    a.fast = o.fast;
    return a;
}

StudyTrial idealTrial(const StudyOptions& o, const FilterResponse& response, int trial) {
    std::mt19937_64 rng(trialSeed(o.seed, trial));
    std::uniform_real_distribution<double> uniform(-M_PI, M_PI);
    std::vector<double> start(response.ringCount());
    for (double& p : start) p = uniform(rng);
    IdealObjective objective(response, start);
    const AlignmentResult r = align(objective, methodOptions(o));
    StudyTrial t;
    t.reads = r.reads;
    t.stages = r.stages;
    t.phaseErrorRad = objective.phaseErrorRad();
    t.success = !r.aborted && t.phaseErrorRad <= o.successPhaseRad;
    return t;
}

StudyTrial hardwareTrial(const StudyOptions& o, const FilterDesign& design, int trial) {
    const std::uint64_t seed = trialSeed(o.seed, trial);
    ChipStation station(randomChip(seed, design), o.targetNm, seed ^ 0x5EEDULL);
    const AlignmentResult r = align(station, methodOptions(o));
    const SimulatedChip& chip = *station.simulatedChip();
    StudyTrial t;
    t.reads = r.reads;
    t.stages = r.stages;
    t.phaseErrorRad = chip.phaseErrorRad(o.targetNm, r.codes);
    t.dropShortfallDb = chip.dropShortfallDb(o.targetNm, r.codes);
    t.success = !r.aborted && t.dropShortfallDb <= o.successToleranceDb;
    return t;
}

void checkOptions(const StudyOptions& o) {
    if (o.trials < 1) throw InputError("study: --trials must be at least 1");
    if (o.threads < 1) throw InputError("study: --threads must be at least 1");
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
    const FilterDesign design = loadDesign(o.design);
    if (o.mode == StudyMode::Ideal) return idealTrial(o, FilterResponse(design), trial);
    return hardwareTrial(o, design, trial);
}

StudyResult runStudy(const StudyOptions& o) {
    checkOptions(o);
    const auto start = std::chrono::steady_clock::now();
    const FilterDesign design = loadDesign(o.design);
    const FilterResponse response(design);
    StudyResult result;
    result.trials = o.trials;
    result.perTrial.resize(o.trials);

    std::atomic<int> next{0};
    std::exception_ptr failure;
    std::mutex failureMutex;
    auto worker = [&] {
        for (;;) {
            const int i = next.fetch_add(1);
            if (i >= o.trials) return;
            try {
                result.perTrial[i] =
                    o.mode == StudyMode::Ideal ? idealTrial(o, response, i) : hardwareTrial(o, design, i);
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

    std::vector<long> reads;
    std::vector<double> errors;
    int successes = 0;
    for (const StudyTrial& t : result.perTrial) {
        reads.push_back(t.reads);
        errors.push_back(t.phaseErrorRad);
        successes += t.success;
    }
    std::sort(reads.begin(), reads.end());
    std::sort(errors.begin(), errors.end());
    result.successRate = static_cast<double>(successes) / o.trials;
    result.readsMedian = percentile(reads, 0.5);
    result.readsP95 = percentile(reads, 0.95);
    result.readsMax = reads.back();
    result.phaseErrorMedian = percentile(errors, 0.5);
    result.phaseErrorMax = errors.back();
    result.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return result;
}

nlohmann::json StudyResult::toJson() const {
    return {{"trials", trials},
            {"success_rate", successRate},
            {"reads_median", readsMedian},
            {"reads_p95", readsP95},
            {"reads_max", readsMax},
            {"phase_error_median", phaseErrorMedian},
            {"phase_error_max", phaseErrorMax},
            {"seconds", seconds}};
}

}  // namespace ringalign
