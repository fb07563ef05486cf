// The window's Hold: a drifting demo die held through a ramp with relocks
// marked on the strip charts; Abort stops the hold within 100 ms and leaves
// the heaters as they are.
#include <QDockWidget>

#include "gui_test_support.hpp"
#include "hold_charts.hpp"
#include "session.hpp"

#include <QDir>
#include <QFile>
#include <cmath>

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class HoldWindowTest : public QObject {
    Q_OBJECT
private slots:
    void holdsThroughARampWithRelocksMarked() {
        MainWindow window;
        window.show();
        QVERIFY(pickDie(window, "C"));
        typeTarget(window, 1550.6);
        window.setHold(12, "ramp:2");  // 24 K: every heater runs out of range once
        QSignalSpy finished(&window, &MainWindow::holdFinished);
        click(window, "holdButton");
        QVERIFY(finished.wait(120000));
        QCOMPARE(finished.first().first().toBool(), true);
        QVERIFY(window.findChild<QDockWidget*>("holdDock")->isVisible());
        QVERIFY(window.holdCharts()->sampleCount() > 1000);  // a sample per 5 ms of the 12 s
        QVERIFY(window.holdCharts()->relockCount() >= 1);
        QVERIFY(labelText(window, "resultLabel").startsWith("held"));
        QVERIFY(child<QPushButton>(window, "holdButton")->isEnabled());
    }

    void appliesASessionsCodesToTheStation() {
        MainWindow window;
        window.show();
        QVERIFY(pickDie(window, "B"));
        Session s;
        s.createdUtc = utcTimestampNow();
        s.station = "test";
        s.method = "hold";
        s.targetNm = 1550;
        s.result = {{"codes", {10, 100, 200, 255, 0}}};
        s.complete = true;
        const QString path = QDir::temp().filePath("ringalign-gui-apply.json");
        saveSession(s, path.toStdString());
        QVERIFY(window.applyCodesFromSession(path));
        const std::vector<double>& v = window.shownHeaterVoltages();
        QCOMPARE(static_cast<int>(v.size()), 5);
        QVERIFY(std::fabs(v[1] - 3.0 * 100 / 255) < 1e-9);
        QVERIFY(std::fabs(v[3] - 3.0) < 1e-9);  // code 255: the DAC full scale, the demo die's limit
        // a session for another filter is refused, with the reason in the status
        s.result = {{"codes", {1, 2, 3}}};
        saveSession(s, path.toStdString());
        QVERIFY(!window.applyCodesFromSession(path));
        QVERIFY(window.statusError().contains("3 heater codes"));
        QFile::remove(path);
    }

    void abortStopsTheHoldWithinATenthOfASecond() {
        MainWindow window;
        window.show();
        QVERIFY(pickDie(window, "C"));
        typeTarget(window, 1550.6);
        window.setHold(0, "sine:1:5");  // until Abort
        QSignalSpy finished(&window, &MainWindow::holdFinished);
        click(window, "holdButton");
        QTRY_VERIFY_WITH_TIMEOUT(labelText(window, "stageLabel").startsWith("holding"), 30000);
        QTest::qWait(300);
        click(window, "abortButton");
        QVERIFY(finished.wait(5000));
        qInfo("hold stopped %.1f ms after Abort", window.lastAbortLatencyMs());
        QVERIFY(window.lastAbortLatencyMs() >= 0);
        QVERIFY(window.lastAbortLatencyMs() < 100);
        QVERIFY(!window.isRunning());
    }
};

RINGALIGN_GUI_TEST_MAIN(HoldWindowTest)
#include "test_hold_window.moc"
