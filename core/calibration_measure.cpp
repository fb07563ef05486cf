// measureCalibration: the readings it takes (core/calibration.hpp) and the
// fit of the design's response to them (calibration_fit.hpp).
#include <algorithm>
#include <cmath>

#include "calibration.hpp"
#include "calibration_fit.hpp"
#include "error.hpp"
#include "filter_response.hpp"

namespace ringalign {

namespace {

using calibration_detail::Observation;

double driveOf(double code, double codeMax) {
    const double x = code / codeMax;
    return x * x;
}

struct Recorder {
    Objective& objective;
    std::vector<Observation>& observations;
    double codeMax;
    void add(const std::vector<double>& codes, const Reading& r) {
        Observation o;
        for (double c : codes) o.drive.push_back(driveOf(c, codeMax));
        o.reading = r;
        observations.push_back(std::move(o));
    }
    void sweep(int ring, int first, int last, int step, std::vector<double> held, bool coarse) {
        const std::vector<Reading> readings = objective.sweepRing(ring, first, last, step);
        const std::vector<int> settings = Objective::sweepSettings(first, last, step);
        for (size_t k = 0; k < readings.size() && k < settings.size(); ++k) {
            held[ring] = settings[k];
            add(held, readings[k]);
            observations.back().sweptRing = ring;
            observations.back().coarse = coarse;
        }
    }
};

}  // namespace

Calibration measureCalibration(Objective& objective, const CalibrationOptions& options) {
    const int n = objective.ringCount();
    options.design.validate();
    if (options.design.ringCount() != n)
        throw InputError("calibration: the design has " + std::to_string(options.design.ringCount()) +
                         " rings, the station " + std::to_string(n));
    if (!(options.fullScaleV > 0 && std::isfinite(options.fullScaleV)))
        throw InputError("calibration: the heaters' full-scale voltage must be positive");
    if (!objective.integerCodes())
        throw InputError("calibration: needs heater codes (a board or a simulated chip), not ideal mode");
    if (!(options.minFullScalePhaseRad > 0 && options.maxFullScalePhaseRad > options.minFullScalePhaseRad))
        throw InputError("calibration: the full-scale phase range must be positive and increasing");
    if (!options.fullScalePhaseGuessRad.empty() && static_cast<int>(options.fullScalePhaseGuessRad.size()) != n)
        throw InputError("calibration: one full-scale phase guess per ring");
    const long budget = static_cast<long>(options.readsPerRing) * n;
    const long readsBefore = objective.readCount();
    const double codeMax = objective.codeMax();
    const std::vector<double> start = objective.codes();

    std::vector<Observation> observations;
    Recorder rec{objective, observations, codeMax};
    objective.beginStage("calibration-noise");
    // Repeated readings at the start: the detector noise each residual is weighed by.
    const int noiseReads = std::clamp(static_cast<int>(budget / 50), 4, 16);
    std::vector<Reading> repeats;
    objective.setCodes(start);
    for (int k = 0; k < noiseReads; ++k) {
        repeats.push_back(objective.read());
        rec.add(objective.codes(), repeats.back());
    }
    // the highest setting each heater may take: what the station applies when asked for the top
    std::vector<int> top(n);
    for (int j = 0; j < n; ++j) {
        std::vector<double> probe = start;
        probe[j] = codeMax;
        objective.setCodes(probe);
        top[j] = static_cast<int>(std::lround(objective.codes()[j]));
    }
    objective.setCodes(start);

    const long perRing = (budget - noiseReads) / n;
    const int fineCount = static_cast<int>(std::max<long>(perRing * 3 / 8, 5));
    const int coarseCount = static_cast<int>(std::max<long>(perRing - fineCount, 8));
    const double midSlope = 0.5 * (options.minFullScalePhaseRad + options.maxFullScalePhaseRad);
    for (int j = 0; j < n; ++j) {
        objective.beginStage("calibration-sweep");
        if (top[j] < 2) continue;
        // the whole range, one round trip
        const int coarseStep = std::max(1, static_cast<int>(std::ceil(static_cast<double>(top[j]) / (coarseCount - 1))));
        rec.sweep(j, 0, top[j], coarseStep, start, true);
        // finely across the resonance at the start: +-2 half-widths of phase
        const double slope = options.fullScalePhaseGuessRad.empty() ? midSlope : options.fullScalePhaseGuessRad[j];
        const double window = 2.0 * FilterResponse(options.design).alignedHalfWidthRad(j);
        const double d0 = driveOf(start[j], codeMax);
        const double dLo = std::max(0.0, d0 - window / slope), dHi = std::min(1.0, d0 + window / slope);
        const int first = static_cast<int>(std::floor(codeMax * std::sqrt(dLo)));
        const int last = std::min(top[j], static_cast<int>(std::ceil(codeMax * std::sqrt(dHi))));
        const int fineStep = std::max(1, (last - first + fineCount - 2) / std::max(1, fineCount - 1));
        objective.beginStage("calibration-fine");
        if (last > first) rec.sweep(j, first, last, fineStep, start, false);
        objective.setCodes(start);
    }
    objective.beginStage("calibration-fit");

    calibration_detail::FitInput input;
    input.design = options.design;
    input.startDrive.resize(n);
    for (int j = 0; j < n; ++j) input.startDrive[j] = driveOf(start[j], codeMax);
    input.observations = std::move(observations);
    input.noise = calibration_detail::readingNoise(repeats);
    input.minSlopeRad = options.minFullScalePhaseRad;
    input.maxSlopeRad = options.maxFullScalePhaseRad;
    input.slopeGuessRad = options.fullScalePhaseGuessRad;
    calibration_detail::FitOutput fit;
    objective.whileNotReading([&] { fit = calibration_detail::fitCalibration(input); });

    Calibration c = Calibration::fromFullScalePhase(fit.slopeRad, options.fullScaleV);
    c.v2piUncertaintyV.resize(n);
    // v2pi = V sqrt(2 pi / s): its relative error is half the slope's
    for (int j = 0; j < n; ++j) c.v2piUncertaintyV[j] = 0.5 * c.v2piV[j] * fit.slopeRelativeSigma[j];
    c.crosstalk = fit.crosstalk;
    c.crosstalkUncertainty = fit.crosstalkSigma;
    c.reads = objective.readCount() - readsBefore;
    c.reducedChiSquare = fit.reducedChiSquare;
    return c;
}

}  // namespace ringalign
