// Stage 2 of `fast`, the drop cycles (docs/fast-method.md#drop-cycles): per
// ring, readings at the current setting and either side, a noise-weighted fit
// of 1/drop = A + B cos + C sin, and the ring to the fitted peak unless a
// reading along the line was higher.
#include <limits>

#include "align_fast_detail.hpp"
#include "fast_run.hpp"

namespace ringalign::fast_detail {

// Stage 2 for one ring; returns how far it moved (codes or phase).
double FastRun::dropStep(int ring, bool wide) {
    Samples samples;
    const Reading& here = currentReading();
    samples.add(codes_[ring], drive(codes_[ring]), here);
    std::vector<double> settings;
    const bool measureSlope = wide && power_;
    // the neighbours held on resonance along the line (DropCycles::compensateWideLine)
    if (measureSlope && opt_.cycles.compensateWideLine) beginCompensatedLine(ring);
    struct LineEnds {
        CompensatedLine& line;
        ~LineEnds() { line.ring = -1; }
    } lineEnds{line_};
    if (measureSlope) {
        // the whole range, evenly in power: the fit also measures the slope
        const int m = std::max(4, opt_.cycles.firstCycleSamples);
        for (int k = 0; k < m; ++k) settings.push_back(codeForDrive(static_cast<double>(k) / (m - 1)));
    } else if (wide) {
        const int m = std::max(3, opt_.cycles.firstCycleSamplesKnownSlope);
        for (int k = 1; k < m; ++k) settings.push_back(codeForDrive(driveAtOffset(ring, kTwoPi * k / m)));
    } else {
        double offset = power_ ? opt_.cycles.probeOffsetUnknownSlopeRad : opt_.cycles.probeOffsetKnownSlopeRad;
        // noisy readings: probes near half drop either side, where a narrow
        // ring's line still stands out of the noise (its last fit's width)
        if (power_ && halfWidthRad_[ring] > 0) offset = std::min(offset, halfWidthRad_[ring]);
        for (double sign : {-1.0, 1.0}) {
            double c = codeForDrive(driveAtOffset(ring, sign * offset));
            // on the integer grid a probe must be at least one code away
            if (integer_ && std::round(c) == codes_[ring]) c = codes_[ring] + sign;
            if (c >= 0 && c <= codeMax_) settings.push_back(c);
        }
    }
    sampleRing(ring, settings, samples);
    std::vector<double> theta, drop;
    for (size_t k = 0; k < samples.code.size(); ++k) {
        theta.push_back(slopeRad_[ring] * samples.drive[k]);
        drop.push_back(samples.reading[k].drop);
    }
    InverseSinusoid fit;
    if (measureSlope) {
        const SlopedInverseSinusoid sloped = fitInverseSinusoidAndSlope(
            samples.drive, drop, opt_.heater.minFullScalePhaseRad, opt_.heater.maxFullScalePhaseRad);
        if (sloped.fit.ok) setFittedSlope(ring, sloped.slopeRad);
        fit = sloped.fit;
    } else {
        fit = fitInverseSinusoid(theta, drop);
    }
    double setting;
    if (fit.ok) halfWidthRad_[ring] = fit.halfWidthRad();
    if (fit.ok) {
        setting = chooseSetting(ring, fit.bestPhaseRad(), codes_[ring], [&](double t) { return fit.dropAt(t); });
    } else {
        setting = bestSampled(samples, [](const Reading& r) { return r.drop; });
    }
    double moved = moveRing(ring, setting, samples);
    // Readings overrule a fit: if the fitted peak reads lower than the best
    // reading along the line, take that reading's setting (the read here is
    // the next line's centre, so this costs nothing).
    if (!haveCurrent_ && (integer_ || !opt_.cycles.predictSettledDrop)) {
        const double bestSetting = bestSampled(samples, [](const Reading& r) { return r.drop; });
        double bestDrop = -std::numeric_limits<double>::infinity();
        for (size_t k = 0; k < samples.code.size(); ++k)
            if (samples.code[k] == bestSetting) bestDrop = samples.reading[k].drop;
        if (currentReading().drop < bestDrop) {
            codes_[ring] = samples.code[0];  // the line's centre, for the move's size
            moved = moveRing(ring, bestSetting, samples);
        }
    }
    // Continuous settings: the fit, exact there, predicts the reading at the
    // new setting, and the next ring's line needs only that value.
    if (!haveCurrent_ && fit.ok && !integer_ && opt_.cycles.predictSettledDrop) {
        obj_.setCodes(codes_);
        codes_ = obj_.codes();
        current_ = {fit.dropAt(slopeRad_[ring] * drive(codes_[ring])), std::numeric_limits<double>::quiet_NaN()};
        haveCurrent_ = true;
        currentPredicted_ = true;
    }
    return moved;
}

// Up to `cycles` cycles of dropStep over the rings (the first wide if asked),
// stopping early once no ring moves by more than the convergence limit.
void FastRun::dropCycles(int cycles, bool firstWide) {
    const double limit = integer_ ? opt_.cycles.convergedCodes : opt_.cycles.convergedPhaseRad;
    for (int cycle = 0; cycle < cycles; ++cycle) {
        double largestMove = 0;  // in codes (integer) or phase (continuous)
        for (int ring = 0; ring < rings_; ++ring)
            largestMove = std::max(largestMove, dropStep(ring, firstWide && cycle == 0));
        if ((cycle > 0 || !firstWide) && largestMove <= limit) break;
    }
}

}  // namespace ringalign::fast_detail
