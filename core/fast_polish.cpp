// Stage 4 of `fast` on integer codes, the grid polish
// (docs/fast-method.md#polish): single-code steps from the best reading,
// each judged by a real reading.
#include "fast_run.hpp"

namespace ringalign::fast_detail {

void FastRun::polishFrom(std::vector<double> best, Reading bestReading) {
    // Directions: each ring alone, then all rings together by the same
    // phase. A passband a little off the target sits on a ridge: every ring
    // alone reads worse, the common shift better.
    const bool common = power_ && rings_ > 1;
    for (int pass = 0; pass < opt_.polish.maxPasses; ++pass) {
        bool improved = false;
        for (int direction = 0; direction < rings_ + (common ? 1 : 0); ++direction) {
            for (double step : {1.0, -1.0}) {
                // keep stepping the same way while it pays
                for (;;) {
                    std::vector<double> trial = best;
                    if (direction < rings_) {
                        trial[direction] += step;
                        if (trial[direction] < 0 || trial[direction] > codeMax_) break;
                    } else {
                        trial = commonStep(best, step);
                    }
                    std::vector<double> applied;
                    const Reading r = readAt(trial, &applied);
                    if (applied == best || !(r.drop > bestReading.drop)) break;
                    best = applied;
                    bestReading = r;
                    improved = true;
                }
            }
        }
        if (!improved) break;
    }
    applyWithReading(best, bestReading);
}

// Every ring moved by the same phase, about one code of the ring whose code
// step is coarsest there, so each ring moves by at least one code.
std::vector<double> FastRun::commonStep(const std::vector<double>& codes, double sign) const {
    double phaseStep = 0;
    for (int i = 0; i < rings_; ++i) {
        const double c = std::min(codes[i], codeMax_ - 1);
        phaseStep = std::max(phaseStep, slopeRad_[i] * (drive(c + 1) - drive(c)));
    }
    std::vector<double> trial = codes;
    for (int i = 0; i < rings_; ++i)
        trial[i] = std::clamp(settingForDrive(drive(codes[i]) + sign * phaseStep / slopeRad_[i]), 0.0, codeMax_);
    return trial;
}

}  // namespace ringalign::fast_detail
