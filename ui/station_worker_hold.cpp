// The worker's hold (station_worker.hpp): runHold on the station, its trace
// batched to the window at most every snapshot interval.
#include <QElapsedTimer>
#include <cmath>

#include "chip_station.hpp"
#include "drift.hpp"
#include "error.hpp"
#include "hold_run.hpp"
#include "station_worker.hpp"

namespace ringalign::ui {

HeaterSetting StationWorker::applyCodes(const std::vector<double>& codes) {
    QMutexLocker lock(&stationMutex_);
    if (!station_) throw InputError("not connected");
    HeaterSetting s;
    s.askedCodes = codes;
    station_->setCodes(codes);
    station_->applySettings();
    s.codes = station_->codes();
    s.voltagesV = station_->voltagesV();
    // Above the limit (or below 0): more than the station's own rounding away.
    for (size_t i = 0; i < codes.size() && i < s.codes.size(); ++i)
        if (std::abs(codes[i] - s.codes[i]) > 0.5) s.clampedRings.push_back(static_cast<int>(i));
    return s;
}

void StationWorker::setHeaters(const std::vector<double>& codes) {
    try {
        const HeaterSetting s = applyCodes(codes);
        flushTraffic();
        emit heatersSet(s);
    } catch (const DeviceError& e) {
        flushTraffic();
        emit failed(QString("cannot set the heaters: %1").arg(e.what()));
        releaseStation("device fault");
    } catch (const std::exception& e) {
        emit failed(QString("cannot set the heaters: %1").arg(e.what()));
    }
}

void StationWorker::hold(double targetNm, double seconds, const QString& drift, const QString& sessionPath) {
    HoldOutcome outcome;
    if (!station_) {
        outcome.error = "not connected";
        emit holdFinished(outcome);
        return;
    }
    Station& station = *station_;
    station.clearAbort();
    abortRequestedAt_.store(-1);
    runClock_.start();
    qint64 lockEndedNs = -1;
    auto* chip = dynamic_cast<ChipStation*>(&station);
    HoldTrace pending;
    pending.simulated = chip != nullptr;
    QElapsedTimer batchClock;
    batchClock.start();
    double holdStartS = -1, lastSampleS = -1, holdT = 0;
    long relocks = 0;
    auto send = [&] {
        emit holdProgress(pending);
        pending.samples.clear();
        pending.relocks.clear();
        batchClock.restart();
    };
    HoldRunOptions o;
    o.targetNm = targetNm;
    o.seconds = seconds;
    o.sessionPath = sessionPath.toStdString();
    o.profile = profile_ ? profileToJson(*profile_) : nlohmann::json();
    o.alignment.fast.model.design = modelDesign_;
    o.hold.lockStarted = [&] { pending.state = "holding"; };
    o.lockEnded = [&] { lockEndedNs = runClock_.nsecsElapsed(); };
    o.hold.relocked = [&](int ring) {
        ++relocks;
        pending.relocks.push_back({holdT, ring});
        logLine(QString("Relock: ring %1 to its alias one period away (%2 so far)").arg(ring + 1).arg(relocks));
    };
    o.progress = [&](const std::string& stage, const std::vector<double>&, const Reading& reading, double t) {
        if (pending.state.isEmpty() || stage == "hold-calibration") pending.state = QString::fromStdString(stage);
        if (stage == "hold" && holdStartS < 0) holdStartS = t;
        if (holdStartS >= 0) holdT = t - holdStartS;
        if (holdStartS >= 0 && t - lastSampleS >= 0.005) {  // at most one sample per 5 ms of station time
            HoldSample s;
            s.timeS = t - holdStartS;
            s.dropDb = chip ? -chip->dropShortfallDb() : 10 * std::log10(std::max(reading.drop, 1e-12));
            s.voltagesV = station.voltagesV();
            s.temperatureK = chip ? chip->temperatureChangeK() : std::nan("");
            pending.samples.push_back(std::move(s));
            lastSampleS = t;
        }
        if (batchClock.elapsed() >= snapshotIntervalMs_) {
            if (holdStartS >= 0) pending.state = QString("holding: %1 s, %2 relocks").arg(t - holdStartS, 0, 'f', 1).arg(relocks);
            send();
        }
    };
    try {
        if (chip) chip->setDrift(parseDriftProfile(drift.toStdString()));
        const HoldRun run = runHold(station, o);
        outcome.held = run.held();
        outcome.aborted = run.hold.aborted;
        outcome.summary = QString("%1 for %2 s: %3 reads, %4 relocks")
                              .arg(run.hold.aborted ? "stopped" : run.hold.lost ? "lost the filter" : "held")
                              .arg(run.hold.seconds, 0, 'f', 1)
                              .arg(run.hold.lockReads)
                              .arg(run.hold.relocks.size());
        if (std::isfinite(run.fractionWithin02Db))
            outcome.summary += QString(", within 0.2 dB %1 % of the time").arg(100 * run.fractionWithin02Db, 0, 'f', 2);
    } catch (const DeviceError& e) {
        outcome.error = QString("%1 — %2").arg(QString::fromStdString(station.description()), e.what());
    } catch (const std::exception& e) {
        outcome.error = e.what();
    }
    station.clearAbort();
    try {
        outcome.voltagesV = station.voltagesV();
    } catch (const std::exception&) {
    }
    const qint64 requested = abortRequestedAt_.load();
    if (outcome.aborted && requested >= 0 && lockEndedNs >= 0) {
        outcome.abortLatencyMs = (lockEndedNs - requested) / 1e6;
        logLine(QString("Hold stopped %1 ms after Abort").arg(outcome.abortLatencyMs, 0, 'f', 1));
    }
    pending.state = outcome.summary;
    send();
    logLine(outcome.error.isEmpty() ? "Hold " + outcome.summary + " (heaters left as they are)"
                                    : "Hold failed: " + outcome.error);
    flushTraffic();
    if (!outcome.error.isEmpty() && dynamic_cast<ChipStation*>(&station) == nullptr) releaseStation("device fault");
    emit holdFinished(outcome);
}

}  // namespace ringalign::ui
