// The window's panels on their own: the Status box shows a session's end as
// the window would (aligned, not aligned, cut off, its figures and error);
// the Alignment box asks for a run, an abort, a sweep or a hold only when its
// state allows, says a typed target, and keeps target and method; the plot
// deck draws reads and the trajectory of the chosen ring pair, draws a map
// only for the pair it shows, and resets every view from its menu; the
// session controller opens, relabels, saves and exports the shown session,
// keeps the recent files and refuses what it cannot do with a reason; the log
// dock stamps lines and shows device traffic only while asked to;
// the Station box asks for what its controls say (a die, a random chip, the
// hardware with a watchdog the board accepts) and keeps it between launches.
#include <QtTest>
#include <QLabel>
#include <QLineEdit>
#include <QMenu>
#include <QCheckBox>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QDir>
#include <QFile>
#include <QStandardPaths>
#include <QTemporaryDir>
#include <QSettings>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTabWidget>

#include "alignment_panel.hpp"
#include "gui_test_support.hpp"
#include "log_dock.hpp"
#include "plot_deck.hpp"
#include "session_controller.hpp"
#include "plots.hpp"
#include "station_panel.hpp"
#include "status_panel.hpp"

using namespace ringalign;
using namespace ringalign::ui;

namespace {

QString text(QWidget& panel, const char* name) { return panel.findChild<QLabel*>(name)->text(); }

Session finishedSession(bool success) {
    Session s;
    s.complete = true;
    s.result = {{"success", success}};
    s.reads.push_back({"coarse", {0.1, 0.2}, {1, 2}, 0.25});
    s.reads.push_back({"polish", {0.3, 0.2}, {2, 3}, 1.5});
    s.metricsAfter.insertionLossDb = 1.234;
    s.metricsAfter.rippleDb = 0.21;
    s.metricsAfter.centerNm = 1550.6012;
    s.metricsAfter.bw1dbNm = std::nan("");
    return s;
}

// As the window does: the result parsed once, then shown.
void show(StatusPanel& status, const Session& s) { status.showSession(s, sessionResult(s)); }

}  // namespace

class PanelsTest : public QObject {
    Q_OBJECT
private slots:
    void statusShowsASessionsEnd() {
        StatusPanel status;
        show(status, finishedSession(true));
        QCOMPARE(text(status, "resultLabel"), QString("aligned"));
        QCOMPARE(text(status, "stageLabel"), QString("polish"));
        QCOMPARE(text(status, "readsLabel"), QString("2"));
        QCOMPARE(text(status, "elapsedLabel"), QString("1.50 s"));
        QCOMPARE(text(status, "passbandLabel"), QString("IL 1.23 dB, ripple 0.21 dB"));
        QCOMPARE(text(status, "centreLabel"), QString("1550.601 nm"));
        QCOMPARE(text(status, "bandLabel"), QString::fromUtf8("—"));  // not measurable: a dash, never "nan"
        QVERIFY(status.error().isEmpty());

        show(status, finishedSession(false));
        QCOMPARE(text(status, "resultLabel"), QString("not aligned"));
        Session limited = finishedSession(false);
        limited.result["limits"] = {{{"ring", 3}, {"limit_v", 2.0}, {"full_fsr_v", 2.613}, {"at", "limit"}}};
        show(status, limited);
        QCOMPARE(text(status, "resultLabel"), QString("not aligned: 2.00 V limit (ring 3 needs up to 2.61 V)"));
        Session journal = finishedSession(true);
        journal.complete = false;  // a journal: cut off, whatever its header says
        journal.result["error"] = "board: no reply";
        show(status, journal);
        QCOMPARE(text(status, "resultLabel"), QString("cut off"));
        QCOMPARE(status.error(), QString("board: no reply"));

        status.startRun("running…");
        QVERIFY(status.error().isEmpty());
        QCOMPARE(text(status, "centreLabel"), QString::fromUtf8("—"));
        status.setProgress("", 12, 0.5);
        QCOMPARE(text(status, "stageLabel"), QString::fromUtf8("—"));
        QCOMPARE(text(status, "readsLabel"), QString("12"));
        status.clearProgress();
        QCOMPARE(text(status, "elapsedLabel"), QString("0 s"));
    }

    void stationAsksForWhatItsControlsSay() {
        StationPanel station;
        QSignalSpy die(&station, &StationPanel::demoDieRequested);
        QSignalSpy random(&station, &StationPanel::randomChipRequested);
        QSignalSpy hardware(&station, &StationPanel::hardwareRequested);
        station.chooseDie("C");
        QTest::mouseClick(station.connectButton(), Qt::LeftButton);
        QCOMPARE(die.count(), 1);
        QCOMPARE(die.at(0).at(0).toString(), QString("C"));
        station.findChild<QSpinBox*>("seedSpin")->setValue(77);
        QTest::mouseClick(station.findChild<QPushButton*>("randomChipButton"), Qt::LeftButton);
        QCOMPARE(random.count(), 1);
        QCOMPARE(random.at(0).at(0).toULongLong(), 77ull);

        station.findChild<QTabWidget*>("stationTabs")->setCurrentIndex(1);
        station.findChild<QComboBox*>("boardPort")->setCurrentText("  /tmp/board-link ");
        station.findChild<QComboBox*>("laserPort")->setCurrentText("/tmp/laser-link");
        auto* watchdog = station.findChild<QSpinBox*>("watchdogSpin");
        watchdog->setValue(20);  // under what the board accepts: Connect asks for 50 ms
        QTest::mouseClick(station.connectButton(), Qt::LeftButton);
        QCOMPARE(hardware.count(), 1);
        const HardwareRequest r = station.hardwareRequest();
        QCOMPARE(r.boardPort, QString("/tmp/board-link"));
        QCOMPARE(r.laserPort, QString("/tmp/laser-link"));
        QCOMPARE(r.watchdogMs, 50);
        watchdog->setValue(0);
        QCOMPARE(station.hardwareRequest().watchdogMs, 0);  // off stays off

        station.setIdle(false, true);
        QVERIFY(!station.connectButton()->isEnabled() && !station.disconnectButton()->isEnabled());
        station.setIdle(true, false);
        QVERIFY(station.connectButton()->isEnabled() && !station.disconnectButton()->isEnabled());

        QSettings settings;
        station.saveSettings(settings);
        StationPanel again;
        again.loadSettings(settings);
        QCOMPARE(again.hardwareRequest().boardPort, QString("/tmp/board-link"));
        QCOMPARE(again.findChild<QTabWidget*>("stationTabs")->currentIndex(), 1);
    }

    void alignmentAsksOnlyWhatItsStateAllows() {
        AlignmentPanel panel;
        panel.show();  // key clicks go to a shown widget
        QSignalSpy align(&panel, &AlignmentPanel::alignRequested);
        QSignalSpy abort(&panel, &AlignmentPanel::abortRequested);
        QSignalSpy measure(&panel, &AlignmentPanel::measureRequested);
        QSignalSpy hold(&panel, &AlignmentPanel::holdRequested);
        QSignalSpy target(&panel, &AlignmentPanel::targetChanged);
        auto clickAll = [&] {
            for (QPushButton* b : {panel.alignButton(), panel.abortButton(), panel.measureButton(), panel.holdButton()})
                QTest::mouseClick(b, Qt::LeftButton);
        };
        auto counts = [&] { return QList<int>{align.count(), abort.count(), measure.count(), hold.count()}; };

        panel.setState(false, true, false, false);  // no station: nothing to run, nothing to abort
        clickAll();
        QCOMPARE(counts(), (QList<int>{0, 0, 0, 0}));
        panel.setState(true, true, false, false);  // connected and idle: run, sweep, hold; no abort
        clickAll();
        QCOMPARE(counts(), (QList<int>{1, 0, 1, 1}));
        panel.setState(true, false, true, true);  // a run: only Abort; the target stays as the run took it
        clickAll();
        QCOMPARE(counts(), (QList<int>{1, 1, 1, 1}));
        QVERIFY(!panel.findChild<QDoubleSpinBox*>("targetSpin")->isEnabled());
        QVERIFY(!panel.findChild<QComboBox*>("methodCombo")->isEnabled());
        panel.setState(true, false, false, true);  // a sweep: Abort stops it, the target may change
        QVERIFY(panel.abortButton()->isEnabled() && !panel.alignButton()->isEnabled());
        QVERIFY(panel.findChild<QDoubleSpinBox*>("targetSpin")->isEnabled());

        auto* spin = panel.findChild<QDoubleSpinBox*>("targetSpin");
        spin->selectAll();
        QTest::keyClicks(spin, "1551.250");
        QTest::keyClick(spin, Qt::Key_Enter);
        QVERIFY(target.count() >= 1);
        QCOMPARE(target.last().at(0).toDouble(), 1551.25);
        QCOMPARE(panel.targetNm(), 1551.25);
        panel.setMethod("paper");
        QCOMPARE(panel.method(), QString("paper"));
        panel.setMethod("no such method");
        QCOMPARE(panel.method(), QString("paper"));
        panel.findChild<QLineEdit*>("driftEdit")->setText("  sine:0.5:20 ");
        panel.findChild<QDoubleSpinBox*>("holdSecondsSpin")->setValue(12.5);
        QCOMPARE(panel.drift(), QString("sine:0.5:20"));
        QCOMPARE(panel.holdSeconds(), 12.5);

        QSettings settings;
        panel.saveSettings(settings);
        AlignmentPanel again;
        QCOMPARE(again.targetNm(), 1550.6);
        again.loadSettings(settings);
        QCOMPARE(again.targetNm(), 1551.25);
        QCOMPARE(again.method(), QString("paper"));
    }

    void plotDeckDrawsTheChosenRingPair() {
        PlotDeck deck;
        deck.resize(1200, 800);
        deck.show();
        QSignalSpy changed(&deck, &PlotDeck::mapRingsChanged);
        deck.setRingCount(4);
        QCOMPARE(deck.findChild<QComboBox*>("mapRingX")->count(), 4);
        QCOMPARE(std::make_pair(deck.mapRingX(), deck.mapRingY()), std::make_pair(0, 1));
        QCOMPARE(changed.count(), 0);  // the station chose, not the user

        // three reads, two with phases (the third from hardware: none)
        std::vector<ReadRecord> reads = {{"coarse", {1, 2, 3, 4}, {0.5, 1}}, {"coarse", {2, 2, 3, 4}, {0.7, 1}},
                                         {"polish", {3, 2, 3, 4}, {0.9, 1}}};
        deck.appendReads(reads, {{0.1, 0.2, 0.3, 0.4}, {0.0, 0.1, 0.2, 2.5}});
        QCOMPARE(deck.convergence()->pointCount(), 3);
        QCOMPARE(deck.map()->trajectoryPointCount(), 2);

        DetuningMap map;
        map.ringX = 0;
        map.ringY = 3;
        map.dropPower = Eigen::MatrixXd::Constant(5, 5, 0.25);
        auto* ringY = deck.findChild<QComboBox*>("mapRingY");
        ringY->setCurrentIndex(3);  // the user picks ring 4
        QCOMPARE(changed.count(), 1);
        QCOMPARE(changed.last().at(1).toInt(), 3);
        QCOMPARE(deck.map()->trajectoryPointCount(), 2);
        QVERIFY(!deck.showMap(map, 1.0, 0, 1, "old pair"));  // asked for before the user changed the pair
        QVERIFY(deck.map()->note() != "old pair");
        QVERIFY(deck.showMap(map, 1.0, 0, 3, "rings 1 x 4"));
        QCOMPARE(deck.map()->note(), QString("rings 1 x 4"));

        ringY->setCurrentIndex(0);  // the same ring twice: no map to draw
        QVERIFY(!deck.mapRingsDiffer());
        QCOMPARE(deck.map()->note(), QString("Choose two different rings"));

        deck.setRingCount(4, true);  // the same count kept: the user's choice stays
        QCOMPARE(deck.mapRingY(), 0);
        deck.setRingCount(3, true);
        QCOMPARE(std::make_pair(deck.mapRingX(), deck.mapRingY()), std::make_pair(0, 1));
        deck.clearReads();
        QCOMPARE(deck.convergence()->pointCount(), 0);
        QCOMPARE(deck.map()->trajectoryPointCount(), 0);

        QStringList names;
        for (const auto& figure : deck.figures()) names << figure.second;
        QCOMPARE(names, (QStringList{"spectrum", "detuning-map", "heaters", "convergence"}));
        PlotNavigator* spectrum = plotNavigator(deck.spectrum());
        PlotNavigator* heaters = plotNavigator(deck.heaters());
        spectrum->zoomTo(QRectF(1550.0, -10, 0.5, 8));
        heaters->zoomTo(QRectF(0.5, 0, 1, 1));
        QVERIFY(spectrum->isZoomed() && heaters->isZoomed());
        QMenu menu;
        deck.addResetAction(&menu);
        deck.addPlotMenus(&menu);
        QCOMPARE(menu.actions().size(), 5);  // reset all, then one submenu per plot
        menu.actions().first()->trigger();
        QVERIFY(!spectrum->isZoomed() && !heaters->isZoomed());
    }

    void sessionControllerOpensSavesAndExports() {
        QSettings().remove("recentFiles");
        QTemporaryDir dir;
        SpectrumPlot spectra;
        QWidget parent;
        SessionController sessions(&parent, &spectra);
        QMenu file;
        sessions.addFileActions(&file);
        QSignalSpy shown(&sessions, &SessionController::shown);
        QSignalSpy problem(&sessions, &SessionController::problem);

        // nothing shown yet: saving and exporting say why not and write nothing
        QVERIFY(!sessions.save(dir.filePath("none.json")));
        QVERIFY(!sessions.exportHdf5(dir.filePath("none.h5")));
        QVERIFY(!sessions.exportSpectraCsv(dir.filePath("none.csv")));
        QCOMPARE(problem.count(), 3);
        QVERIFY(problem.at(1).at(0).toString().startsWith("nothing to export"));
        QVERIFY(!QFile::exists(dir.filePath("none.json")) && !QFile::exists(dir.filePath("none.h5")));

        const QString path = dir.filePath("die-c.json");
        saveSession(finishedSession(true), path.toStdString());
        QVERIFY(sessions.open(path));
        QCOMPARE(shown.count(), 1);
        QCOMPARE(sessions.session()->reads.size(), size_t(2));
        QVERIFY(sessions.isSaved());
        QCOMPARE(sessions.currentFile(), path);
        QCOMPARE(sessions.recentFiles(), QStringList{QFileInfo(path).absoluteFilePath()});
        QMenu* recent = file.findChild<QMenu*>("recentMenu");
        QVERIFY(recent && recent->isEnabled());
        QCOMPARE(recent->actions().size(), 1);
        QCOMPARE(recent->actions().at(0)->text(), QString("die-c.json"));
        recent->actions().at(0)->trigger();  // Open recent opens it again
        QCOMPARE(shown.count(), 2);

        QFile broken(dir.filePath("broken.json"));
        QVERIFY(broken.open(QIODevice::WriteOnly));
        broken.write("{\"format\": \"ringalign-session\", ");
        broken.close();
        QVERIFY(!sessions.open(broken.fileName()));  // said, and the shown session stays
        QVERIFY(problem.last().at(0).toString().startsWith("cannot open session: "));
        QCOMPARE(shown.count(), 2);
        QCOMPARE(sessions.currentFile(), path);
        QCOMPARE(sessions.recentFiles().size(), 1);

        sessions.relabel({"wafer 7, die C", "ana", "after the anneal"});
        QVERIFY(!sessions.isSaved());
        const QString relabelled = dir.filePath("die-c-labelled.json");
        QVERIFY(sessions.save(relabelled));
        QVERIFY(sessions.isSaved());
        QCOMPARE(loadSession(relabelled.toStdString()).labels.sampleId, std::string("wafer 7, die C"));
        QCOMPARE(sessions.recentFiles().first(), QFileInfo(relabelled).absoluteFilePath());
        QCOMPARE(recent->actions().size(), 2);

        QVERIFY(sessions.exportHdf5(dir.filePath("die-c.h5")));
        QVERIFY(QFileInfo(dir.filePath("die-c.h5")).size() > 0);
        Spectrum before{{1550.0, 1550.1, 1550.2}, {-30, -20, -30}, {-1, -2, -1}};
        Spectrum after{{1550.0, 1550.1, 1550.2}, {-20, -3, -20}, {-1, -10, -1}};
        spectra.setInitialSpectrum(before);
        spectra.setCurrentSpectrum(after);
        QVERIFY(sessions.exportSpectraCsv(dir.filePath("die-c.csv")));
        QFile csv(dir.filePath("die-c.csv"));
        QVERIFY(csv.open(QIODevice::ReadOnly));
        QVERIFY(csv.readAll().contains("# sample_id: \"wafer 7, die C\""));  // what was measured goes along
        QCOMPARE(readSpectrumCsv(dir.filePath("die-c.csv").toStdString()).dropDb, after.dropDb);
        QCOMPARE(readSpectrumCsv(initialSpectrumCsvPath(dir.filePath("die-c.csv").toStdString())).dropDb, before.dropDb);

        sessions.setRunSession(finishedSession(false));  // a run ended: shown, not saved anywhere yet
        QVERIFY(!sessions.isSaved());
        QVERIFY(sessions.currentFile().isEmpty());
        for (int i = 0; i < SessionController::kMaxRecentFiles + 1; ++i)
            QVERIFY(sessions.save(dir.filePath(QString("copy-%1.json").arg(i))));
        QCOMPARE(sessions.recentFiles().size(), SessionController::kMaxRecentFiles);
        QCOMPARE(QFileInfo(sessions.recentFiles().first()).fileName(), QString("copy-8.json"));

        const QString journal = SessionController::journalPathForNewRun();
        QVERIFY(journal.startsWith(QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/runs/run-"));
        QVERIFY(SessionController::unfinishedRuns().isEmpty());
        QFile cut(QFileInfo(journal).path() + "/run-cut.journal");
        QVERIFY(cut.open(QIODevice::WriteOnly));
        cut.close();
        QCOMPARE(SessionController::unfinishedRuns(), QStringList{QFileInfo(cut).absoluteFilePath()});
        cut.remove();
    }

    void logDockStampsLinesAndShowsTrafficWhenAsked() {
        LogDock dock;
        auto* pane = dock.findChild<QPlainTextEdit*>("logPane");
        auto* check = dock.findChild<QCheckBox*>("trafficCheck");
        QSignalSpy toggled(&dock, &LogDock::trafficShownChanged);
        QVERIFY(dock.trafficShown());  // on by default
        dock.logLine("Align to 1550.600 nm");
        QVERIFY2(QRegularExpression("^\\d\\d:\\d\\d:\\d\\d\\.\\d{3}  Align to 1550\\.600 nm$").match(pane->toPlainText()).hasMatch(),
                 qPrintable(pane->toPlainText()));
        dock.logTraffic({"board > #1 READ", "board < #1 0.5 0.25"});
        QVERIFY(pane->toPlainText().endsWith("board > #1 READ\nboard < #1 0.5 0.25"));
        check->click();
        QCOMPARE(toggled.count(), 1);
        QCOMPARE(toggled.last().at(0).toBool(), false);
        const QString before = pane->toPlainText();
        dock.logTraffic({"laser > :WAV 1550.6"});
        QCOMPARE(pane->toPlainText(), before);  // hidden, yet counted
        QCOMPARE(dock.trafficBatches(), 2);
        QCOMPARE(dock.trafficLines(), 3L);
        QVERIFY(pane->minimumHeight() >= 8 * QFontMetrics(pane->font()).lineSpacing());
        QVERIFY(dock.startHeight() > pane->minimumHeight());

        QSettings settings;
        dock.saveSettings(settings);
        LogDock again;
        again.loadSettings(settings);
        QVERIFY(!again.trafficShown());
    }
};

RINGALIGN_GUI_TEST_MAIN(PanelsTest)
#include "test_panels.moc"
