#include "alignment_run.hpp"

#include <chrono>
#include <cmath>
#include <memory>

#include "chip.hpp"
#include "error.hpp"
#include "session.hpp"
#include "session_station.hpp"

namespace ringalign {

using nlohmann::json;

json alignmentParametersJson(const AlignmentOptions& options) {
    json p = {{"method", methodName(options.method)}, {"start_codes", options.startCodes}};
    if (options.method == AlignmentMethod::Paper)
        p["paper"] = {{"coordinate_descent_cycles", options.paper.coordinateDescentCycles},
                      {"nelder_mead_iterations", options.paper.nelderMeadIterations},
                      {"nelder_mead_initial_step_fraction", options.paper.nelderMeadInitialStepFraction}};
    else  // the settings a user would change; the rest are FastOptions' documented defaults
        p["fast"] = {{"home_drive_fraction", options.fast.through.homeDriveFraction},
                     {"through_coarse_samples", options.fast.through.coarseSamples},  // without a design
                     {"through_coarse_spacing_half_widths", options.fast.through.coarseSpacingHalfWidths},
                     {"through_min_coarse_samples", options.fast.through.minCoarseSamples},
                     {"through_fine_samples", options.fast.through.fineSamples},
                     {"max_cycles", options.fast.cycles.maxCycles},
                     {"max_joint_steps", options.fast.joint.maxSteps},
                     {"max_polish_passes", options.fast.polish.maxPasses},
                     {"polish_relax_end_rings", options.fast.polish.relaxEndRings},
                     {"polish_curvature_steps", options.fast.polish.curvatureSteps},
                     {"retry_after_reads_per_ring", options.fast.retry.afterReadsPerRing},
                     {"retry_home_drive_fractions", options.fast.retry.homeDriveFractions}};
    return p;
}

json AlignmentRun::toJson() const {
    json j;
    j["success"] = success;
    j["method"] = method;
    j["target_nm"] = targetNm;
    j["station"] = station;
    j["aborted"] = result.aborted;
    j["reads"] = result.reads;
    j["seconds"] = result.seconds;
    j["codes"] = result.codes;
    j["voltages_v"] = voltagesV;
    j["metrics_before"] = metricsJson(metricsBefore);
    j["metrics_after"] = metricsJson(metricsAfter);
    json stages = json::array();
    for (const StageSummary& s : result.stages)
        stages.push_back({{"stage", s.stage},
                          {"reads_at_end", s.readsAtEnd},
                          {"codes_at_end", s.codesAtEnd},
                          {"drop_at_end", s.readingAtEnd.drop}});
    j["stages"] = stages;
    j["calibration"] = calibration.empty() ? json(nullptr) : calibration.toJson();
    if (!limits.empty()) {
        j["limits"] = json::array();
        for (const HeaterLimit& l : limits) j["limits"].push_back(l.toJson());
    }
    if (!chip.is_null()) {
        j["chip"] = chip;
        j["phase_error_rad"] = phaseErrorRad;
        j["drop_shortfall_db"] = dropShortfallDb;
    }
    return j;
}

namespace {

Session sessionRecord(const Session& header, const AlignmentRun& run, const std::string& error) {
    Session s = header;
    s.result = run.toJson();
    s.result.erase("chip");  // the session holds it once, at the top
    if (!error.empty()) s.result["error"] = error;
    s.spectrumBefore = run.spectrumBefore;
    s.spectrumAfter = run.spectrumAfter;
    s.metricsBefore = run.metricsBefore;
    s.metricsAfter = run.metricsAfter;
    return s;
}

}  // namespace

AlignmentRun runAlignment(Station& station, const AlignmentRunOptions& o) {
    if (!(o.targetNm > 0 && std::isfinite(o.targetNm))) throw InputError("target wavelength must be positive nm");
    if (!(o.spectrumHalfWidthNm > 0 && o.spectrumHalfWidthNm < o.targetNm) || o.spectrumPoints < 3)
        throw InputError("spectrum window: need a positive half width and at least 3 points");

    AlignmentRun run;
    if (o.retarget && o.measureCalibration) throw InputError("a re-targeted run is not calibrated: one or the other");
    run.method = o.retarget ? std::string("retarget") : o.measureCalibration ? std::string("calibrate")
                                                                             : methodName(o.alignment.method);
    run.targetNm = o.targetNm;
    run.station = station.description();
    const SimulatedChip* sim = station.simulatedChip();
    if (sim) run.chip = json::parse(chipToJson(sim->spec()));

    Session header = sessionHeaderFor(station, o.labels, o.profile);
    header.method = run.method;
    header.targetNm = o.targetNm;
    header.parameters = alignmentParametersJson(o.alignment);
    std::unique_ptr<SessionJournal> journal;
    if (!o.sessionPath.empty())
        sessionFileWrite([&] { journal = std::make_unique<SessionJournal>(o.sessionPath, header); });

    const auto start = std::chrono::steady_clock::now();
    const long readsAtStart = station.readCount();
    station.setReadObserver([&](const std::string& stage, const std::vector<double>& codes, const Reading& reading) {
        const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        if (journal) sessionFileWrite([&] { journal->append({stage, codes, reading, t}); });
        if (o.progress) o.progress({stage, station.readCount() - readsAtStart, codes, reading, t});
    });
    struct ObserverReset {
        Station& station;
        ~ObserverReset() { station.setReadObserver(nullptr); }
    } resetObserver{station};

    const double lo = o.targetNm - o.spectrumHalfWidthNm, hi = o.targetNm + o.spectrumHalfWidthNm;
    try {
        station.setWavelengthNm(o.targetNm);
        if (o.spectrumBefore) {
            run.spectrumBefore = station.measureSpectrum(lo, hi, o.spectrumPoints);
            run.metricsBefore = measurePassband(run.spectrumBefore, o.targetNm);
        }
        if (journal && o.spectrumBefore) {
            // so that a run cut off mid-alignment still shows where it started
            header.spectrumBefore = run.spectrumBefore;
            header.metricsBefore = run.metricsBefore;
            sessionFileWrite([&] { journal->updateHeader(header); });
        }
        if (o.retarget) {
            RetargetOptions r = *o.retarget;
            r.toTargetNm = o.targetNm;
            r.fullScaleV = station.voltageForCode(station.codeMax());
            run.result = retarget(station, r);
            run.calibration = r.calibration;  // carried on, so the new session keeps it
        } else {
            run.result = align(station, o.alignment);
        }
        if (!run.result.fullScalePhaseRad.empty()) {
            // what the method learnt of the heaters, in volts (the crosstalk it did not measure)
            run.calibration = Calibration::fromFullScalePhase(run.result.fullScalePhaseRad,
                                                              station.voltageForCode(station.codeMax()));
            run.calibration.v2piBasis = run.result.fullScalePhaseBasis;
            run.calibration.reads = run.result.reads;
        }
        if (o.measureCalibration && !run.result.aborted) {
            CalibrationOptions c = *o.measureCalibration;
            c.fullScaleV = station.voltageForCode(station.codeMax());
            c.fullScalePhaseGuessRad = run.result.fullScalePhaseRad;  // fast's slopes: one more start for the fit
            try {
                run.calibration = ringalign::measureCalibration(station, c);
                station.setCodes(run.result.codes);  // left aligned, as found
                station.applySettings();
            } catch (const AlignmentAborted&) {
                run.result.aborted = true;  // the heaters go safe below, as for an aborted alignment
                run.calibration = {};
            }
        }
        if (run.result.aborted) {
            // the user asked to stop: heaters safe at once, no after-sweep to wait for
            station.safeState();
        } else if (o.spectrumAfter) {
            run.spectrumAfter = station.measureSpectrum(lo, hi, o.spectrumPoints);
            run.metricsAfter = measurePassband(run.spectrumAfter, o.targetNm);
        }
    } catch (const DeviceError& e) {
        // Never leave heaters driven by a station that stopped answering.
        try {
            station.safeState();
        } catch (const std::exception&) {
        }
        if (journal) {
            try {
                journal->finish(sessionRecord(header, run, e.what()));
            } catch (const std::exception&) {
                // the journal stays on disk with every read it holds
            }
        }
        throw;
    }

    run.voltagesV = station.voltagesV();
    const bool finished = !run.result.aborted;
    if (sim) {
        run.phaseErrorRad = sim->phaseErrorRad(o.targetNm, run.result.codes);
        run.dropShortfallDb = sim->dropShortfallDb(o.targetNm, run.result.codes);
        run.success = finished && run.dropShortfallDb <= o.successToleranceDb;
    } else if (o.spectrumAfter) {
        const PassbandMetrics& m = run.metricsAfter;
        run.success = finished && std::fabs(m.centerNm - o.targetNm) <= o.centreToleranceNm &&
                      m.rippleDb < o.maxRippleDb;  // NaN (undetermined) fails both
    } else {
        run.success = finished;  // no spectrum after the run: nothing to judge the passband by
    }
    if (finished && !run.success) {
        // fast's estimate, or the calibration a re-targeted run started from
        HeaterLimitInputs in;
        in.calibration = run.calibration;
        in.limitV = station.voltageLimitV();
        in.voltagesV = run.voltagesV;
        in.codeStepV = station.voltageForCode(1) - station.voltageForCode(0);
        run.limits = heaterLimits(in);
    }
    if (journal) sessionFileWrite([&] { journal->finish(sessionRecord(header, run, "")); });
    return run;
}

}  // namespace ringalign
