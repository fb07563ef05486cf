// A user clicks Abort mid-run: the run stops within 100 ms with the heaters
// at 0 V, the session so far is kept, and the window never froze.
#include <QElapsedTimer>
#include <QPlainTextEdit>
#include <QTimer>

#include "gui_test_support.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class AbortTest : public QObject {
    Q_OBJECT
private slots:
    void abortStopsTheRunAndLeavesTheHeatersSafe() {
        MainWindow window;
        window.show();
        // The paper's brute sweeps at 2 ms a read: a run of ~20 s, aborted early.
        child<QSpinBox>(window, "paceSpin")->setValue(2000);
        QVERIFY(pickDie(window, "B"));
        typeTarget(window, 1550.6);
        chooseMethod(window, "paper");

        // The event loop must keep turning during the run: record the longest gap between ticks.
        QElapsedTimer sinceTick;
        qint64 longestGapMs = 0;
        QTimer ticker;
        ticker.setInterval(10);
        QObject::connect(&ticker, &QTimer::timeout, [&] {
            const qint64 gap = sinceTick.restart();
            if (gap > 100) qInfo("event loop stalled %lld ms (%d points plotted)", gap, window.convergencePlot()->pointCount());
            longestGapMs = std::max(longestGapMs, gap);
        });

        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        sinceTick.start();
        ticker.start();
        QVERIFY(child<QPushButton>(window, "abortButton")->isEnabled());
        QTRY_VERIFY_WITH_TIMEOUT(window.convergencePlot()->pointCount() > 300, 30000);
        QVERIFY(heatersMoved(window));

        // From the click to the window's end-of-run signal: what the user waits for.
        QElapsedTimer sinceClick;
        double clickToEndMs = -1;
        QObject::connect(&window, &MainWindow::alignmentFinished, &ticker,
                         [&] { clickToEndMs = sinceClick.nsecsElapsed() / 1e6; });
        sinceClick.start();
        click(window, "abortButton");
        QVERIFY(finished.wait(10000));
        ticker.stop();
        QCOMPARE(finished.first().first().toBool(), false);
        qInfo("abort: click to the run's end signal %.1f ms; heaters at 0 V %.1f ms after the request; "
              "longest event-loop gap %lld ms",
              clickToEndMs, window.lastAbortLatencyMs(), longestGapMs);
        QVERIFY(clickToEndMs >= 0);
        QVERIFY(clickToEndMs < 100);  // the goal, measured end to end
        qInfo("%s", qPrintable(window.findChild<QPlainTextEdit*>("logPane")->toPlainText().section('\n', -3)));
        QVERIFY(window.lastAbortLatencyMs() >= 0);
        QVERIFY(window.lastAbortLatencyMs() < 100);
        QVERIFY(longestGapMs < 250);
        QVERIFY(labelText(window, "resultLabel").contains("aborted"));
        for (double v : window.heaterPlot()->voltages()) QCOMPARE(v, 0.0);

        // The session so far is kept: the reads made before the abort, marked aborted.
        QVERIFY(window.lastSession().has_value());
        const Session& session = *window.lastSession();
        QVERIFY(session.reads.size() >= 300);
        QVERIFY(session.reads.size() < 10000);
        QVERIFY(session.result.value("aborted", false));

        // The station is still usable: a fresh run completes.
        child<QSpinBox>(window, "paceSpin")->setValue(0);
        chooseMethod(window, "fast");
        QSignalSpy again(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        QVERIFY(again.wait(60000));
        QVERIFY(!labelText(window, "resultLabel").contains("aborted"));
    }

private:
    static bool heatersMoved(MainWindow& window) {
        for (double v : window.heaterPlot()->voltages())
            if (v > 0) return true;
        return false;
    }
};

RINGALIGN_GUI_TEST_MAIN(AbortTest)
#include "test_abort.moc"
