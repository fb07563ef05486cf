#include "main_window.hpp"

#include <QCloseEvent>
#include <QDockWidget>
#include <QLocale>
#include <QSettings>
#include <QStatusBar>
#include <QVBoxLayout>
#include <cmath>

#include "alignment_panel.hpp"
#include "heater_panel.hpp"
#include "heater_question.hpp"
#include "log_dock.hpp"
#include "log_file.hpp"
#include "metrics.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"
#include "sample_panel.hpp"
#include "session_controller.hpp"
#include "station_panel.hpp"
#include "station_worker.hpp"
#include "status_panel.hpp"

// Q_INIT_RESOURCE may not be used inside a namespace; the .qrc lives in a static library.
static void initRingAlignResources() { Q_INIT_RESOURCE(ringalign); }

namespace ringalign::ui {
MainWindow::MainWindow(QWidget* parent) : QMainWindow(parent) {
    qRegisterMetaType<StationInfo>();
    qRegisterMetaType<RunSnapshot>();
    qRegisterMetaType<RunOutcome>();
    qRegisterMetaType<HoldTrace>();
    qRegisterMetaType<HoldOutcome>();
    qRegisterMetaType<HeaterSetting>();
    qRegisterMetaType<Spectrum>();
    qRegisterMetaType<ViewRequest>();
    qRegisterMetaType<ViewResult>();
    qRegisterMetaType<std::vector<double>>();
    initRingAlignResources();
    setObjectName("mainWindow");
    // Wavelengths like 1550.600 must never show a group separator ("1,550.6") on any axis.
    QLocale numbers(QLocale::C);
    numbers.setNumberOptions(QLocale::OmitGroupSeparator);
    QLocale::setDefault(numbers);
    setWindowTitle("RingAlign");
    setWindowIcon(QIcon(":/ringalign/ringalign.svg"));

    worker_ = new StationWorker;
    worker_->moveToThread(&workerThread_);
    connect(worker_, &StationWorker::connected, this, &MainWindow::onConnected);
    connect(worker_, &StationWorker::disconnected, this, &MainWindow::onDisconnected);
    connect(worker_, &StationWorker::snapshot, this, &MainWindow::onSnapshot);
    connect(worker_, &StationWorker::runFinished, this, &MainWindow::onRunFinished);
    connect(worker_, &StationWorker::holdProgress, this, &MainWindow::onHoldProgress);
    connect(worker_, &StationWorker::holdFinished, this, &MainWindow::onHoldFinished);
    connect(worker_, &StationWorker::spectrumMeasured, this, &MainWindow::onSpectrum);
    connect(worker_, &StationWorker::spectrumProgress, this, [this](const Spectrum& partial, int total) {
        plots_->spectrum()->setCurrentSpectrum(partial);  // the sweep drawn as it comes in, on its whole span
        if (partial.size() >= 2 && static_cast<int>(partial.size()) < total)
            plots_->spectrum()->setAxisScale(QwtPlot::xBottom, partial.wavelengthNm.front(),
                                        partial.wavelengthNm.front() + (partial.wavelengthNm[1] - partial.wavelengthNm[0]) * (total - 1));
        statusPanel_->setStage(QString("spectrum: %1 of %2 points").arg(partial.size()).arg(total));
        plots_->spectrum()->replot();
    });
    connect(worker_, &StationWorker::failed, this, &MainWindow::onFailed);
    connect(worker_, &StationWorker::viewComputed, this, &MainWindow::onViewComputed);
    connect(worker_, &StationWorker::log, this, &MainWindow::logLine);
    connect(worker_, &StationWorker::traffic, this, [this](const QStringList& lines) { logDock_->logTraffic(lines); });
    workerThread_.setObjectName("station");
    workerThread_.start();

    plots_ = new PlotDeck;
    setCentralWidget(plots_);
    sessions_ = new SessionController(this, plots_->spectrum());
    connect(sessions_, &SessionController::shown, this, &MainWindow::showSession);
    connect(sessions_, &SessionController::applyCodesRequested, this, &MainWindow::applyCodesFromSession);
    connect(sessions_, &SessionController::problem, this, &MainWindow::showError);
    connect(sessions_, &SessionController::log, this, &MainWindow::logLine);
    connect(plots_, &PlotDeck::mapRingsChanged, this, [this](int x, int y) {
        worker_->setMapRings(x, y);
        requestView();
        plots_->map()->replot();
    });
    buildHoldDock();  // before the controls dock, as the window always laid them out
    auto* controlsDock = new QDockWidget("Station and alignment", this);
    controlsDock->setObjectName("controlsDock");
    controlsDock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    controlsDock->setWidget(buildControls());
    addDockWidget(Qt::LeftDockWidgetArea, controlsDock);
    buildHeaterDock();

    logDock_ = new LogDock(this);
    connect(logDock_, &LogDock::trafficShownChanged, this, [this](bool shown) { worker_->setTrafficShown(shown); });
    addDockWidget(Qt::BottomDockWidgetArea, logDock_);
    resizeDocks({logDock_}, {logDock_->startHeight()}, Qt::Vertical);

    buildMenus();
    loadSettings();
    stationPanel_->refreshPorts();
    setState("Disconnected", "#777777");
    updateControls();
    logLine("RingAlign ready. Pick a die on the demo wafer or a hardware port, then Connect.");
    const QString logProblem = openDefaultLogFile();
    if (logProblem.isEmpty())
        logLine(QString("Log file: %1").arg(logFilePath()));
    else
        logLine(QString("no log file: %1").arg(logProblem));
    // A journal left behind is a run that was cut off (crash, power loss): say where it is.
    for (const QString& journal : SessionController::unfinishedRuns())
        logLine(QString("Unfinished run found: %1 (File > Open session recovers it)").arg(journal));
}

MainWindow::~MainWindow() {
    worker_->requestAbort();
    // The worker leaves the heaters safe (or as they are, if asked at close) before the thread stops.
    QMetaObject::invokeMethod(
        worker_, [w = worker_, keep = keepHeatersOnClose_] { w->disconnectStation(keep); },
        Qt::BlockingQueuedConnection);
    workerThread_.quit();
    workerThread_.wait();
    delete worker_;
}

// ---------------------------------------------------------------- layout

QWidget* MainWindow::buildControls() {
    auto* panel = new QWidget;
    auto* layout = new QVBoxLayout(panel);

    stationPanel_ = new StationPanel;
    layout->addWidget(stationPanel_, 1);

    alignmentPanel_ = new AlignmentPanel;
    layout->addWidget(alignmentPanel_);

    samplePanel_ = new SamplePanel;
    connect(samplePanel_, &SamplePanel::relabelSession, sessions_, &SessionController::relabel);
    layout->addWidget(samplePanel_);

    statusPanel_ = new StatusPanel;
    layout->addWidget(statusPanel_);

    connectStationPanel();
    connect(alignmentPanel_, &AlignmentPanel::alignRequested, this, &MainWindow::startAlignment);
    connect(alignmentPanel_, &AlignmentPanel::abortRequested, this, &MainWindow::abortAlignment);
    connect(alignmentPanel_, &AlignmentPanel::holdRequested, this, &MainWindow::startHold);
    connect(alignmentPanel_, &AlignmentPanel::measureRequested, this, [this] {
        if (!station_.connected || running_ || busy_) return;
        busy_ = measuring_ = true;
        updateControls();
        const double center = alignmentPanel_->targetNm();
        plots_->spectrum()->setReferenceNm(center);
        QMetaObject::invokeMethod(worker_, [w = worker_, center] { w->measureSpectrum(center); });
    });
    connect(alignmentPanel_, &AlignmentPanel::targetChanged, this, [this](double nm) {
        if (!running_) plots_->spectrum()->setReferenceNm(nm);
        if (!running_ && !codes_.empty()) requestView();
        plots_->spectrum()->replot();
        plots_->map()->replot();
    });
    return panel;
}

// ---------------------------------------------------------------- settings

void MainWindow::loadSettings() {
    QSettings settings;
    stationPanel_->loadSettings(settings);
    logDock_->loadSettings(settings);
    worker_->setTrafficShown(logDock_->trafficShown());
    alignmentPanel_->loadSettings(settings);
    plots_->spectrum()->setReferenceNm(alignmentPanel_->targetNm());
    if (!restoreGeometry(settings.value("window/geometry").toByteArray())) resize(1500, 940);
    restoreState(settings.value("window/state").toByteArray());
}

void MainWindow::saveSettings() const {
    QSettings settings;
    stationPanel_->saveSettings(settings);
    logDock_->saveSettings(settings);
    alignmentPanel_->saveSettings(settings);
    settings.setValue("window/geometry", saveGeometry());
    settings.setValue("window/state", saveState());
}

void MainWindow::closeEvent(QCloseEvent* event) {
    if (running_) {
        worker_->requestAbort();  // an aborted run leaves the heaters at 0 V
    } else if (station_.connected) {
        const HeaterChoice choice = askAboutHeaters(this, heaterVoltagesNow(), "Close");
        if (choice == HeaterChoice::Cancel) {
            event->ignore();
            return;
        }
        keepHeatersOnClose_ = choice == HeaterChoice::Keep;
    }
    saveSettings();
    event->accept();
}

// ---------------------------------------------------------------- actions

void MainWindow::setTargetNm(double nm) { alignmentPanel_->setTargetNm(nm); }
void MainWindow::setMethod(const QString& method) { alignmentPanel_->setMethod(method); }

void MainWindow::startAlignment() {
    if (!station_.connected || running_ || busy_) return;
    runTargetNm_ = alignmentPanel_->targetNm();
    const QString method = alignmentPanel_->method();
    running_ = true;
    snapshotsApplied_ = 0;
    lastAbortLatencyMs_ = -1;
    statusPanel_->startRun("running…");
    resetRunPlots();
    updateControls();
    setState(QString("Aligning: %1").arg(station_.description), "#b8860b");
    lastJournal_ = SessionController::journalPathForNewRun();
    logLine(QString("Align to %1 nm with the %2 method (journal %3)").arg(runTargetNm_, 0, 'f', 3).arg(method, lastJournal_));
    const double target = runTargetNm_;
    const QString journal = lastJournal_;
    const SessionLabels labels = samplePanel_->labels();
    QMetaObject::invokeMethod(worker_, [w = worker_, target, method, journal, labels] {
        w->align(target, method, journal, labels);
    });
}

void MainWindow::abortAlignment() {
    if (!running_ && !measuring_) return;
    worker_->requestAbort();
    logLine("Abort requested");
    statusPanel_->setStage("aborting…");
}

bool MainWindow::openSession(const QString& path) { return sessions_->open(path); }
bool MainWindow::saveSession(const QString& path) { return sessions_->save(path); }
bool MainWindow::exportSpectraCsv(const QString& path) { return sessions_->exportSpectraCsv(path); }
bool MainWindow::exportSessionHdf5(const QString& path) { return sessions_->exportHdf5(path); }
void MainWindow::relabelSession(const SessionLabels& labels) { sessions_->relabel(labels); }
const std::optional<Session>& MainWindow::lastSession() const { return sessions_->session(); }

// ---------------------------------------------------------------- status

QString MainWindow::statusError() const { return statusPanel_->error(); }

void MainWindow::setState(const QString& text, const QString& color) { stationPanel_->setState(text, color); }

void MainWindow::updateControls() {
    const bool idle = !running_ && !busy_;
    stationPanel_->setIdle(idle, station_.connected);
    alignmentPanel_->setState(station_.connected, idle, running_, running_ || measuring_);
    heaterPanel_->setEnabled(idle && station_.connected);  // never while a run or hold drives them
}

void MainWindow::logLine(const QString& line) { logDock_->logLine(line); }
int MainWindow::trafficBatches() const { return logDock_->trafficBatches(); }
long MainWindow::trafficLines() const { return logDock_->trafficLines(); }

void MainWindow::showError(const QString& what) {
    // One line in the status and the log: a fault never opens a dialog.
    statusPanel_->setError(what);
    logLine("ERROR: " + what);
    statusBar()->showMessage(what, 10000);
}

// ---------------------------------------------------------------- worker events

void MainWindow::onSpectrum(const Spectrum& spectrum, const std::vector<double>& voltagesV) {
    busy_ = measuring_ = false;
    plots_->spectrum()->setInitialSpectrum(Spectrum{});
    plots_->spectrum()->setCurrentSpectrum(spectrum);
    plots_->spectrum()->setReferenceNm(alignmentPanel_->targetNm());
    if (!voltagesV.empty()) plots_->heaters()->setVoltages(voltagesV);
    const PassbandMetrics m = measurePassband(spectrum, alignmentPanel_->targetNm());
    logLine(QString("Spectrum %1–%2 nm, %3 points: peak drop %4 at %5")
                .arg(spectrum.wavelengthNm.front(), 0, 'f', 2)
                .arg(spectrum.wavelengthNm.back(), 0, 'f', 2)
                .arg(spectrum.size())
                .arg(formatFigure(m.insertionLossDb, 2, "dB"), formatFigure(m.centerNm, 3, "nm")));
    plots_->spectrum()->replot();
    plots_->heaters()->replot();
    updateControls();
    emit spectrumShown();
}

void MainWindow::onSnapshot(const RunSnapshot& snapshot) {
    if (!running_) return;
    ++snapshotsApplied_;
    applySnapshot(snapshot);
    plots_->replotAll();
}

void MainWindow::applySnapshot(const RunSnapshot& snapshot) {
    // The physics (phases, live spectrum, map) came computed from the worker: here it is only drawn.
    plots_->appendReads(snapshot.newReads, snapshot.newPhasesRad);
    if (!snapshot.codes.empty()) codes_ = snapshot.codes;
    if (!snapshot.voltagesV.empty()) plots_->heaters()->setVoltages(snapshot.voltagesV);
    // The simulator's true spectrum now; hardware cannot sweep the laser mid-run.
    if (!snapshot.liveSpectrum.empty()) plots_->spectrum()->setCurrentSpectrum(snapshot.liveSpectrum);
    if (snapshot.map)
        plots_->showMap(*snapshot.map, snapshot.mapAlignedPower, snapshot.mapRingX, snapshot.mapRingY, snapshot.mapNote);
    statusPanel_->setProgress(snapshot.stage, snapshot.reads, snapshot.elapsedS);
}

void MainWindow::repaintPlots() { plots_->repaintAll(); }
SpectrumPlot* MainWindow::spectrumPlot() const { return plots_->spectrum(); }
DetuningMapPlot* MainWindow::mapPlot() const { return plots_->map(); }
HeaterPlot* MainWindow::heaterPlot() const { return plots_->heaters(); }
ConvergencePlot* MainWindow::convergencePlot() const { return plots_->convergence(); }

void MainWindow::onRunFinished(const RunOutcome& outcome) {
    running_ = false;
    sessions_->setRunSession(outcome.session);
    showSession(outcome.session);
    if (!outcome.voltagesV.empty()) {
        plots_->heaters()->setVoltages(outcome.voltagesV);
        heaterPanel_->showVoltages(outcome.voltagesV);
    }
    lastAbortLatencyMs_ = outcome.abortLatencyMs;
    if (outcome.aborted) {
        statusPanel_->setResult("aborted; heaters safe (0 V)");
        logLine("Run aborted; heaters set to their safe state");
    } else if (!outcome.error.isEmpty()) {
        statusPanel_->setResult("failed; session so far kept");
        showError(outcome.error);
    }
    if (station_.connected) setState(QString("Connected: %1").arg(station_.description), "#2e7d32");
    if (!outcome.error.isEmpty() && !station_.connected) setState("Fault: " + outcome.error, "#b00020");
    logLine(QString("Run journaled to %1").arg(lastJournal_));
    updateControls();
    plots_->replotAll();
    emit alignmentFinished(outcome.ok);
}

// ---------------------------------------------------------------- plots

}  // namespace ringalign::ui
