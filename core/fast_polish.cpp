// Stage 4 of `fast` on integer codes, the grid polish
// (docs/fast-method.md#polish): single-code steps from the best reading,
// each judged by a real reading; on hardware, at the end of the run, inner
// rings' steps with the end rings re-tuned.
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

// The last step of a hardware run with the design known: each inner ring
// stepped by one code with the end rings it pulls re-tuned to it (a drop fit
// each) before the step is judged. An end ring is loaded by its bus, so its
// line is the filter's widest, and on many designs a code of an inner ring
// moves the end rings' best settings by many codes: the grid's best point can
// lie where no single-code step leads, the inner rings a code or two off and
// the end rings far from resonance but at their best for them
// (docs/fast-method.md#polish). Keeps the best reading.
void FastRun::relaxedPolish() {
    std::vector<double> best = codes_;
    Reading bestReading = currentReading();
    for (int pass = 0; pass < opt_.polish.maxPasses; ++pass) {
        bool improved = false;
        for (int ring = 1; ring + 1 < rings_; ++ring) {
            std::vector<int> ends;
            for (int end : {0, rings_ - 1})
                if (endFollows(end, ring, best)) ends.push_back(end);
            if (ends.empty()) continue;  // the grid polish's own steps already cover it
            for (double step : {1.0, -1.0}) {
                // keep stepping the same way while it pays
                for (;;) {
                    std::vector<double> trial = best;
                    trial[ring] += step;
                    if (trial[ring] < 0 || trial[ring] > codeMax_) break;
                    std::vector<double> applied;
                    const Reading r = readAt(trial, &applied);
                    if (applied == best) break;
                    applyWithReading(applied, r);
                    for (int end : ends) dropStep(end, false);
                    const Reading relaxed = currentReading();
                    if (!(relaxed.drop > bestReading.drop)) break;
                    best = codes_;
                    bestReading = relaxed;
                    improved = true;
                }
            }
        }
        if (!improved) break;
    }
    applyWithReading(best, bestReading);
}

bool FastRun::endFollows(int end, int ring, const std::vector<double>& codes) const {
    if (designLogCurvature_.rows() != rings_) return false;  // no design: no pull known, and the steps cost reads
    const double own = designLogCurvature_(end, end);
    if (!(own < 0)) return true;  // the end ring has no maximum there to be pulled from
    const double pull = -designLogCurvature_(end, ring) / own;
    return std::fabs(pull) * codeStepRad(ring, codes[ring]) > codeStepRad(end, codes[end]);
}

double FastRun::codeStepRad(int ring, double code) const {
    const double c = std::min(code, codeMax_ - 1);
    return slopeRad_[ring] * (drive(c + 1) - drive(c));
}

// Every ring moved by the same phase, about one code of the ring whose code
// step is coarsest there, so each ring moves by at least one code.
std::vector<double> FastRun::commonStep(const std::vector<double>& codes, double sign) const {
    double phaseStep = 0;
    for (int i = 0; i < rings_; ++i) phaseStep = std::max(phaseStep, codeStepRad(i, codes[i]));
    std::vector<double> trial = codes;
    for (int i = 0; i < rings_; ++i)
        trial[i] = std::clamp(settingForDrive(drive(codes[i]) + sign * phaseStep / slopeRad_[i]), 0.0, codeMax_);
    return trial;
}

}  // namespace ringalign::fast_detail
