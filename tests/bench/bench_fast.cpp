// The `fast` method's figures: success rate and reads (median, p95, max) over
// N trials in ideal mode (uniform starts in [-pi, pi]^5 on paper5, success
// ||phi|| <= 0.02 rad) and hardware mode (one random chip per trial, success
// within 0.2 dB of the aligned filter's drop). Then what the hardware retry
// (FastOptions::Retry::afterReadsPerRing) rests on: with retries off, the reads
// the stages after the through pass needed, on the runs that aligned and on
// those that did not, and how many runs the trigger would send round again.
// Run by hand:
//   build/tests/bench/bench_fast [trials=10000] [threads=2] [seed=1]
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "study.hpp"

using namespace ringalign;

int main(int argc, char** argv) {
    const int trials = argc > 1 ? std::atoi(argv[1]) : 10000;
    const int threads = argc > 2 ? std::atoi(argv[2]) : 2;
    const std::uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
    if (trials < 1 || threads < 1) {
        std::fprintf(stderr, "usage: bench_fast [trials>=1] [threads>=1] [seed]\n");
        return 2;
    }
    int failed = 0;
    for (StudyMode mode : {StudyMode::Ideal, StudyMode::Hardware}) {
        StudyOptions options;
        options.trials = trials;
        options.threads = threads;
        options.seed = seed;
        options.method = AlignmentMethod::Fast;
        options.mode = mode;
        const StudyResult r = runStudy(options);
        std::printf("fast, %s mode, %d trials: success %.2f %%, reads median %.0f p95 %.0f max %ld, "
                    "phase error median %.3g max %.3g rad, %.1f s on %d threads\n",
                    studyModeName(mode).c_str(), r.trials, 100.0 * r.successRate, r.readsMedian, r.readsP95,
                    r.readsMax, r.phaseErrorMedian, r.phaseErrorMax, r.seconds, threads);
        for (size_t i = 0; i < r.perTrial.size(); ++i) {
            const StudyTrial& t = r.perTrial[i];
            if (t.success) continue;
            if (++failed <= 20)
                std::printf("  failed trial %zu: reads %ld, phase error %.3g rad, drop shortfall %.3g dB\n", i, t.reads,
                            t.phaseErrorRad, t.dropShortfallDb);
        }
    }

    StudyOptions once;
    once.trials = trials;
    once.threads = threads;
    once.seed = seed;
    once.method = AlignmentMethod::Fast;
    once.mode = StudyMode::Hardware;
    once.fast.retry.afterReadsPerRing = 0;
    const StudyResult r = runStudy(once);
    std::vector<long> alignedAfterPass, failedAfterPass;
    long trigger = 0;
    for (const StudyTrial& t : r.perTrial) {
        if (!t.stages.empty())
            trigger = static_cast<long>(FastOptions{}.retry.afterReadsPerRing) * t.stages.front().codesAtEnd.size();
        long passEnd = 0;
        for (const StageSummary& s : t.stages)
            if (s.stage == "through-pass") passEnd = s.readsAtEnd;
        (t.success ? alignedAfterPass : failedAfterPass).push_back(t.reads - passEnd);
    }
    std::sort(alignedAfterPass.begin(), alignedAfterPass.end());
    std::sort(failedAfterPass.begin(), failedAfterPass.end());
    const long triggered =
        alignedAfterPass.end() - std::upper_bound(alignedAfterPass.begin(), alignedAfterPass.end(), trigger);
    const long missed = std::upper_bound(failedAfterPass.begin(), failedAfterPass.end(), trigger) -
                        failedAfterPass.begin();
    std::printf("fast, hardware mode, one run each (no retry): success %.2f %%\n", 100.0 * r.successRate);
    if (!alignedAfterPass.empty())
        std::printf("  reads after the through pass, aligned runs: median %ld, p90 %ld\n",
                    alignedAfterPass[alignedAfterPass.size() / 2], alignedAfterPass[alignedAfterPass.size() * 9 / 10]);
    if (!failedAfterPass.empty())
        std::printf("  reads after the through pass, %zu runs not aligned: min %ld, median %ld\n",
                    failedAfterPass.size(), failedAfterPass.front(), failedAfterPass[failedAfterPass.size() / 2]);
    std::printf("  retry trigger (> %ld reads after the pass): %.1f %% of aligned runs, %ld of %zu not aligned missed\n",
                trigger, 100.0 * triggered / std::max<size_t>(alignedAfterPass.size(), 1), missed,
                failedAfterPass.size());
    return 0;
}
