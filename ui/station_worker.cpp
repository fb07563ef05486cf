#include "station_worker.hpp"

#include <QDateTime>
#include <QMutexLocker>
#include <QThread>
#include <chrono>
#include <thread>

#include "alignment.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "filter_design.hpp"
#include "hardware_station.hpp"
#include "metrics.hpp"
#include "alignment_run.hpp"
#include "session.hpp"

namespace ringalign::ui {

double spectrumSpanNm(double fsrNm) { return 1.6 * fsrNm; }

namespace {
// Simulators know their FSR; on hardware, the paper's device's (2.47 nm).
double displayFsrNm(const Station& station) {
    const SimulatedChip* chip = station.simulatedChip();
    return chip ? chip->spec().design.fsrEstimateNm() : 2.47;
}
// A laser sweep settles at every point: on hardware 10 pm steps, which still
// resolve the 0.25 nm passband with ~25 points.
// Hardware: swept spectra of 1601 points (a stepped one is capped at 401 by the station).
// A station profile sets both span and points.
int spectrumPoints(const Station& station, const std::optional<StationProfile>& profile) {
    if (profile) return profile->sweepPoints;
    return station.simulatedChip() ? kDisplayPoints : 1601;
}
double spectrumHalfWidthNm(const Station& station, const std::optional<StationProfile>& profile) {
    return profile ? profile->sweepHalfWidthNm : spectrumSpanNm(displayFsrNm(station)) / 2;
}
}  // namespace

QString trafficLogLine(const devices::TrafficLine& line) {
    const qint64 ms = std::chrono::duration_cast<std::chrono::milliseconds>(line.time.time_since_epoch()).count();
    return QString("%1  %2 %3 %4")
        .arg(QDateTime::fromMSecsSinceEpoch(ms).toString("HH:mm:ss.zzz"), QString::fromStdString(line.role),
             line.direction == devices::TrafficDirection::HostToDevice ? ">" : "<",
             QString::fromStdString(devices::printableBytes(line.line, kTrafficDisplayChars)));
}

StationWorker::StationWorker(QObject* parent) : QObject(parent) { trafficClock_.start(); }

StationWorker::~StationWorker() = default;

void StationWorker::requestAbort() {
    QMutexLocker lock(&stationMutex_);
    if (!station_) return;
    if (runClock_.isValid()) abortRequestedAt_.store(runClock_.nsecsElapsed());
    station_->requestAbort();
}

void StationWorker::onTraffic(const devices::TrafficLine& line) {
    if (!trafficShown_.load(std::memory_order_relaxed)) return;
    const QString text = trafficLogLine(line);
    bool due = false;
    {
        QMutexLocker lock(&trafficMutex_);
        if (trafficBuffer_.size() >= kMaxBufferedTraffic) {
            trafficBuffer_.removeFirst();
            ++trafficDropped_;
        }
        trafficBuffer_.push_back(text);
        due = trafficClock_.elapsed() >= snapshotIntervalMs_;
    }
    if (due) flushTraffic();
}

void StationWorker::flushTraffic() {
    QStringList batch;
    {
        QMutexLocker lock(&trafficMutex_);
        trafficClock_.restart();
        if (trafficBuffer_.isEmpty()) return;
        batch.swap(trafficBuffer_);
        if (trafficDropped_ > 0) batch.prepend(QString("(%1 earlier device lines not shown)").arg(trafficDropped_));
        trafficDropped_ = 0;
    }
    emit traffic(batch);
}

void StationWorker::logLine(const QString& line) {
    flushTraffic();
    emit log(line);
}

StationInfo StationWorker::info() const {
    StationInfo info;
    if (!station_) return info;
    info.connected = true;
    info.description = QString::fromStdString(station_->description());
    info.ringCount = station_->ringCount();
    info.codeMax = station_->codeMax();
    info.voltageLimitV = station_->voltageLimitV();
    info.vMaxV = station_->voltageForCode(station_->codeMax());
    info.codes = station_->codes();
    info.connectNote = connectNote_;
    if (const SimulatedChip* chip = station_->simulatedChip()) info.chip = chip->spec();
    return info;
}

void StationWorker::attach(std::unique_ptr<Station> station, const QString& how) {
    releaseStation(QString());
    // No safe state here: a board keeps the codes it held (an aligned filter
    // stays aligned over a reconnect); a new simulated chip starts at 0 V.
    {
        QMutexLocker lock(&stationMutex_);
        station_ = std::move(station);
    }
    profile_ = nextProfile_;
    logLine(profile_ ? QString("%1 (station profile \"%2\")").arg(how, QString::fromStdString(profile_->name)) : how);
    emit connected(info());
}

void StationWorker::releaseStation(const QString& reason, bool keepHeaters) {
    std::unique_ptr<Station> old;
    {
        QMutexLocker lock(&stationMutex_);
        old = std::move(station_);
    }
    if (!old) return;
    try {
        old->clearAbort();
        if (keepHeaters) {
            old->applySettings();  // the board holds these; closing it switches its watchdog off
            QStringList volts;
            for (double v : old->voltagesV()) volts << QString::number(v, 'f', 3);
            logLine(QString("%1: heaters kept at %2 V").arg(QString::fromStdString(old->description()), volts.join(", ")));
        } else {
            old->safeState();
            logLine(QString("%1: heaters set to 0 V").arg(QString::fromStdString(old->description())));
        }
    } catch (const std::exception& e) {
        logLine(QString("%1: could not set the heaters safe: %2").arg(QString::fromStdString(old->description()), e.what()));
    }
    old.reset();
    emit disconnected(reason);
}

void StationWorker::connectSimulator(const QString& die, quint64 seed, int readPaceUs) {
    try {
        const FilterDesign design = loadDesign("paper5");  // the demo wafer's too
        ChipSpec spec = die.isEmpty() ? randomChip(seed, design) : demoDie(die.toStdString());
        if (nextProfile_) spec = chipOnStation(std::move(spec), *nextProfile_);  // its detector chain, heater limit
        readPaceUs_.store(readPaceUs);
        modelDesign_ = design;
        attach(std::make_unique<ChipStation>(std::move(spec)),
               die.isEmpty() ? QString("Simulator: random chip, seed %1").arg(seed)
                             : QString("Simulator: demo wafer die %1").arg(die));
    } catch (const std::exception& e) {
        emit failed(QString("cannot make the simulated chip: %1").arg(e.what()));
    }
}

void StationWorker::connectHardware(const QString& boardPort, const QString& laserPort, const QString& laserModel,
                                    double voltageLimitV, int watchdogMs) {
    if (boardPort.isEmpty() || laserPort.isEmpty()) {
        emit failed("choose both a board port and a laser port");
        return;
    }
    modelDesign_.reset();
    try {
        logLine(QString("Opening board %1 and %2 laser %3 (heater limit %4 V, watchdog %5)")
                    .arg(boardPort, laserModel, laserPort)
                    .arg(voltageLimitV, 0, 'f', 2)
                    .arg(watchdogMs > 0 ? QString("%1 ms").arg(watchdogMs) : QString("off")));
        readPaceUs_.store(0);
        devices::HardwareStationOptions options;
        devices::BoardOptions boardOptions;
        if (nextProfile_) devices::applyProfile(*nextProfile_, options, boardOptions);
        options.voltageLimitV = voltageLimitV;  // the window's fields (a profile filled them when chosen)
        options.watchdogMs = watchdogMs;
        options.traffic = [this](const devices::TrafficLine& line) { onTraffic(line); };
        auto station = devices::HardwareStation::open(boardPort.toStdString(), laserPort.toStdString(),
                                                      laserModel.toStdString(), options, boardOptions);
        const QString how = QString("Connected to board %1 and %2 laser %3; heaters limited to %4 V")
                                .arg(boardPort, laserModel, laserPort)
                                .arg(station->voltageLimitV(), 0, 'f', 3);
        connectNote_ = QString::fromStdString(station->connectNote());
        attach(std::move(station), how);
        connectNote_.clear();
    } catch (const std::exception& e) {
        flushTraffic();  // what the device said before it went wrong
        emit failed(QString("cannot connect: %1").arg(e.what()));
    }
}

void StationWorker::disconnectStation(bool keepHeaters) { releaseStation(QString(), keepHeaters); }

std::vector<double> StationWorker::heaterVoltages() {
    QMutexLocker lock(&stationMutex_);
    return station_ ? station_->voltagesV() : std::vector<double>{};
}

void StationWorker::measureSpectrum(double centerNm) {
    if (!station_) {
        emit failed("not connected");
        return;
    }
    station_->clearAbort();
    runClock_.start();
    abortRequestedAt_.store(-1);
    auto* hardware = dynamic_cast<devices::HardwareStation*>(station_.get());
    QElapsedTimer drawn;
    drawn.start();
    if (hardware)  // drawn as it comes in, at the snapshot rate
        hardware->setSpectrumProgress([this, &drawn](const Spectrum& partial, int total) {
            if (drawn.elapsed() < snapshotIntervalMs_ && static_cast<int>(partial.size()) < total) return;
            drawn.restart();
            flushTraffic();
            emit spectrumProgress(partial, total);
        });
    struct ProgressReset {
        devices::HardwareStation* station;
        ~ProgressReset() {
            if (station) station->setSpectrumProgress(nullptr);
        }
    } reset{hardware};
    try {
        const double halfWidth = spectrumHalfWidthNm(*station_, profile_);
        Spectrum spectrum =
            station_->measureSpectrum(centerNm - halfWidth, centerNm + halfWidth, spectrumPoints(*station_, profile_));
        flushTraffic();
        emit spectrumMeasured(spectrum, station_->voltagesV());
    } catch (const AlignmentAborted&) {
        station_->clearAbort();
        const qint64 requested = abortRequestedAt_.load();
        const double ms = requested >= 0 ? runClock_.nsecsElapsed() / 1e6 - requested / 1e6 : 0.0;
        flushTraffic();
        logLine(QString("Spectrum aborted: the sweep stopped %1 ms after the request").arg(ms, 0, 'f', 1));
        emit failed("spectrum aborted");
    } catch (const std::exception& e) {
        flushTraffic();
        emit failed(QString("spectrum sweep failed: %1").arg(e.what()));
    }
}

void StationWorker::observe(const AlignmentProgress& progress) {
    runReads_ = progress.reads;
    pending_.newReads.push_back({progress.stage, progress.codes, progress.reading});
    const QString stage = QString::fromStdString(progress.stage);
    if (pending_.stage != stage) logLine(QString("Stage: %1 (read %2)").arg(stage).arg(progress.reads));
    pending_.stage = stage;
    const int paceUs = readPaceUs_.load();
    if (paceUs > 0 && station_->simulatedChip()) std::this_thread::sleep_for(std::chrono::microseconds(paceUs));
    if (snapshotClock_.elapsed() >= snapshotIntervalMs_) emitSnapshot();
}

void StationWorker::emitSnapshot() {
    pending_.reads = runReads_;
    pending_.elapsedS = runClock_.elapsed() / 1000.0;
    pending_.codes = station_->codes();
    pending_.voltagesV = station_->voltagesV();
    addSimulatorView(pending_);
    flushTraffic();
    emit snapshot(pending_);
    pending_.newReads.clear();
    pending_.newPhasesRad.clear();  // each snapshot carries only its own reads' phases
    pending_.map.reset();
    snapshotClock_.restart();
}

void StationWorker::align(double targetNm, const QString& method, const QString& sessionPath,
                          const SessionLabels& labels) {
    RunOutcome outcome;
    if (!station_) {
        outcome.error = "not connected";
        emit runFinished(outcome);
        return;
    }
    Station& station = *station_;
    station.clearAbort();
    abortRequestedAt_.store(-1);
    runReads_ = 0;
    runTargetNm_ = targetNm;
    pending_ = RunSnapshot{};
    runClock_.start();
    snapshotClock_.start();

    AlignmentRunOptions options;
    options.targetNm = targetNm;
    options.sessionPath = sessionPath.toStdString();
    options.labels = labels;
    options.profile = profile_ ? profileToJson(*profile_) : nlohmann::json();
    options.spectrumHalfWidthNm = spectrumHalfWidthNm(station, profile_);
    options.spectrumPoints = spectrumPoints(station, profile_);
    options.progress = [this](const AlignmentProgress& p) { observe(p); };
    bool faulted = false;
    qint64 returnedAtNs = -1;
    try {
        options.alignment.method = methodFromName(method.toStdString());
        options.alignment.fast.model.design = modelDesign_;
        const AlignmentRun run = runAlignment(station, options);
        returnedAtNs = runClock_.nsecsElapsed();
        outcome.ok = run.success;
        outcome.aborted = run.result.aborted;
        for (const HeaterLimit& l : run.limits) logLine(QString("Not aligned: %1").arg(QString::fromStdString(l.message())));
    } catch (const AlignmentAborted&) {
        outcome.aborted = true;  // between the method's end and the last sweep
    } catch (const DeviceError& e) {
        faulted = true;  // runAlignment has tried to set the heaters safe and recorded the error
        outcome.error = QString("%1 — %2").arg(QString::fromStdString(station.description()), e.what());
    } catch (const std::exception& e) {
        outcome.error = e.what();
    }
    emitSnapshot();
    if (outcome.aborted) {
        // An abort leaves the heaters in their known safe state, not at a half-way setting.
        try {
            station.clearAbort();
            station.safeState();
            const qint64 requested = abortRequestedAt_.load();
            if (requested >= 0) outcome.abortLatencyMs = runClock_.nsecsElapsed() / 1e6 - requested / 1e6;
            logLine(QString("Aborted: run returned %1 ms, heaters at 0 V %2 ms after the request")
                         .arg(returnedAtNs >= 0 && requested >= 0 ? (returnedAtNs - requested) / 1e6 : -1.0, 0, 'f', 1)
                         .arg(outcome.abortLatencyMs, 0, 'f', 1));
        } catch (const std::exception& e) {
            logLine(QString("could not set the heaters safe: %1").arg(e.what()));
        }
    }
    station.clearAbort();
    if (!faulted) {
        try {
            outcome.voltagesV = station.voltagesV();
        } catch (const std::exception&) {
        }
    }
    // The session as written (complete, or the journal if the run was cut off): what File > Open would show.
    for (const std::string& path : {options.sessionPath, journalPathFor(options.sessionPath)}) {
        try {
            outcome.session = loadSession(path);
            break;
        } catch (const std::exception&) {
        }
    }
    // A station that faulted is not trusted for another run: the user reconnects.
    if (faulted) releaseStation("device fault");
    flushTraffic();
    emit runFinished(outcome);
}

}  // namespace ringalign::ui
