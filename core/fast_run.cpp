// What the stages of a `fast` run share: readings, sampling one ring,
// choosing and applying a setting, the heater law (docs/fast-method.md).
#include "fast_run.hpp"

#include <limits>

#include "filter_response.hpp"

namespace ringalign::fast_detail {

FastRun::FastRun(Objective& objective, const FastOptions& options, AlignmentResult& result, RunScaffold& scaffold)
    : obj_(objective),
      opt_(options),
      result_(result),
      scaffold_(scaffold),
      rings_(objective.ringCount()),
      codeMax_(objective.codeMax()),
      integer_(objective.integerCodes()) {
    power_ = options.heater.law == FastOptions::HeaterLaw::Power ||
             (options.heater.law == FastOptions::HeaterLaw::Automatic && integer_);
    // Linear law: the settings span one period. Power law: unknown until
    // the through pass (or the first drop cycle) has measured it.
    slopeRad_.assign(rings_, power_ ? 0.0 : kTwoPi);
    slopeBasis_.assign(rings_, power_ ? V2piBasis::Borrowed : V2piBasis::Measured);
    halfWidthRad_.assign(rings_, 0.0);
    throughSign_.assign(rings_, 1.0);
    crosstalkEstimate_ = options.through.neighbourCrosstalkGuess;
    measuredCrosstalk_.assign(rings_, std::numeric_limits<double>::quiet_NaN());
    codes_ = obj_.codes();
    if (options.model.design) {
        model_.emplace(*options.model.design);
        const FilterResponse response(*options.model.design);
        for (int ring = 0; ring < rings_ && ring < response.ringCount(); ++ring) {
            designHalfWidthRad_.push_back(response.alignedHalfWidthRad(ring));
            designPassWidthRad_.push_back(response.passFeatureHalfWidthRad(ring));
        }
        designHalfWidthRad_.resize(rings_, M_PI);
        designPassWidthRad_.resize(rings_, M_PI);
        if (response.ringCount() == rings_) designLogCurvature_ = alignedLogDropCurvature(response);
    }
    // The best reading of the attempt under way (the scaffold keeps the run's).
    scaffold_.setReadHook([this](const std::vector<double>& applied, const Reading& r) {
        if (attemptBestCodes_.empty() || r.drop > attemptBestReading_.drop) {
            attemptBestReading_ = r;
            attemptBestCodes_ = applied;
        }
        if (model_) observations_.push_back(observation(applied, r));
        if (integer_) readings_[applied] = r;
    });
}

void FastRun::applyCodes(const std::vector<double>& codes) {
    obj_.setCodes(codes);
    codes_ = obj_.codes();
    haveCurrent_ = false;
}

void FastRun::beginStage(const std::string& name) { scaffold_.beginStage(stagePrefix_ + name); }

void FastRun::endStage() {
    const Reading& r = currentReading();
    scaffold_.endStage(codes_, r);
}

// Applies settings and reads; returns the applied settings' reading.
Reading FastRun::readAt(const std::vector<double>& codes, std::vector<double>* applied) {
    obj_.setCodes(codes);
    std::vector<double> actual = obj_.codes();
    const Reading r = obj_.read();
    if (applied) *applied = std::move(actual);
    return r;
}

Reading FastRun::recallOrRead(const std::vector<double>& codes, std::vector<double>* applied) {
    const auto known = readings_.find(codes);
    if (known == readings_.end()) return readAt(codes, applied);
    if (applied) *applied = codes;
    return known->second;
}

// The highest setting ring `ring` can take (the station's limit), found
// without a reading.
double FastRun::topSetting(int ring) {
    std::vector<double> request = codes_;
    request[ring] = codeMax_;
    obj_.setCodes(request);
    const double top = obj_.codes()[ring];
    obj_.setCodes(codes_);
    return top;
}

// An on-board sweep of ring `ring` (others held) over first..last by step;
// returns the settings swept with their readings. Leaves the ring there.
FastRun::Samples FastRun::sweepLine(int ring, int first, int last, int step) {
    Samples samples;
    obj_.setCodes(codes_);
    const std::vector<Reading> readings = obj_.sweepRing(ring, first, last, step);
    const std::vector<int> settings = Objective::sweepSettings(first, last, step);
    for (size_t k = 0; k < readings.size() && k < settings.size(); ++k)
        samples.add(settings[k], drive(settings[k]), readings[k]);
    codes_ = obj_.codes();
    haveCurrent_ = false;
    return samples;
}

// measured: a real reading, not a fit's prediction (the through port, the final reading)
const Reading& FastRun::currentReading(bool measured) {
    if (!haveCurrent_ || (measured && currentPredicted_)) {
        currentPredicted_ = false;
        current_ = readAt(codes_, &codes_);
        haveCurrent_ = true;
    }
    return current_;
}

// The drive of ring `ring` whose phase is `offsetRad` from the current one,
// moved by whole periods into the range where possible.
double FastRun::wrappedDrive(int ring, double s) const {
    const double period = kTwoPi / slopeRad_[ring];
    while (s > 1.0 && s - period >= 0.0) s -= period;
    while (s < 0.0 && s + period <= 1.0) s += period;
    return std::clamp(s, 0.0, 1.0);
}

double FastRun::settingAtOffset(int ring, double baseCode, double offsetRad) const {
    const double s = drive(baseCode) + offsetRad / slopeRad_[ring];
    return settingForDrive(power_ ? s : wrappedDrive(ring, s));
}

double FastRun::phaseBetween(int ring, double fromCode, double toCode) const {
    const double phase = slopeRad_[ring] * (drive(toCode) - drive(fromCode));
    return power_ ? phase : wrapPhase(phase);
}

// Reads ring `ring` at each requested setting (others held), skipping repeats.
void FastRun::sampleRing(int ring, const std::vector<double>& settings, Samples& samples) {
    for (double setting : settings) {
        std::vector<double> request = codes_;
        request[ring] = integer_ ? std::round(setting) : setting;
        if (line_.ring == ring) compensateLine(request);
        if (samples.has(request[ring])) continue;
        std::vector<double> applied;
        const Reading r = readAt(request, &applied);
        if (samples.has(applied[ring])) continue;  // clamped onto a setting already read
        samples.add(applied[ring], drive(applied[ring]), r);
    }
}

void FastRun::beginCompensatedLine(int ring) {
    line_ = CompensatedLine{ring, drive(codes_[ring]), {}, {}, {}};
    for (int j : {ring - 1, ring + 1}) {
        if (j < 0 || j >= rings_) continue;
        line_.neighbour.push_back(j);
        line_.crosstalk.push_back(crosstalkEstimate(ring, j));
        line_.neighbourStartDrive.push_back(drive(codes_[j]));
    }
}

void FastRun::compensateLine(std::vector<double>& codes) {
    const double shift = drive(codes[line_.ring]) - line_.startDrive;
    for (size_t k = 0; k < line_.neighbour.size(); ++k) {
        const int j = line_.neighbour[k];
        const double d =
            std::clamp(line_.neighbourStartDrive[k] - line_.crosstalk[k] * shift, 0.0, drive(topSetting(j)));
        const double c = codeForDrive(d);
        codes[j] = integer_ ? std::round(c) : c;
    }
}

double FastRun::crosstalkEstimate(int heater, int onto) const {
    if (onto == heater - 1 && !std::isnan(measuredCrosstalk_[heater])) return measuredCrosstalk_[heater];
    std::vector<double> known;
    for (double x : measuredCrosstalk_)
        if (!std::isnan(x)) known.push_back(x);
    return known.empty() ? opt_.through.neighbourCrosstalkGuess : upperMedian(known);
}

// Moves ring `ring` to its setting and marks whether a reading there exists.
double FastRun::moveRing(int ring, double setting, const Samples& samples) {
    const double before = codes_[ring];
    codes_[ring] = setting;
    if (line_.ring == ring) compensateLine(codes_);  // as the line's readings were taken
    haveCurrent_ = false;
    for (size_t k = 0; k < samples.code.size(); ++k)
        if (samples.code[k] == setting) {  // a reading of exactly this setting: reuse it
            applyWithReading(codes_, samples.reading[k]);
        }
    if (integer_) return std::fabs(setting - before);
    return std::fabs(wrapPhase(slopeRad_[ring] * (drive(setting) - drive(before))));
}

// Stage 1 on hardware: ring `ring`'s through dip, from on-board sweeps.
// With rings 1..i-1 on resonance, ring i's resonance is a sharp dip of the
// through port (a fraction of a radian wide) on a background that the
// heater's crosstalk tilts, which defeats a global fit. So: a coarse sweep
// over the whole range finds the dips (two of them, one period apart, give
// the heater's slope), a fine sweep around the dip nearest home finds its
// bottom, and a parabola through the lowest readings refines it.
// Applies settings whose reading is already known (taken earlier, not a prediction).
void FastRun::applyWithReading(const std::vector<double>& codes, const Reading& reading) {
    obj_.setCodes(codes);
    codes_ = obj_.codes();
    current_ = reading;
    haveCurrent_ = true;
    currentPredicted_ = false;
}

void FastRun::setRingAndApply(int ring, double setting) {
    codes_[ring] = setting;
    obj_.setCodes(codes_);
    codes_ = obj_.codes();
    haveCurrent_ = false;
}

// The settings for a probe displaced by `offset` (phase) from `centre`: at
// least one code on the integer grid, mirrored when beyond the range.
std::vector<double> FastRun::probeSettings(const std::vector<double>& centre, const Eigen::VectorXd& offset) const {
    std::vector<double> request = centre;
    for (int i = 0; i < rings_; ++i) {
        if (offset[i] == 0) continue;
        double c = settingAtOffset(i, centre[i], offset[i]);
        if (integer_ && c == centre[i]) c += offset[i] > 0 ? 1 : -1;
        if (c > codeMax_ || c < 0) {
            c = settingAtOffset(i, centre[i], -offset[i]);
            if (integer_ && c == centre[i]) c += offset[i] > 0 ? -1 : 1;
        }
        request[i] = std::clamp(c, 0.0, codeMax_);
    }
    return request;
}

// A ring whose through fit failed borrows the other rings' slope (the
// heaters are nominally alike), else the middle of the search range.
void FastRun::setFittedSlope(int ring, double slopeRad) {
    slopeRad_[ring] = slopeRad;
    // the search's own resolution is far finer than this
    const double tolerance = 1e-4 * slopeRad;
    const bool atBound = slopeRad <= opt_.heater.minFullScalePhaseRad + tolerance ||
                         slopeRad >= opt_.heater.maxFullScalePhaseRad - tolerance;
    slopeBasis_[ring] = atBound ? V2piBasis::AtBound : V2piBasis::Measured;
}

double FastRun::fallbackSlope(const std::vector<double>& alsoKnownRad) const {
    std::vector<double> known = alsoKnownRad;
    for (double s : slopeRad_)
        if (s > 0) known.push_back(s);
    if (known.empty()) return 0.5 * (opt_.heater.minFullScalePhaseRad + opt_.heater.maxFullScalePhaseRad);
    return upperMedian(known);
}

std::vector<double> FastRun::thruOf(const Samples& samples) {
    std::vector<double> thru;
    for (const Reading& r : samples.reading) thru.push_back(r.thru);
    return thru;
}

std::vector<double> FastRun::dropOf(const Samples& samples) {
    std::vector<double> drop;
    for (const Reading& r : samples.reading) drop.push_back(r.drop);
    return drop;
}

double upperMedian(std::vector<double> values) {
    std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
    return values[values.size() / 2];
}

}  // namespace ringalign::fast_detail
