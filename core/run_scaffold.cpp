#include "run_scaffold.hpp"

namespace ringalign {

RunScaffold::RunScaffold(Objective& objective, AlignmentResult& result)
    : objective_(objective),
      result_(result),
      outerObserver_(objective.readObserver()),
      start_(std::chrono::steady_clock::now()),
      readsAtStart_(objective.readCount()) {
    objective_.setReadObserver([this](const std::string& stage, const std::vector<double>& applied, const Reading& r) {
        if (bestCodes_.empty() || r.drop > bestReading_.drop) {
            bestReading_ = r;
            bestCodes_ = applied;
        }
        if (hook_) hook_(applied, r);
        if (outerObserver_) outerObserver_(stage, applied, r);
    });
}

RunScaffold::~RunScaffold() { objective_.setReadObserver(outerObserver_); }

void RunScaffold::beginStage(const std::string& name) {
    stage_ = name;
    objective_.beginStage(name);
}

void RunScaffold::endStage(const std::vector<double>& codes, const Reading& reading) {
    result_.stages.push_back({stage_, reads(), codes, reading});
}

long RunScaffold::reads() const { return objective_.readCount() - readsAtStart_; }

void RunScaffold::run(const std::function<void()>& body) {
    try {
        body();
    } catch (const AlignmentAborted&) {
        result_.aborted = true;
        if (haveBest()) objective_.setCodes(bestCodes_);
        result_.codes = objective_.codes();
        result_.finalReading = bestReading_;
    }
    result_.reads = reads();
    result_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

}  // namespace ringalign
