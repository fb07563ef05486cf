// Stage 1 of `fast`, the through-port pass (docs/fast-method.md#through-pass):
// each ring in turn from the input side to a through extremum, by an exact
// ratio-of-sinusoids fit (continuous settings) or by on-board sweeps of the
// through dip (integer codes).
#include <cmath>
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
        for (int ring = 0; ring < rings_; ++ring)
            if (!(slopeRad_[ring] > 0)) {
                slopeRad_[ring] = slope;
                slopeBasis_[ring] = V2piBasis::Borrowed;
            }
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
        if (sloped.ratio.ok) {
            setFittedSlope(ring, sloped.slopeRad);
        } else {
            slopeRad_[ring] = fallbackSlope();
            slopeBasis_[ring] = V2piBasis::Borrowed;
        }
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

// On-board sweeps step evenly in code, and drive grows as code^2: the sweep
// goes in segments, each with the code step that makes one drive spacing at
// its start, up to where that step would be 30 % larger than needed
// (a few round trips per sweep instead of one per reading). During each
// segment the ring before holds its compensated setting for the segment's middle.
FastRun::Samples FastRun::sweepDrive(int ring, double fromDrive, double toDrive, int count, int top, bool interpolate) {
    const std::vector<double> lineCentre = codes_;
    Samples samples;
    const double spacing = (toDrive - fromDrive) / std::max(1, count - 1);
    const int last = static_cast<int>(std::clamp(std::round(codeForDrive(toDrive)), 0.0, static_cast<double>(top)));
    auto stepAt = [&](int code) {
        return std::max(1, static_cast<int>(std::floor(codeForDrive(std::min(1.0, drive(code) + spacing)) - code)));
    };
    interpolate = interpolate && ring > 0 && integer_;
    int code = static_cast<int>(std::clamp(std::round(codeForDrive(fromDrive)), 0.0, static_cast<double>(top)));
    while (code <= last) {
        const int step = stepAt(code);
        // and no wider than a sixth of the range, so the ring before stays
        // within crosstalk times a twelfth of the range of its compensation
        const int spanEnd = static_cast<int>(std::floor(codeForDrive(std::min(1.0, drive(code) + 1.0 / 6))));
        const int reach = std::max(code + step, std::min(spanEnd, static_cast<int>(std::floor(1.3 * code))));
        const int end = code + std::max(0, (std::min(reach, last) - code) / step) * step;
        codes_ = lineCentre;
        if (ring > 0) codes_[ring - 1] = sweptNeighbourSetting_ = compensatedNeighbour(0.5 * (code + end));
        const Samples segment = interpolate ? interpolatedSegment(ring, code, end, step) : sweepLine(ring, code, end, step);
        for (size_t k = 0; k < segment.code.size(); ++k)
            if (!samples.has(segment.code[k])) samples.add(segment.code[k], segment.drive[k], segment.reading[k]);
        if (end >= last) break;
        code = end + stepAt(end);
    }
    codes_ = lineCentre;
    haveCurrent_ = false;
    return samples;
}

FastRun::CoarseDips FastRun::coarseDips(int ring, int top, bool interpolate) {
    CoarseDips d;
    d.coarse = sweepDrive(ring, 0.0, drive(top), coarseCount(ring, top), top, interpolate);
    const Samples& coarse = d.coarse;
    const int m = static_cast<int>(coarse.code.size());
    if (m < 3) return d;
    d.sign = throughFeatureSign(coarse.drive, thruOf(coarse));
    std::vector<double> thru = thruOf(coarse);
    for (double& t : thru) t *= d.sign;  // the feature as a dip from here on
    const double background = upperMedian(thru);
    for (int k = 0; k < m; ++k)
        if (d.backgroundSample < 0 || std::fabs(thru[k] - background) < std::fabs(thru[d.backgroundSample] - background))
            d.backgroundSample = k;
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
    d.referenceDepth = refDepth;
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

// The coarse sweep's readings: without a design, the option's count; with
// one, a spacing of coarseSpacingHalfWidths of the ring's through-feature
// half-width over the full-scale phase the pass expects of its heater (its
// own slope; else those of the rings swept before, measured or fitted to
// their coarse sweeps; else the specified range's middle).
int FastRun::coarseCount(int ring, int top) const {
    const FastOptions::ThroughPass& t = opt_.through;
    if (designPassWidthRad_.empty()) return t.coarseSamples;
    const double slope = slopeRad_[ring] > 0 ? slopeRad_[ring] : fallbackSlope(sweptSlopesRad_);
    const double wanted = std::ceil(slope * drive(top) / (t.coarseSpacingHalfWidths * designPassWidthRad_[ring])) + 1;
    // one code at the top of the range steps the drive by about 2 / top
    const double codeLimited = std::max(std::ceil(0.5 * top) + 1, static_cast<double>(t.minCoarseSamples));
    return static_cast<int>(std::clamp(wanted, static_cast<double>(t.minCoarseSamples), codeLimited));
}

// A coarse sweep that showed one feature only still has the ratio of
// sinusoids' shape over the range, whose period the fit finds (on the first
// ring within a few percent; later rings' sweeps carry the ring before's
// drift and often fail the residual test). It only sets later sweeps' density.
void FastRun::noteSweptSlope(int ring, const Samples& coarse, double featureDepth) {
    if (slopeRad_[ring] > 0) return;
    const double low = opt_.heater.minFullScalePhaseRad, high = opt_.heater.maxFullScalePhaseRad;
    const SlopedSinusoidRatio sloped = fitSinusoidRatioAndSlope(coarse.drive, thruOf(coarse), low, high);
    const double tolerance = 1e-3 * sloped.slopeRad;
    if (sloped.ratio.ok && sloped.ratio.rms < 0.1 * featureDepth && sloped.slopeRad > low + tolerance &&
        sloped.slopeRad < high - tolerance)
        sweptSlopesRad_.push_back(sloped.slopeRad);
}

void FastRun::throughDipStep(int ring) {
    const int top = static_cast<int>(topSetting(ring));
    if (ring > 0) {
        // measured with the ring before's own step's compensation still in place
        const double tuned = measureBeforeCrosstalk(ring);
        passStart_ = {drive(codes_[ring]), std::isnan(tuned) ? drive(codes_[ring - 1]) : tuned,
                      drive(topSetting(ring - 1))};
    }
    interpolating_ = false;
    CoarseDips dips = coarseDips(ring, top, false);
    // A code's step of the ring before (the compensation's) can move the
    // through as much as the feature found: a staircase of such steps makes
    // false minima as deep as one step, so a feature less than twice as deep
    // is swept again with the ring before interpolated between codes.
    if (ring > 0 && integer_ && opt_.through.interpolateNeighbour && dips.reference >= 0 && dips.backgroundSample >= 0 &&
        dips.referenceDepth < 2.0 * neighbourCodeStep(ring, dips.coarse.code[dips.backgroundSample])) {
        interpolating_ = true;
        dips = coarseDips(ring, top, true);
    }
    // ring 1 only: a later ring's sweep has tuned rings before it, whose own
    // features are legitimate second dips (ThroughPass::splitDepthFraction)
    if (dips.split && ring == 0 && rings_ > 1) {
        const double before = codes_[1];
        const double s = drive(before), d = opt_.through.splitDetuneDrive, top1 = drive(topSetting(1));
        setRingAndApply(1, settingForDrive(s + d <= top1 ? s + d : std::max(0.0, s - d)));
        CoarseDips detuned = coarseDips(ring, top, false);
        if (!detuned.split)
            dips = std::move(detuned);
        else
            setRingAndApply(1, before);
    }
    if (dips.reference < 0) return;
    const Samples& coarse = dips.coarse;
    const std::vector<double>& dipDrive = dips.dipDrive;
    const int reference = dips.reference;
    noteSweptSlope(ring, coarse, dips.referenceDepth);
    if (dipDrive.size() >= 2) {
        // neighbouring dips one period apart
        double spacing = std::numeric_limits<double>::infinity();
        for (size_t k = 1; k < dipDrive.size(); ++k) spacing = std::min(spacing, dipDrive[k] - dipDrive[k - 1]);
        const double slope = kTwoPi / spacing;
        if (slope >= opt_.heater.minFullScalePhaseRad && slope <= opt_.heater.maxFullScalePhaseRad) {
            slopeRad_[ring] = slope;  // two of its resonances a period apart
            slopeBasis_[ring] = V2piBasis::Measured;
        }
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
    throughSign_[ring] = dips.sign;
    const Samples fine = fineFeature(ring, drive(chosen), top);
    const double setting = fine.code.empty() ? chosen : fineSetting_;
    if (interpolating_) {
        // the ring before to its compensation at the setting chosen; the
        // fine sweep's readings there were interpolated, not read
        codes_[ring - 1] = compensatedNeighbour(setting);
        moveRing(ring, setting, Samples{});
        return;
    }
    // the ring before stays where the fine sweep (one segment) held it, so its readings stand
    if (ring > 0) codes_[ring - 1] = sweptNeighbourSetting_;
    moveRing(ring, setting, fine);
}

// The fine sweep: one coarse spacing either side of centreDrive, evenly in
// drive; fineSetting_ is the feature's vertex.
FastRun::Samples FastRun::fineFeature(int ring, double centreDrive, int top) {
    const double spacing = drive(top) / std::max(1, opt_.through.coarseSamples - 1);
    const Samples fine = sweepDrive(ring, std::max(0.0, centreDrive - spacing),
                                    std::min(drive(top), centreDrive + spacing), opt_.through.fineSamples, top,
                                    interpolating_);
    std::vector<double> feature = thruOf(fine);
    for (double& t : feature) t *= throughSign_[ring];
    const int n = static_cast<int>(fine.code.size());
    if (n == 0) return fine;
    const int low = static_cast<int>(std::min_element(feature.begin(), feature.end()) - feature.begin());
    double setting = fine.code[low];
    if (low > 0 && low < n - 1)
        setting = std::round(codeForDrive(parabolaVertex(fine.drive[low - 1], fine.drive[low], fine.drive[low + 1],
                                                         feature[low - 1], feature[low], feature[low + 1])));
    fineSetting_ = std::clamp(setting, 0.0, static_cast<double>(top));
    lastFine_ = fine;
    lastFineRing_ = ring;
    return fine;
}

double throughFeatureSign(const std::vector<double>& drive, const std::vector<double>& thru) {
    const int m = static_cast<int>(thru.size());
    if (m < 3) return 1.0;
    const auto [low, high] = std::minmax_element(thru.begin(), thru.end());
    const double mid = 0.5 * (*low + *high);
    double below = 0, total = 0;
    for (int k = 0; k < m; ++k) {  // each reading stands for half the way to its neighbours
        const double w = 0.5 * (drive[std::min(k + 1, m - 1)] - drive[std::max(k - 1, 0)]);
        total += w;
        if (thru[k] < mid) below += w;
    }
    if (!(total > 0)) return 1.0;
    // a sinusoid spends half its period either side: only a clear difference
    // (more than the sampling's own resolution) says bump
    return below / total > 0.5 + 2.0 / m ? -1.0 : 1.0;
}

double parabolaVertex(double x0, double x1, double x2, double y0, double y1, double y2) {
    const double d1 = (y1 - y0) / (x1 - x0), d2 = (y2 - y1) / (x2 - x1);
    const double curvature = (d2 - d1) / (x2 - x0);
    if (!(curvature > 0)) return x1;
    return std::clamp(0.5 * (x0 + x1) - d1 / (2 * curvature), std::min(x0, x2), std::max(x0, x2));
}

}  // namespace ringalign::fast_detail
