// Measure spectrum on the station (the emulator, links paced at their baud
// rates): the sweep is drawn as it comes in, with its progress, and Abort
// stops it within 100 ms of the click. RINGALIGN_SCREENSHOT_DIR set: the
// half-drawn sweep is saved there as sweep-half-drawn.png.
#include <QElapsedTimer>
#include <QLabel>
#include <QPlainTextEdit>
#include <QRegularExpression>

#include "gui_test_support.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class SweepProgressTest : public QObject {
    Q_OBJECT
private slots:
    void aSweepIsDrawnAsItComesIn() {
        EmulatorOptions options = emulatedStation();
        options.pacedLinks = true;  // the sweep's fetches take what 115200 baud gives
        Emulator emulator(options);
        emulator.start();
        MainWindow window;
        window.resize(1400, 900);
        window.show();
        chooseEmulatedPorts(window, emulator);
        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        QVERIFY(connected.wait(20000));
        typeTarget(window, 1550.6);

        QSignalSpy shown(&window, &MainWindow::spectrumShown);
        click(window, "measureButton");
        // part of the sweep on the plot, before the whole of it
        QTRY_VERIFY_WITH_TIMEOUT(window.spectrumPlot()->currentSpectrum().size() > 0, 10000);
        const size_t partial = window.spectrumPlot()->currentSpectrum().size();
        const QString progress = child<QLabel>(window, "stageLabel")->text();
        qInfo("first drawn: %zu points, stage '%s'", partial, qPrintable(progress));
        const QRegularExpressionMatch m = QRegularExpression("spectrum: (\\d+) of (\\d+) points").match(progress);
        QVERIFY(m.hasMatch());
        QVERIFY(m.captured(2).toInt() >= 1601);  // the window's hardware spectrum, on the laser's 0.1 pm grid
        QVERIFY(m.captured(1).toInt() < m.captured(2).toInt());
        QVERIFY(shown.isEmpty());
        const QByteArray dir = qgetenv("RINGALIGN_SCREENSHOT_DIR");
        if (!dir.isEmpty()) {  // about half of it
            QTRY_VERIFY_WITH_TIMEOUT(window.spectrumPlot()->currentSpectrum().size() > 700 || !shown.isEmpty(), 10000);
            QVERIFY(shown.isEmpty());
            QVERIFY(window.grab().save(QString::fromUtf8(dir) + "/sweep-half-drawn.png"));
        }
        QVERIFY(shown.wait(20000));
        QVERIFY(window.spectrumPlot()->currentSpectrum().size() > partial);
        QVERIFY(window.spectrumPlot()->currentSpectrum().size() >= 1601);
    }

    void abortStopsMeasureSpectrumWithin100ms() {
        EmulatorOptions options = emulatedStation();
        options.pacedLinks = true;
        Emulator emulator(options);
        emulator.start();
        MainWindow window;
        window.show();
        chooseEmulatedPorts(window, emulator);
        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        QVERIFY(connected.wait(20000));
        typeTarget(window, 1550.6);
        click(window, "measureButton");
        QTRY_VERIFY_WITH_TIMEOUT(window.spectrumPlot()->currentSpectrum().size() > 0, 10000);
        QVERIFY(child<QPushButton>(window, "abortButton")->isEnabled());
        auto* log = window.findChild<QPlainTextEdit*>("logPane");
        click(window, "abortButton");
        QTRY_VERIFY_WITH_TIMEOUT(log->toPlainText().contains("Spectrum aborted"), 5000);
        // the worker's own clock: from the request to the sweep stopped (board disarmed, laser told to stop)
        const QString line = log->toPlainText().section("Spectrum aborted", -1).section('\n', 0, 0);
        const QRegularExpressionMatch m = QRegularExpression("stopped ([0-9.]+) ms after").match(line);
        QVERIFY2(m.hasMatch(), qPrintable(line));
        qInfo("abort of Measure spectrum:%s", qPrintable(line));
        QVERIFY(m.captured(1).toDouble() < 100);
        QVERIFY(!child<QPushButton>(window, "abortButton")->isEnabled());
        // and the station still measures
        QSignalSpy shown(&window, &MainWindow::spectrumShown);
        click(window, "measureButton");
        QVERIFY(shown.wait(20000));
    }
};

RINGALIGN_GUI_TEST_MAIN(SweepProgressTest)
#include "test_sweep_progress.moc"
