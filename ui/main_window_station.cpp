// The window's station: what the Station box asks (a demo die, a random
// chip, the hardware, Disconnect) done through the worker, and what the
// worker says back (connected, disconnected, failed). Part of MainWindow.
#include "alignment_panel.hpp"
#include "heater_panel.hpp"
#include "heater_question.hpp"
#include "main_window.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"
#include "station_panel.hpp"
#include "status_panel.hpp"

namespace ringalign::ui {

void MainWindow::connectStationPanel() {
    connect(stationPanel_, &StationPanel::readPaceChanged, this, [this](int us) { worker_->setReadPaceUs(us); });
    connect(stationPanel_, &StationPanel::demoDieRequested, this, &MainWindow::connectDemoDie);
    connect(stationPanel_, &StationPanel::problem, this, &MainWindow::showError);
    connect(stationPanel_, &StationPanel::log, this, &MainWindow::logLine);
    connect(stationPanel_, &StationPanel::randomChipRequested, this, [this](quint64 seed) {
        if (running_ || busy_) return;
        busy_ = true;
        updateControls();
        const int pace = stationPanel_->readPaceUs();
        QMetaObject::invokeMethod(worker_, [w = worker_, seed, pace, p = stationPanel_->profile()] {
            w->setNextProfile(p);
            w->connectSimulator(QString(), seed, pace);
        });
    });
    connect(stationPanel_, &StationPanel::hardwareRequested, this, [this](const HardwareRequest& r) {
        busy_ = true;
        updateControls();
        setState("Connecting…", "#b8860b");
        QMetaObject::invokeMethod(worker_, [w = worker_, r, p = stationPanel_->profile()] {
            w->setNextProfile(p);
            w->connectHardware(r.boardPort, r.laserPort, r.laserModel, r.voltageLimitV, r.watchdogMs);
        });
    });
    connect(stationPanel_, &StationPanel::disconnectRequested, this, [this] {
        const HeaterChoice choice = askAboutHeaters(this, heaterVoltagesNow(), "Disconnect");
        if (choice == HeaterChoice::Cancel) return;
        const bool keep = choice == HeaterChoice::Keep;
        QMetaObject::invokeMethod(worker_, [w = worker_, keep] { w->disconnectStation(keep); });
    });
}

void MainWindow::connectDemoDie(const QString& die) {
    if (running_ || busy_) return;
    stationPanel_->chooseDie(die);
    busy_ = true;
    updateControls();
    setState("Connecting…", "#b8860b");
    const int pace = stationPanel_->readPaceUs();
    QMetaObject::invokeMethod(worker_, [w = worker_, die, pace, p = stationPanel_->profile()] {
        w->setNextProfile(p);
        w->connectSimulator(die, 0, pace);
    });
}

std::vector<double> MainWindow::heaterVoltagesNow() {
    std::vector<double> volts;
    QMetaObject::invokeMethod(worker_, [&] { volts = worker_->heaterVoltages(); }, Qt::BlockingQueuedConnection);
    return volts;
}

void MainWindow::onConnected(const StationInfo& info) {
    busy_ = false;
    station_ = info;
    runTargetNm_ = alignmentPanel_->targetNm();
    chip_ = info.chip;
    codes_.assign(static_cast<size_t>(info.ringCount), 0.0);
    setState(QString("Connected: %1").arg(info.description), "#2e7d32");
    setWindowTitle(QString("RingAlign — %1").arg(info.description));
    plots_->heaters()->setRange(info.ringCount, info.voltageLimitV, info.vMaxV);  // the limit in force, as the station says
    if (!info.codes.empty()) codes_ = info.codes;  // a board keeps what it held
    std::vector<double> volts;
    for (double c : codes_) volts.push_back(c * info.vMaxV / info.codeMax);
    shownVoltagesV_ = volts;
    plots_->heaters()->setVoltages(volts);
    heaterPanel_->setStation(info.ringCount, info.codeMax, info.vMaxV, info.voltageLimitV);
    heaterPanel_->showCodes(codes_);
    if (!info.connectNote.isEmpty()) {
        statusPanel_->setError(info.connectNote);
        logLine(info.connectNote);
    }
    if (!info.chip && info.vMaxV > 0) stationPanel_->setDacFullScaleV(info.vMaxV);  // this board's DAC full scale
    plots_->convergence()->setReadingUnit(info.readingUnit);
    plots_->convergence()->showPhaseError(info.chip.has_value());
    plots_->setRingCount(info.ringCount);
    worker_->setMapRings(plots_->mapRingX(), plots_->mapRingY());
    resetRunPlots();
    plots_->spectrum()->clearSpectra();
    requestView();
    updateControls();
    plots_->replotAll();
    emit stationConnected(true);
    // What a simulated chip looks like before anything is tuned (on hardware a
    // sweep takes a while: the user asks for it with "Measure spectrum").
    if (!info.chip) return;
    busy_ = true;
    updateControls();
    const double center = alignmentPanel_->targetNm();
    QMetaObject::invokeMethod(worker_, [w = worker_, center] { w->measureSpectrum(center); });
}

void MainWindow::onDisconnected(const QString& reason) {
    busy_ = measuring_ = false;
    running_ = false;
    station_ = StationInfo{};
    heaterPanel_->setStation(0, 0, 0, 0);
    setState(reason.isEmpty() ? "Disconnected" : "Disconnected: " + reason, "#777777");
    setWindowTitle("RingAlign");
    updateControls();
}

void MainWindow::onFailed(const QString& what) {
    busy_ = measuring_ = false;
    showError(what);
    setState(station_.connected ? QString("Connected: %1").arg(station_.description) : "Disconnected",
             station_.connected ? "#2e7d32" : "#777777");
    updateControls();
    if (!station_.connected) emit stationConnected(false);
}

}  // namespace ringalign::ui
