// The window's panels on their own: the Status box shows a session's end as
// the window would (aligned, not aligned, cut off, its figures and error);
// the Station box asks for what its controls say (a die, a random chip, the
// hardware with a watchdog the board accepts) and keeps it between launches.
#include <QtTest>
#include <QLabel>
#include <QSettings>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTabWidget>

#include "gui_test_support.hpp"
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
};

RINGALIGN_GUI_TEST_MAIN(PanelsTest)
#include "test_panels.moc"
