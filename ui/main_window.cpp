#include "main_window.hpp"

#include <QAction>
#include <QApplication>
#include <QCheckBox>
#include <QCloseEvent>
#include <QComboBox>
#include <QDateTime>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QFontDatabase>
#include <QFontMetrics>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QLabel>
#include <QLocale>
#include <QMenu>
#include <QMenuBar>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QScrollBar>
#include <QSettings>
#include <QSpinBox>
#include <QSplitter>
#include <QStandardPaths>
#include <QStatusBar>
#include <QVBoxLayout>
#include <cmath>

#include "alignment_panel.hpp"
#include "chip.hpp"
#include "detuning_map.hpp"
#include "filter_design.hpp"
#include "hardware_station.hpp"
#include "heater_question.hpp"
#include "heater_panel.hpp"
#include "hold_charts.hpp"
#include "laser.hpp"
#include "metrics.hpp"
#include "log_file.hpp"
#include "plot_export.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"
#include "profile_picker.hpp"
#include "sample_panel.hpp"
#include "station_panel.hpp"
#include "status_panel.hpp"
#include "session_controller.hpp"
#include "station_worker.hpp"
#include "transport.hpp"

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
    connect(worker_, &StationWorker::traffic, this, &MainWindow::onTraffic);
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

    logPane_ = new QPlainTextEdit;
    logPane_->setObjectName("logPane");
    logPane_->setReadOnly(true);
    logPane_->setMaximumBlockCount(5000);
    logPane_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    trafficCheck_ = new QCheckBox("Show device traffic");
    trafficCheck_->setObjectName("trafficCheck");
    trafficCheck_->setToolTip("List every line sent to and received from the board and the laser "
                              "(> sent, < received; long lines cut at 160 characters)");
    connect(trafficCheck_, &QCheckBox::toggled, this, [this](bool shown) { worker_->setTrafficShown(shown); });
    auto* logDock = new QDockWidget("Log", this);
    logDock->setObjectName("logDock");
    logDock->setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    logDock->setWidget(logPane_);
    // The checkbox rides in the dock's title bar: the pane keeps every row it had.
    auto* logTitle = new QWidget;
    auto* logTitleRow = new QHBoxLayout(logTitle);
    logTitleRow->setContentsMargins(4, 1, 4, 1);
    logTitleRow->addWidget(new QLabel("Log"));
    logTitleRow->addStretch(1);
    logTitleRow->addWidget(trafficCheck_);
    logDock->setTitleBarWidget(logTitle);
    addDockWidget(Qt::BottomDockWidgetArea, logDock);
    // at least eight lines, about ten to start: a run's stages and a fault's context fit without scrolling
    const int logLineHeight = QFontMetrics(logPane_->font()).lineSpacing();
    logPane_->setMinimumHeight(logLineHeight * 8 + 12);
    resizeDocks({logDock}, {logLineHeight * 10 + 12}, Qt::Vertical);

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

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    sessions_->addFileActions(file);
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
    buildRunMenus();
    buildPlotsMenu();
    QMenu* help = menuBar()->addMenu("&Help");
    help->addAction("&About RingAlign", this, [this] {
        QMessageBox::about(this, "About RingAlign",
                           "RingAlign: automatic resonance alignment of high-order microring filters, "
                           "after Mak et al., IEEE JQE 2015.");
    });
}

void MainWindow::buildPlotsMenu() {
    QMenu* plots = menuBar()->addMenu("&Plots");
    plots_->addResetAction(plots);
    QAction* figuresAction = plots->addAction("Save &figures…", this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, "Save figures (PNG, SVG, PDF of every plot) in");
        if (!dir.isEmpty()) saveFigures(dir);
    });
    figuresAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_F));
    plots->addSeparator();
    plots_->addPlotMenus(plots);
}

QStringList MainWindow::saveFigures(const QString& dir) {
    // Named after the session file when there is one: the figures of run-20261213-071026 stay together.
    const QString file = sessions_->currentFile();
    const QString stem = file.isEmpty() ? QString("ringalign") : QFileInfo(file).completeBaseName();
    try {
        const QStringList written = ui::saveFigures(plots_->figures(), dir, stem);
        logLine(QString("Saved %1 figures to %2 (%3-*.png, .svg, .pdf)").arg(written.size()).arg(dir, stem));
        return written;
    } catch (const std::exception& e) {
        showError(QString("cannot save figures: %1").arg(e.what()));
        return {};
    }
}

// ---------------------------------------------------------------- settings

void MainWindow::loadSettings() {
    QSettings settings;
    stationPanel_->loadSettings(settings);
    trafficCheck_->setChecked(settings.value("log/showTraffic", true).toBool());
    worker_->setTrafficShown(trafficCheck_->isChecked());
    alignmentPanel_->loadSettings(settings);
    plots_->spectrum()->setReferenceNm(alignmentPanel_->targetNm());
    if (!restoreGeometry(settings.value("window/geometry").toByteArray())) resize(1500, 940);
    restoreState(settings.value("window/state").toByteArray());
}

void MainWindow::saveSettings() const {
    QSettings settings;
    stationPanel_->saveSettings(settings);
    settings.setValue("log/showTraffic", trafficCheck_->isChecked());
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

std::vector<double> MainWindow::heaterVoltagesNow() {
    std::vector<double> volts;
    QMetaObject::invokeMethod(worker_, [&] { volts = worker_->heaterVoltages(); }, Qt::BlockingQueuedConnection);
    return volts;
}

// ---------------------------------------------------------------- actions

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

void MainWindow::logLine(const QString& line) {
    const QDateTime now = QDateTime::currentDateTime();
    logPane_->appendPlainText(now.toString("HH:mm:ss.zzz  ") + line);
    writeLogFile(now.toString("yyyy-MM-dd HH:mm:ss.zzz  ") + line);  // the file outlives the day: with the date
}

void MainWindow::onTraffic(const QStringList& lines) {
    // One append per batch: a run's thousands of round trips never flood the event loop.
    ++trafficBatches_;
    trafficLines_ += lines.size();
    if (!trafficCheck_->isChecked()) return;
    const QString text = lines.join('\n');
    logPane_->appendPlainText(text);
    writeLogFile(text);
}

void MainWindow::showError(const QString& what) {
    // One line in the status and the log: a fault never opens a dialog.
    statusPanel_->setError(what);
    logLine("ERROR: " + what);
    statusBar()->showMessage(what, 10000);
}

// ---------------------------------------------------------------- worker events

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

void MainWindow::resetRunPlots() {
    plots_->clearReads();
    // The spectrum before the run stays, dimmed, for comparison.
    if (!plots_->spectrum()->currentSpectrum().empty()) plots_->spectrum()->setInitialSpectrum(plots_->spectrum()->currentSpectrum());
    plots_->spectrum()->setReferenceNm(running_ ? runTargetNm_ : alignmentPanel_->targetNm());
    statusPanel_->clearProgress();
}

void MainWindow::requestView(const std::vector<std::vector<double>>& readCodes) {
    ViewRequest request;
    request.serial = ++viewSerial_;  // an answer to an older request is no longer drawn
    request.chip = chip_;
    request.designModel = !chip_ && station_.connected;
    // during a run the snapshots carry the map (StationWorker::setMapRings); the worker is busy until it ends
    if (running_ || (!request.chip && !request.designModel)) return;
    request.targetNm = alignmentPanel_->targetNm();
    request.codes = codes_;
    request.ringX = plots_->mapRingX();
    request.ringY = plots_->mapRingY();
    request.phasesTargetNm = runTargetNm_;
    request.readCodes = readCodes;
    QMetaObject::invokeMethod(worker_, [w = worker_, request] { w->computeView(request); });
}

void MainWindow::onViewComputed(const ViewResult& view) {
    // a newer request is on its way, or a run started since (its snapshots draw now)
    if (view.serial != viewSerial_ || running_) return;
    if (!view.error.isEmpty()) logLine(QString("No map or phases shown: %1").arg(view.error));
    if (!view.phasesRad.empty() || !shownReads_.empty()) {  // the shown session's reads, with their phases if any
        plots_->clearReads();
        plots_->appendReads(shownReads_, view.phasesRad);
    }
    shownReads_.clear();
    if (view.map) plots_->showMap(*view.map, view.mapAlignedPower, view.mapRingX, view.mapRingY, view.note);
    else if (!view.note.isEmpty() && plots_->mapRingsDiffer()) plots_->map()->setNote(view.note);
    plots_->map()->replot();
    plots_->convergence()->replot();
    emit viewShown();
}

void MainWindow::showSession(const Session& session) {
    samplePanel_->setSessionShown(true);
    SessionResult result;  // a loaded session's was checked by sessionFromJson; a run's is core's own
    try {
        result = sessionResult(session);
    } catch (const std::exception& e) {
        logLine(QString("Session result unreadable (%1): codes and figures not shown").arg(e.what()));
    }
    // The plots as they were at the session's end.
    if (std::isfinite(session.targetNm)) runTargetNm_ = session.targetNm;
    plots_->spectrum()->setInitialSpectrum(session.spectrumBefore);
    plots_->spectrum()->setCurrentSpectrum(session.spectrumAfter.empty() ? session.spectrumBefore : session.spectrumAfter);
    if (std::isfinite(session.targetNm)) plots_->spectrum()->setReferenceNm(session.targetNm);
    chip_.reset();
    if (session.chip.is_object()) {
        try {
            chip_ = chipFromJson(session.chip.dump(), "session chip");
        } catch (const std::exception& e) {
            logLine(QString("Session chip unreadable (%1): no phases shown").arg(e.what()));
        }
    }
    const int rings = chip_ ? chip_->ringCount()
                            : (session.reads.empty() ? station_.ringCount
                                                     : static_cast<int>(session.reads.back().codes.size()));
    if (rings >= 2) plots_->setRingCount(rings, true);
    plots_->convergence()->showPhaseError(chip_.has_value());
    shownReads_.clear();
    std::vector<std::vector<double>> readCodes;  // their phases come from the worker (onViewComputed)
    for (const SessionRead& r : session.reads) {
        shownReads_.push_back({r.stage, r.codes, r.reading});
        if (chip_) readCodes.push_back(r.codes);
    }
    if (readCodes.empty() || running_) {  // no phases to wait for: the reads now
        plots_->clearReads();
        plots_->appendReads(shownReads_, {});
        shownReads_.clear();
    }  // else the plots keep what they show (a run's end: the same reads) until the phases come
    if (!session.reads.empty()) codes_ = session.reads.back().codes;
    if (!result.codes.empty()) codes_ = result.codes;
    if (chip_) {
        plots_->heaters()->setRange(rings, chip_->voltageLimitV, chip_->vMax);
        std::vector<double> volts;
        for (double c : codes_) volts.push_back(chip_->vMax * c / chip_->codeMax());
        plots_->heaters()->setVoltages(volts);
    } else if (!result.voltagesV.empty()) {
        plots_->heaters()->setVoltages(result.voltagesV);
    }
    requestView(readCodes);

    statusPanel_->showSession(session, result);
    plots_->replotAll();
}

}  // namespace ringalign::ui
