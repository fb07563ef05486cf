// Rings at an end of their range under the power law
// (docs/fast-method.md#edges): recentring onto the alias one period away,
// and after the polish the escape onto the alias branch.
#include "fast_run.hpp"

namespace ringalign::fast_detail {

bool FastRun::recentreEdges() {
    const std::vector<double> request = aliasesAcrossEdges(opt_.edges.recentreMarginRad);
    if (request == codes_) return false;
    codes_ = request;
    haveCurrent_ = false;
    return true;
}

// The settings with every ring within `marginRad` of an end of its range
// moved to its alias one period away, where that lands within the range
// and as far from its ends.
std::vector<double> FastRun::aliasesAcrossEdges(double marginRad) {
    std::vector<double> request = codes_;
    for (int ring = 0; ring < rings_; ++ring) {
        const double period = kTwoPi / slopeRad_[ring];
        const double margin = marginRad / slopeRad_[ring];
        const double top = drive(topSetting(ring));
        const double s = drive(codes_[ring]);
        if (s <= margin && s + period <= top - margin) request[ring] = settingForDrive(s + period);
        if (s >= top - margin && s - period >= margin) request[ring] = settingForDrive(s - period);
    }
    return request;
}

// After the polish: a ring left at an end of its range may have its optimum
// beyond that end, out of reach of every local step (a neighbour's crosstalk
// or a slope misjudged by a few per cent put it there). Its alias one period
// away is in range: try that branch, re-tune the others around it, and keep
// whichever branch reads the stronger drop.
void FastRun::escapeEdges() {
    const std::vector<double> request = aliasesAcrossEdges(opt_.edges.escapeMarginRad);
    if (request == codes_) return;
    beginStage("edge-escape");
    codes_ = request;
    haveCurrent_ = false;
    branchLocked_ = true;
    dropCycles(3, false);
    if (opt_.joint.maxSteps > 0) jointStage();
    branchLocked_ = false;
    polishFrom(codes_, currentReading());
    polish();  // from the best of both branches
    endStage();
}

}  // namespace ringalign::fast_detail
