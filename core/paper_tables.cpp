#include "paper_tables.hpp"

#include <cmath>
#include <cstdio>
#include <map>
#include <memory>
#include <set>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "error.hpp"

namespace ringalign {

using nlohmann::json;

SummaryStats summarize(const std::vector<double>& values) {
    SummaryStats s;
    if (values.empty()) return s;
    s.min = s.max = values[0];
    double sum = 0;
    for (double v : values) {
        sum += v;
        s.min = std::min(s.min, v);
        s.max = std::max(s.max, v);
    }
    s.mean = sum / values.size();
    double squares = 0;
    for (double v : values) squares += (v - s.mean) * (v - s.mean);
    s.std = values.size() > 1 ? std::sqrt(squares / (values.size() - 1)) : 0.0;
    return s;
}

namespace {

AlignmentRun alignDie(const std::string& die, double referenceNm, std::uint64_t noiseSeed,
                      const PaperTablesOptions& o, ChipStation*& stationOut, std::unique_ptr<ChipStation>& owner) {
    ChipSpec chip = demoDie(die);
    if (o.crosstalk) setNearestNeighbourCrosstalk(chip, *o.crosstalk);
    owner = std::make_unique<ChipStation>(std::move(chip), referenceNm, noiseSeed);
    stationOut = owner.get();
    AlignmentRunOptions run;
    run.targetNm = referenceNm;
    run.alignment.method = o.method;
    run.spectrumPoints = o.spectrumPoints;
    return runAlignment(*owner, run);
}

TableRow rowFor(const std::string& label, double referenceNm, const AlignmentRun& run) {
    return {label, referenceNm, run.metricsAfter, run.success, run.result.reads};
}

json statsJson(const SummaryStats& s) { return {{"mean", s.mean}, {"max", s.max}, {"min", s.min}, {"std", s.std}}; }

json rowJson(const TableRow& r) {
    json j = metricsJson(r.metrics);
    j["label"] = r.label;
    j["reference_nm"] = r.referenceNm;
    j["success"] = r.success;
    j["reads"] = r.reads;
    return j;
}

}  // namespace

PaperTables computePaperTables(const PaperTablesOptions& o) {
    if (o.repeatTrials < 1) throw InputError("tables: need at least one repeated alignment");
    PaperTables t;
    t.method = methodName(o.method);
    t.crosstalk = o.crosstalk;
    std::unique_ptr<ChipStation> owner;
    ChipStation* station = nullptr;

    // Table I
    const std::pair<const char*, double> dies[] = {{"A", 1547.6}, {"B", 1548.8}, {"C", 1550.6}, {"D", 1552.0}};
    for (const auto& [die, reference] : dies)
        t.table1.push_back(rowFor(std::string("Chip ") + die, reference, alignDie(die, reference, 1, o, station, owner)));

    // Table II: each trial starts from die C's initial state; noise differs.
    const double referenceC = 1550.6;
    std::vector<std::string> stageOrder;
    std::map<std::string, std::vector<double>> centre, loss, band;
    std::vector<std::vector<double>> finalCodes;
    std::set<std::string> lastStages;
    t.table2Trials = o.repeatTrials;
    auto record = [&](const std::string& stage, const std::vector<double>& codes) {
        if (!centre.count(stage)) stageOrder.push_back(stage);
        const Spectrum s =
            station->simulatedChip()->spectrum(referenceC - 3.0, referenceC + 3.0, o.spectrumPoints, codes);
        const PassbandMetrics m = measurePassband(s, referenceC);
        centre[stage].push_back(m.centerNm);
        loss[stage].push_back(m.insertionLossDb);
        band[stage].push_back(m.bw3dbNm);
    };
    for (int trial = 0; trial < o.repeatTrials; ++trial) {
        const AlignmentRun run = alignDie("C", referenceC, 1000 + trial, o, station, owner);
        t.table2Successes += run.success;
        for (const StageSummary& stage : run.result.stages) record(stage.stage, stage.codesAtEnd);
        finalCodes.push_back(run.result.codes);
        lastStages.insert(run.result.stages.empty() ? std::string() : run.result.stages.back().stage);
    }
    // When runs went through different stages (a `fast` retry), the last
    // stage's row is not every run's result: add a row that is.
    if (lastStages.size() > 1)
        for (const std::vector<double>& codes : finalCodes) record("final", codes);
    for (const std::string& stage : stageOrder)
        t.table2.push_back({stage, summarize(centre[stage]), summarize(loss[stage]), summarize(band[stage])});

    // Table III: die B from its initial state at each reference.
    std::vector<double> il, fsr, bw1, bw3;
    AlignmentRun previous;
    double previousNm = 0;
    for (int k = 0; k < 8; ++k) {
        const double reference = std::round((1547.2 + 0.3 * k) * 100.0) / 100.0;
        char label[32];
        std::snprintf(label, sizeof label, "%.2f", reference);
        AlignmentRun run;
        if (o.retargetTable3 && k > 0 && !previous.calibration.empty() && previous.success) {
            AlignmentRunOptions step;
            step.targetNm = reference;
            step.spectrumPoints = o.spectrumPoints;
            RetargetOptions r;
            r.startCodes = previous.result.codes;
            r.calibration = previous.calibration;
            r.fromTargetNm = previousNm;
            r.design = loadDesign("paper5");  // the demo wafer's design
            step.retarget = r;
            station->setWavelengthNm(reference);
            run = runAlignment(*station, step);
        } else {
            run = alignDie("B", reference, 1, o, station, owner);
        }
        const TableRow row = rowFor(label, reference, run);
        previous = run;
        previousNm = reference;
        t.table3.push_back(row);
        il.push_back(row.metrics.insertionLossDb);
        fsr.push_back(row.metrics.fsrNm);
        bw1.push_back(row.metrics.bw1dbNm);
        bw3.push_back(row.metrics.bw3dbNm);
    }
    t.table3InsertionLossDb = summarize(il);
    t.table3FsrNm = summarize(fsr);
    t.table3Bw1dbNm = summarize(bw1);
    t.table3Bw3dbNm = summarize(bw3);
    return t;
}

json PaperTables::toJson() const {
    json j;
    j["method"] = method;
    if (crosstalk) j["crosstalk"] = *crosstalk;
    j["table1"] = json::array();
    for (const TableRow& r : table1) j["table1"].push_back(rowJson(r));
    j["table2"] = {{"trials", table2Trials}, {"successes", table2Successes}, {"stages", json::array()}};
    for (const StageStatistics& s : table2)
        j["table2"]["stages"].push_back({{"stage", s.stage},
                                         {"center_nm", statsJson(s.centreNm)},
                                         {"insertion_loss_db", statsJson(s.insertionLossDb)},
                                         {"bw_3db_nm", statsJson(s.bw3dbNm)}});
    j["table3"] = {{"rows", json::array()},
                   {"insertion_loss_db", statsJson(table3InsertionLossDb)},
                   {"fsr_nm", statsJson(table3FsrNm)},
                   {"bw_1db_nm", statsJson(table3Bw1dbNm)},
                   {"bw_3db_nm", statsJson(table3Bw3dbNm)}};
    for (const TableRow& r : table3) j["table3"]["rows"].push_back(rowJson(r));
    return j;
}

std::string PaperTables::toText() const {
    std::string out;
    char line[256];
    auto add = [&](const char* format, auto... values) {
        std::snprintf(line, sizeof line, format, values...);
        out += line;
    };
    add("Method: %s. Simulated demo wafer (dies A-D)", method.c_str());
    if (crosstalk) add(", nearest-neighbour crosstalk %.3g", *crosstalk);
    add(".\n\n");
    add("TABLE I  Final filter properties for devices on different dies\n");
    add("%-8s %10s %10s %10s %8s %8s %8s %8s\n", "", "Ref (nm)", "Centre", "IL (dB)", "FSR", "1 dB bw", "3 dB bw",
        "aligned");
    for (const TableRow& r : table1)
        add("%-8s %10.2f %10.2f %10.2f %8.2f %8.2f %8.2f %8s\n", r.label.c_str(), r.referenceNm, r.metrics.centerNm,
            r.metrics.insertionLossDb, r.metrics.fsrNm, r.metrics.bw1dbNm, r.metrics.bw3dbNm, r.success ? "yes" : "no");
    add("\nTABLE II  Variation over %d alignments of chip C at 1550.60 nm (%d aligned)\n", table2Trials,
        table2Successes);
    add("%-28s %10s %10s %10s %10s\n", "", "Mean", "Max", "Min", "Std. Dev.");
    for (const StageStatistics& s : table2) {
        add("After %s\n", s.stage.c_str());
        add("  %-26s %10.2f %10.2f %10.2f %10.3f\n", "Centre wavelength (nm)", s.centreNm.mean, s.centreNm.max,
            s.centreNm.min, s.centreNm.std);
        add("  %-26s %10.2f %10.2f %10.2f %10.2f\n", "Insertion loss (dB)", s.insertionLossDb.mean,
            s.insertionLossDb.max, s.insertionLossDb.min, s.insertionLossDb.std);
        add("  %-26s %10.3f %10.3f %10.3f %10.3f\n", "3 dB bandwidth (nm)", s.bw3dbNm.mean, s.bw3dbNm.max,
            s.bw3dbNm.min, s.bw3dbNm.std);
    }
    add("\nTABLE III  Filter properties as the reference wavelength is tuned (chip B)\n");
    add("%-10s %10s %10s %8s %8s %8s %8s %8s\n", "Ref (nm)", "Centre", "IL (dB)", "FSR", "1 dB bw", "3 dB bw", "aligned",
        "reads");
    for (const TableRow& r : table3)
        add("%-10s %10.2f %10.2f %8.2f %8.2f %8.2f %8s %8ld\n", r.label.c_str(), r.metrics.centerNm,
            r.metrics.insertionLossDb, r.metrics.fsrNm, r.metrics.bw1dbNm, r.metrics.bw3dbNm, r.success ? "yes" : "no",
            r.reads);
    const SummaryStats* cols[] = {&table3InsertionLossDb, &table3FsrNm, &table3Bw1dbNm, &table3Bw3dbNm};
    const char* names[] = {"Mean", "Min", "Max", "Std. Dev"};
    for (int k = 0; k < 4; ++k) {
        double v[4];
        for (int c = 0; c < 4; ++c)
            v[c] = k == 0 ? cols[c]->mean : k == 1 ? cols[c]->min : k == 2 ? cols[c]->max : cols[c]->std;
        add("%-10s %10s %10.2f %8.2f %8.2f %8.2f\n", names[k], "N/A", v[0], v[1], v[2], v[3]);
    }
    return out;
}

}  // namespace ringalign
