// Studies (ideal and hardware mode) and the paper's tables on the demo wafer.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "error.hpp"
#include "paper_tables.hpp"
#include "study.hpp"

using namespace ringalign;

namespace {

StudyOptions idealPaper(int trials, int threads, std::uint64_t seed = 5) {
    StudyOptions o;
    o.trials = trials;
    o.threads = threads;
    o.seed = seed;
    o.method = AlignmentMethod::Paper;
    o.mode = StudyMode::Ideal;
    return o;
}

}  // namespace

TEST(Study, IdealPaperStudyMeetsThePapersCriterion) {
    const StudyResult r = runStudy(idealPaper(40, 2));
    EXPECT_EQ(r.trials, 40);
    EXPECT_EQ(r.successRate, 1.0);
    EXPECT_LE(r.phaseErrorMax, 0.02);
    // 10 cycles x 5 rings x 256 brute-sweep settings, then the simplex
    EXPECT_GT(r.readsMedian, 12800);
    EXPECT_LT(r.readsMedian, 13500);
    EXPECT_LE(r.readsMedian, r.readsP95);
    EXPECT_LE(r.readsP95, r.readsMax);
    const auto j = r.toJson();
    for (const char* key : {"trials", "success_rate", "reads_median", "reads_p95", "reads_max", "phase_error_median",
                            "phase_error_max", "seconds"})
        EXPECT_TRUE(j.contains(key)) << key;
}

TEST(Study, SameSeedSameResultsWhateverTheThreads) {
    const StudyResult one = runStudy(idealPaper(12, 1));
    const StudyResult three = runStudy(idealPaper(12, 3));
    ASSERT_EQ(one.perTrial.size(), three.perTrial.size());
    for (size_t i = 0; i < one.perTrial.size(); ++i) {
        EXPECT_EQ(one.perTrial[i].reads, three.perTrial[i].reads);
        EXPECT_EQ(one.perTrial[i].phaseErrorRad, three.perTrial[i].phaseErrorRad);
    }
    // a trial alone is the same trial
    const StudyTrial fifth = runStudyTrial(idealPaper(12, 1), 5);
    EXPECT_EQ(fifth.reads, one.perTrial[5].reads);
    // and another seed is another study
    const StudyResult other = runStudy(idealPaper(12, 1, 6));
    EXPECT_NE(other.perTrial[0].reads, one.perTrial[0].reads);
    EXPECT_NE(trialSeed(5, 0), trialSeed(5, 1));
}

TEST(Study, HardwareModeJudgesTheDropAgainstTheAlignedFilter) {
    StudyOptions o = idealPaper(6, 2);
    o.mode = StudyMode::Hardware;
    const StudyResult r = runStudy(o);
    int successes = 0;
    for (const StudyTrial& t : r.perTrial) {
        EXPECT_EQ(t.success, t.dropShortfallDb <= 0.2);
        EXPECT_GE(t.dropShortfallDb, -1e-9);  // nothing beats every ring on resonance
        EXPECT_EQ(t.reads, 8 * 5 * 256 + 64);  // the experiment's 8 cycles, 40 iterations' evaluations
        successes += t.success;
    }
    EXPECT_DOUBLE_EQ(r.successRate, successes / 6.0);
    EXPECT_GE(successes, 3);
}

TEST(Study, CrosstalkFixedOrDrawnPerTrial) {
    StudyOptions o = idealPaper(4, 1);
    o.mode = StudyMode::Hardware;
    o.method = AlignmentMethod::Fast;
    o.crosstalk = CrosstalkRange{0.3, 0.3};
    const StudyResult fixed = runStudy(o);
    for (const StudyTrial& t : fixed.perTrial) EXPECT_EQ(t.crosstalk, 0.3);
    EXPECT_EQ(fixed.toJson()["crosstalk"]["low"], 0.3);
    o.crosstalk = CrosstalkRange{0.1, 0.5};
    const StudyResult drawn = runStudy(o);
    std::set<double> values;
    for (const StudyTrial& t : drawn.perTrial) {
        EXPECT_GE(t.crosstalk, 0.1);
        EXPECT_LE(t.crosstalk, 0.5);
        values.insert(t.crosstalk);
    }
    EXPECT_EQ(values.size(), 4u);  // one per trial
    EXPECT_FALSE(runStudy(idealPaper(1, 1)).toJson().contains("crosstalk"));
    // without crosstalk the paper's method aligns the chips its trap catches (docs/paper-method.md)
    StudyOptions paper = idealPaper(12, 1, 7);
    paper.mode = StudyMode::Hardware;
    const double asDrawn = runStudy(paper).successRate;
    paper.crosstalk = CrosstalkRange{0, 0};
    EXPECT_EQ(runStudy(paper).successRate, 1.0);
    EXPECT_LT(asDrawn, 1.0);
    // ideal mode has no heaters; a range must be one
    o.crosstalk = CrosstalkRange{0.5, 0.1};
    EXPECT_THROW(runStudy(o), InputError);
    o = idealPaper(1, 1);
    o.crosstalk = CrosstalkRange{0.1, 0.1};
    EXPECT_THROW(runStudy(o), InputError);
}

namespace {

StudyOptions randomDesigns(AlignmentMethod method, int trials, int threads, int minRings, int maxRings) {
    StudyOptions o = idealPaper(trials, threads, 11);
    o.method = method;
    o.randomDesigns = true;
    o.designRanges.minRings = minRings;
    o.designRanges.maxRings = maxRings;
    return o;
}

int sumOfTrials(const nlohmann::json& groups) {
    int sum = 0;
    for (const auto& g : groups) sum += g["trials"].get<int>();
    return sum;
}

}  // namespace

TEST(Study, RandomDesignsSameWhateverTheThreads) {
    const StudyOptions o = randomDesigns(AlignmentMethod::Fast, 10, 1, 2, 8);
    StudyOptions three = o;
    three.threads = 3;
    const StudyResult a = runStudy(o), b = runStudy(three);
    ASSERT_EQ(a.perTrial.size(), b.perTrial.size());
    std::set<int> orders;
    for (size_t i = 0; i < a.perTrial.size(); ++i) {
        EXPECT_EQ(a.perTrial[i].rings, b.perTrial[i].rings);
        EXPECT_EQ(a.perTrial[i].response, b.perTrial[i].response);
        EXPECT_EQ(a.perTrial[i].reads, b.perTrial[i].reads);
        EXPECT_EQ(a.perTrial[i].phaseErrorRad, b.perTrial[i].phaseErrorRad);
        orders.insert(a.perTrial[i].rings);
    }
    EXPECT_GE(orders.size(), 3u);  // the designs do differ between trials
    const StudyTrial fourth = runStudyTrial(o, 4);
    EXPECT_EQ(fourth.rings, a.perTrial[4].rings);
    EXPECT_EQ(fourth.reads, a.perTrial[4].reads);
    // the design's seed is not the start's
    EXPECT_NE(trialDesignSeed(11, 4), trialSeed(11, 4));
}

TEST(Study, FiguresPerOrderAndResponseAddUp) {
    StudyOptions o = randomDesigns(AlignmentMethod::Fast, 16, 2, 2, 5);
    o.mode = StudyMode::Hardware;
    const StudyResult r = runStudy(o);
    const auto j = r.toJson();
    ASSERT_TRUE(j.contains("by_rings"));
    ASSERT_TRUE(j.contains("by_response"));
    EXPECT_EQ(sumOfTrials(j["by_rings"]), 16);
    EXPECT_EQ(sumOfTrials(j["by_response"]), 16);
    int previous = 0;
    for (const auto& g : j["by_rings"]) {
        for (const char* key : {"rings", "trials", "success_rate", "reads_median", "reads_p95", "reads_max",
                                "phase_error_median", "phase_error_max", "reads_median_per_ring"})
            EXPECT_TRUE(g.contains(key)) << key;
        const int rings = g["rings"].get<int>();
        EXPECT_GT(rings, previous);
        EXPECT_GE(rings, 2);
        EXPECT_LE(rings, 5);
        previous = rings;
        // the group's figures are its trials'
        std::vector<const StudyTrial*> mine;
        for (const StudyTrial& t : r.perTrial)
            if (t.rings == rings) mine.push_back(&t);
        EXPECT_EQ(g["trials"].get<int>(), static_cast<int>(mine.size()));
        EXPECT_DOUBLE_EQ(g["reads_median"].get<double>(), studyFigures(mine).readsMedian);
        EXPECT_DOUBLE_EQ(g["reads_median_per_ring"].get<double>(), studyFigures(mine).readsMedianPerRing);
    }
    for (const auto& g : j["by_response"]) {
        const std::string response = g["response"];
        EXPECT_TRUE(response == "flat" || response == "rippled") << response;
    }
    for (const StudyTrial& t : r.perTrial) {
        EXPECT_TRUE(t.response == "butterworth" || t.response == "chebyshev") << t.response;
        if (t.response == "butterworth") {
            EXPECT_TRUE(t.flat);
        }
        EXPECT_EQ(t.success, t.dropShortfallDb <= 0.2);
    }
}

TEST(Study, DesignFileStudiesReportOneOrder) {
    const StudyResult r = runStudy(idealPaper(3, 1));
    ASSERT_EQ(r.byRings.size(), 1u);
    EXPECT_EQ(r.byRings[0].first, 5);
    EXPECT_EQ(r.byRings[0].second.trials, 3);
    EXPECT_EQ(r.perTrial[0].response, "design");
    EXPECT_EQ(r.perTrial[0].rings, 5);
}

TEST(Study, PaperAlignsSmallRandomDesigns) {
    StudyOptions o = randomDesigns(AlignmentMethod::Paper, 24, 2, 2, 4);
    o.designRanges.chebyshevFraction = 0;  // even-order Chebyshev dips at phi = 0: ||phi|| <= 0.02 is not their maximum
    const StudyResult r = runStudy(o);
    EXPECT_GE(r.successRate, 0.85);
    ASSERT_EQ(r.byRings.size(), 3u);
    for (const auto& [rings, f] : r.byRings) {
        EXPECT_GE(f.successRate, 0.7) << rings << " rings";
        // 10 cycles of 256-setting sweeps per ring, then the simplex
        EXPECT_GT(f.readsMedian, 10 * 256 * rings) << rings << " rings";
    }
    ASSERT_EQ(r.byResponse.size(), 1u);
    EXPECT_EQ(r.byResponse[0].first, "flat");
    for (const StudyTrial& t : r.perTrial) EXPECT_EQ(t.success, t.phaseErrorRad <= 0.02);
}

TEST(Study, RejectsBadOptions) {
    EXPECT_THROW(runStudy(idealPaper(0, 1)), InputError);
    EXPECT_THROW(runStudy(idealPaper(5, 0)), InputError);
    EXPECT_THROW(studyModeFromName("real"), InputError);
    EXPECT_EQ(studyModeFromName("hardware"), StudyMode::Hardware);
    EXPECT_THROW(runStudy(randomDesigns(AlignmentMethod::Fast, 2, 1, 4, 3)), InputError);
}

TEST(PaperTables, SummaryStatistics) {
    const SummaryStats s = summarize({1, 2, 3, 4});
    EXPECT_DOUBLE_EQ(s.mean, 2.5);
    EXPECT_DOUBLE_EQ(s.min, 1);
    EXPECT_DOUBLE_EQ(s.max, 4);
    EXPECT_NEAR(s.std, std::sqrt(5.0 / 3.0), 1e-12);
}

TEST(PaperTables, ReDoneOnTheDemoWafer) {
    PaperTablesOptions o;
    o.repeatTrials = 2;
    const PaperTables t = computePaperTables(o);
    ASSERT_EQ(t.table1.size(), 4u);
    const double references[] = {1547.6, 1548.8, 1550.6, 1552.0};
    for (int i = 0; i < 4; ++i) {
        EXPECT_DOUBLE_EQ(t.table1[i].referenceNm, references[i]);
        // aligned or not, the passband nearest the reference is the one reported
        EXPECT_NEAR(t.table1[i].metrics.centerNm, references[i], 0.2);
        EXPECT_NEAR(t.table1[i].metrics.fsrNm, 2.315, 0.05);
    }
    ASSERT_EQ(t.table2.size(), 2u);
    EXPECT_EQ(t.table2[0].stage, "coordinate-descent");
    EXPECT_EQ(t.table2[1].stage, "nelder-mead");
    for (const StageStatistics& s : t.table2) {
        EXPECT_LE(s.centreNm.min, s.centreNm.mean);
        EXPECT_LE(s.centreNm.mean, s.centreNm.max);
    }
    EXPECT_EQ(t.table2Trials, 2);
    ASSERT_EQ(t.table3.size(), 8u);
    EXPECT_DOUBLE_EQ(t.table3.front().referenceNm, 1547.2);
    EXPECT_DOUBLE_EQ(t.table3.back().referenceNm, 1549.3);
    EXPECT_EQ(t.table3[3].label, "1548.10");
    const auto j = t.toJson();
    EXPECT_EQ(j["table1"].size(), 4u);
    EXPECT_EQ(j["table3"]["rows"].size(), 8u);
    EXPECT_NE(t.toText().find("TABLE III"), std::string::npos);
}

TEST(PaperTables, WithoutCrosstalkThePapersMethodAlignsEveryDieAndStep) {
    // the demo wafer's failures are the crosstalk trap (docs/paper-method.md): as drawn some
    // dies and steps stay unaligned, with none every one aligns
    PaperTablesOptions o;
    o.repeatTrials = 1;
    auto aligned = [](const PaperTables& t) {
        int n = 0;
        for (const TableRow& r : t.table1) n += r.success;
        for (const TableRow& r : t.table3) n += r.success;
        return n;
    };
    EXPECT_LT(aligned(computePaperTables(o)), 12);
    o.crosstalk = 0.0;
    const PaperTables none = computePaperTables(o);
    EXPECT_EQ(aligned(none), 12);
    EXPECT_EQ(none.toJson()["crosstalk"], 0.0);
    EXPECT_NE(none.toText().find("crosstalk 0"), std::string::npos);
}
