#pragma once
// The paper's Tables I-III re-done on the simulated demo wafer:
// I   final filter properties of dies A-D aligned at 1547.6, 1548.8, 1550.6, 1552.0 nm;
// II  50 repeated alignments of die C at 1550.6 nm (from the same initial
//     state, different detector noise): mean/max/min/std after each stage;
// III die B aligned at 1547.2 ... 1549.3 nm in 0.3 nm steps: the paper went
//     back to the initial state between alignments; with a calibration (fast)
//     each step re-targets from the one before (retargetTable3).
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "alignment.hpp"
#include "metrics.hpp"

namespace ringalign {

struct SummaryStats {
    double mean = 0, max = 0, min = 0, std = 0;  // std: sample standard deviation
};
SummaryStats summarize(const std::vector<double>& values);

struct TableRow {
    std::string label;        // die, or the reference for Table III
    double referenceNm = 0;
    PassbandMetrics metrics;  // after alignment
    bool success = false;
    long reads = 0;
};

struct StageStatistics {
    std::string stage;        // "coordinate-descent", "nelder-mead", or the fast method's stages
    SummaryStats centreNm, insertionLossDb, bw3dbNm;
};

struct PaperTablesOptions {
    AlignmentMethod method = AlignmentMethod::Paper;
    int repeatTrials = 50;    // Table II
    int spectrumPoints = 3001;
    // The dies' nearest-neighbour crosstalk instead of their own (setNearestNeighbourCrosstalk).
    std::optional<double> crosstalk;
    // Table III: each step after the first re-targets from the step before
    // (its codes and the calibration the method estimated, core/retarget.hpp)
    // where the method estimates one (fast); else every step from the initial state.
    bool retargetTable3 = true;
};

struct PaperTables {
    std::string method;
    std::optional<double> crosstalk;  // as the options set it
    std::vector<TableRow> table1;
    int table2Trials = 0, table2Successes = 0;
    std::vector<StageStatistics> table2;
    std::vector<TableRow> table3;
    SummaryStats table3InsertionLossDb, table3FsrNm, table3Bw1dbNm, table3Bw3dbNm;

    nlohmann::json toJson() const;
    std::string toText() const;  // laid out like the paper's tables
};

PaperTables computePaperTables(const PaperTablesOptions& options);

}  // namespace ringalign
