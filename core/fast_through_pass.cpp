// Stage 1 of `fast`, the through-port pass (docs/fast-method.md#through-pass):
// each ring in turn from the input side to a through extremum, by an exact
// ratio-of-sinusoids fit (continuous settings) or by on-board sweeps of the
// through dip (integer codes).
#include <limits>

#include "align_fast_detail.hpp"
#include "fast_run.hpp"

namespace ringalign::fast_detail {

void FastRun::throughPass() {
    beginStage("through-pass");
    for (int ring = 0; ring < rings_; ++ring) {
        if (integer_)
            throughDipStep(ring);
        else
            throughStep(ring);
    }
    if (integer_) {  // rings whose dip showed no alias borrow the others' slope
        const double slope = fallbackSlope();
        for (double& k : slopeRad_)
            if (!(k > 0)) k = slope;
    }
    // The pass ends where the through minima are. When a later ring's
    // minimum was not its resonance, the drop there is buried although
    // a setting read on the way gave a far stronger one: start there.
    if (integer_ && attemptBestReading_.drop > opt_.through.restartFromBestDropRatio * currentReading().drop) {
        applyWithReading(attemptBestCodes_, attemptBestReading_);
    }
    endStage();
}

// Stage 1 for one ring: through minimum for rings 1, 3, 5, ..., maximum for 2, 4, ...
void FastRun::throughStep(int ring) {
    const bool wantMaximum = opt_.through.target == FastOptions::ThroughTarget::Alternating && ring % 2 == 1;
    Samples samples;
    const Reading& here = currentReading(true);
    samples.add(codes_[ring], drive(codes_[ring]), here);
    SinusoidRatio fit;
    if (slopeRad_[ring] > 0) {
        const int m = std::max(5, opt_.through.samplesKnownSlope);
        std::vector<double> settings;
        for (int k = 1; k < m; ++k) settings.push_back(codeForDrive(driveAtOffset(ring, kTwoPi * k / m)));
        sampleRing(ring, settings, samples);
        std::vector<double> theta;
        for (double s : samples.drive) theta.push_back(slopeRad_[ring] * s);
        fit = fitSinusoidRatio(theta, thruOf(samples));
    } else {
        const int m = std::max(6, opt_.through.samplesUnknownSlope);
        std::vector<double> settings;
        for (int k = 0; k < m; ++k) settings.push_back(codeForDrive(static_cast<double>(k) / (m - 1)));
        sampleRing(ring, settings, samples);
        const SlopedSinusoidRatio sloped = fitSinusoidRatioAndSlope(
            samples.drive, thruOf(samples), opt_.heater.minFullScalePhaseRad, opt_.heater.maxFullScalePhaseRad);
        fit = sloped.ratio;
        slopeRad_[ring] = sloped.ratio.ok ? sloped.slopeRad : fallbackSlope();
    }
    double setting;
    if (fit.ok) {
        const double phase = fit.extremePhaseRad(wantMaximum);
        setting = chooseSetting(ring, phase, homeSetting_,
                                [&](double theta) { return wantMaximum ? fit.at(theta) : -fit.at(theta); });
    } else {
        setting = bestSampled(samples, [&](const Reading& r) { return wantMaximum ? r.thru : -r.thru; });
    }
    moveRing(ring, setting, samples);
}

FastRun::CoarseDips FastRun::coarseDips(int ring, int top, int coarseStep) {
    CoarseDips d;
    const std::vector<double> lineCentre = codes_;
    d.coarse = sweepLine(ring, 0, top, coarseStep);
    codes_ = lineCentre;
    const Samples& coarse = d.coarse;
    const int m = static_cast<int>(coarse.code.size());
    if (m < 3) return d;
    const std::vector<double> thru = thruOf(coarse);
    const double background = upperMedian(thru);
    const int deepest = static_cast<int>(std::min_element(thru.begin(), thru.end()) - thru.begin());
    const double depth = background - thru[deepest];
    if (!(depth > 0)) return d;
    std::vector<int> minima, deepMinima;  // local minima; those of some depth (dips, aliases, splits)
    for (int k = 0; k < m; ++k) {
        const bool lower = (k == 0 || thru[k] < thru[k - 1]) && (k == m - 1 || thru[k] <= thru[k + 1]);
        if (!lower) continue;
        minima.push_back(k);
        if (background - thru[k] >= opt_.through.splitDepthFraction * depth) deepMinima.push_back(k);
    }
    // The drop near each minimum (the coarse step can straddle its peak).
    const std::vector<double> drop = dropOf(coarse);
    auto dropNear = [&](int k) {
        double v = drop[k];
        if (k > 0) v = std::max(v, drop[k - 1]);
        if (k < m - 1) v = std::max(v, drop[k + 1]);
        return v;
    };
    const double dropBackground = std::max(upperMedian(drop), 0.0);
    // Which minimum is the ring's resonance: the deepest, unless the drop,
    // once it stands out of its background, clearly peaks at another (with
    // the earlier rings tuned, ring i at resonance and ring i a half period
    // off both make through minima; only the first passes light on).
    int strongest = deepest;
    for (int k : minima)
        if (dropNear(k) > dropNear(strongest)) strongest = k;
    const double ratio = opt_.through.dropInformsRatio;
    const bool dropInforms = dropNear(strongest) > ratio * dropBackground;
    const int reference = dropInforms && dropNear(strongest) > ratio * dropNear(deepest) ? strongest : deepest;
    d.reference = reference;
    const double refDepth = background - thru[reference];
    // Aliases of the reference: one period away, the same resonance. By the
    // drop where it shows (a heater's crosstalk makes the through depths of
    // aliases differ), else by depth.
    for (int k : dropInforms ? minima : deepMinima) {
        const bool alias = dropInforms ? dropNear(k) * ratio > dropNear(reference) && dropNear(k) > ratio * dropBackground
                                       : std::fabs(background - thru[k] - refDepth) <=
                                             (1.0 - opt_.through.aliasDepthFraction) * depth;
        if (!alias) {
            if (!dropInforms) d.split = true;
            continue;
        }
        double s = coarse.drive[k];
        if (k > 0 && k < m - 1) s = parabolaVertex(coarse.drive[k - 1], coarse.drive[k], coarse.drive[k + 1], thru[k - 1], thru[k], thru[k + 1]);
        d.dipDrive.push_back(s);
    }
    return d;
}

void FastRun::throughDipStep(int ring) {
    const int coarseStep = std::max(1, opt_.through.coarseStepCodes);
    const int fineStep = std::max(1, opt_.through.fineStepCodes);
    const int top = static_cast<int>(topSetting(ring));
    CoarseDips dips = coarseDips(ring, top, coarseStep);
    // ring 1 only: a later ring's sweep has tuned rings before it, whose own
    // features are legitimate second dips (ThroughPass::splitDepthFraction)
    if (dips.split && ring == 0 && rings_ > 1) {
        const double before = codes_[1];
        const double s = drive(before), d = opt_.through.splitDetuneDrive, top1 = drive(topSetting(1));
        setRingAndApply(1, settingForDrive(s + d <= top1 ? s + d : std::max(0.0, s - d)));
        CoarseDips detuned = coarseDips(ring, top, coarseStep);
        if (!detuned.split)
            dips = std::move(detuned);
        else
            setRingAndApply(1, before);
    }
    if (dips.reference < 0) return;
    const Samples& coarse = dips.coarse;
    const std::vector<double>& dipDrive = dips.dipDrive;
    const int reference = dips.reference;
    const std::vector<double> lineCentre = codes_;
    if (dipDrive.size() >= 2) {
        // neighbouring dips one period apart
        double spacing = std::numeric_limits<double>::infinity();
        for (size_t k = 1; k < dipDrive.size(); ++k) spacing = std::min(spacing, dipDrive[k] - dipDrive[k - 1]);
        const double slope = kTwoPi / spacing;
        if (slope >= opt_.heater.minFullScalePhaseRad && slope <= opt_.heater.maxFullScalePhaseRad) slopeRad_[ring] = slope;
    }
    // the dip nearest home
    double chosen = coarse.code[reference];
    double bestDistance = std::numeric_limits<double>::infinity();
    for (double s : dipDrive) {
        const double c = codeForDrive(s);
        if (std::fabs(c - homeSetting_) < bestDistance) {
            bestDistance = std::fabs(c - homeSetting_);
            chosen = std::round(c);
        }
    }
    const int first = std::max(0, static_cast<int>(chosen) - coarseStep);
    const int last = std::min(top, static_cast<int>(chosen) + coarseStep);
    const Samples fine = sweepLine(ring, first, last, fineStep);
    codes_ = lineCentre;
    const std::vector<double> fineThru = thruOf(fine);
    const int n = static_cast<int>(fine.code.size());
    const int low = static_cast<int>(std::min_element(fineThru.begin(), fineThru.end()) - fineThru.begin());
    double setting = fine.code[low];
    if (low > 0 && low < n - 1)
        setting = std::round(parabolaVertex(fine.code[low - 1], fine.code[low], fine.code[low + 1], fineThru[low - 1], fineThru[low], fineThru[low + 1]));
    setting = std::clamp(setting, 0.0, static_cast<double>(top));
    moveRing(ring, setting, fine);
}

double parabolaVertex(double x0, double x1, double x2, double y0, double y1, double y2) {
    const double d1 = (y1 - y0) / (x1 - x0), d2 = (y2 - y1) / (x2 - x1);
    const double curvature = (d2 - d1) / (x2 - x0);
    if (!(curvature > 0)) return x1;
    return std::clamp(0.5 * (x0 + x1) - d1 / (2 * curvature), std::min(x0, x2), std::max(x0, x2));
}

}  // namespace ringalign::fast_detail
