// The window's Hold: a drifting demo die held through a ramp with relocks
// marked on the strip charts; Abort stops the hold within 100 ms and leaves
// the heaters as they are.
#include <QDockWidget>

#include "gui_test_support.hpp"
#include "hold_charts.hpp"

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
