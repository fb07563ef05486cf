#pragma once
// What every alignment method's run needs besides its own moves: the best
// reading seen, the stage log, the abort path and the timing. `paper` and
// `fast` both run inside one RunScaffold.
#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "alignment.hpp"

namespace ringalign {

class RunScaffold {
public:
    // Watches every reading of `objective` (also those inside an on-board
    // sweep that an abort cuts short) until destroyed; the objective's own
    // observer still sees them all.
    RunScaffold(Objective& objective, AlignmentResult& result);
    ~RunScaffold();
    RunScaffold(const RunScaffold&) = delete;
    RunScaffold& operator=(const RunScaffold&) = delete;

    // Also called after every reading, with the settings applied.
    using ReadHook = std::function<void(const std::vector<double>& applied, const Reading& reading)>;
    void setReadHook(ReadHook hook) { hook_ = std::move(hook); }

    void beginStage(const std::string& name);
    // Logs the stage begun last with the reads so far and where it ended.
    void endStage(const std::vector<double>& codes, const Reading& reading);
    const std::string& stage() const { return stage_; }

    bool haveBest() const { return !bestCodes_.empty(); }
    const std::vector<double>& bestCodes() const { return bestCodes_; }
    const Reading& bestReading() const { return bestReading_; }
    // Reads since the run began.
    long reads() const;

    // Runs `body` (which sets result.codes and result.finalReading). On abort:
    // the best settings seen are applied without another reading and the
    // result says so. Either way the reads and seconds are filled in.
    void run(const std::function<void()>& body);

private:
    Objective& objective_;
    AlignmentResult& result_;
    Objective::ReadObserver outerObserver_;
    ReadHook hook_;
    std::chrono::steady_clock::time_point start_;
    long readsAtStart_;
    std::string stage_;
    std::vector<double> bestCodes_;
    Reading bestReading_;
};

}  // namespace ringalign
