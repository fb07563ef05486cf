// On the emulated station: the log pane lists what the devices said, and a
// heater limit typed into the hardware panel holds on the board for a whole
// run, is the limit the heater plot draws, and is named as the reason when
// the run cannot align under it.
#include <QCheckBox>
#include <QElapsedTimer>
#include <QPlainTextEdit>
#include <QRegularExpression>
#include <QTabWidget>
#include <QTimer>
#include <chrono>
#include <qwt_legend_label.h>

#include "emulator.hpp"
#include "gui_test_support.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

QString logText(MainWindow& window) { return child<QPlainTextEdit>(window, "logPane")->toPlainText(); }

// The highest heater code in every board request the log shows (SET, SETALL, SETREAD, SWEEP).
int highestLoggedCode(const QString& log, int* requests) {
    int highest = -1;
    *requests = 0;
    static const QRegularExpression request("board > #\\d+ (SETALL|SETREAD|SET|SWEEP)((?: \\d+)+)");
    for (auto it = request.globalMatch(log); it.hasNext();) {
        const auto match = it.next();
        const QString command = match.captured(1);
        QStringList words = match.captured(2).trimmed().split(' ');
        if (command == "SETREAD") words.removeLast();                 // sample count
        else if (command == "SET") words = words.mid(1);              // channel
        else if (command == "SWEEP") words = words.mid(1, 2);         // channel; from, to
        for (const QString& w : words) highest = std::max(highest, w.toInt());
        ++*requests;
    }
    return highest;
}

}  // namespace

class DeviceTrafficTest : public QObject {
    Q_OBJECT
private slots:
    void logShowsTrafficAndTheHeaterLimitHolds() {
        Emulator emulator(emulatedStation());
        emulator.start();
        MainWindow window;
        window.show();
        chooseEmulatedPorts(window, emulator);
        auto* limit = child<QDoubleSpinBox>(window, "voltageLimitSpin");
        QVERIFY(!limit->toolTip().isEmpty());
        QVERIFY(!child<QSpinBox>(window, "watchdogSpin")->toolTip().isEmpty());
        limit->setValue(1.0);
        child<QSpinBox>(window, "watchdogSpin")->setValue(20000);
        QVERIFY(child<QCheckBox>(window, "trafficCheck")->isChecked());  // default on

        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        QVERIFY(connected.wait(20000));
        QCOMPARE(connected.first().first().toBool(), true);
        // 1.0 V is code 85 of 255 on the 3 V DAC: the limit in force and the plot's line.
        const double dacStepV = emulator.chipSpec().vMax / 255;
        const double limitInForceV = window.station().voltageLimitV;
        qInfo("limit typed 1.00 V, in force %.4f V, plot line %.4f V", limitInForceV, window.heaterPlot()->limitV());
        QVERIFY(limitInForceV <= 1.0 + 1e-9);
        QVERIFY(limitInForceV > 1.0 - dacStepV);
        QCOMPARE(window.heaterPlot()->limitV(), limitInForceV);
        const int limitCode = static_cast<int>(std::lround(limitInForceV / dacStepV));
        // Hardware cannot observe ring phases: the convergence plot neither draws nor lists them.
        QStringList legend;
        for (auto* label : window.convergencePlot()->findChildren<QwtLegendLabel*>())
            if (label->isVisibleTo(window.convergencePlot()))  // a removed entry is hidden, deleted later
                legend << label->data().title().text();
        QCOMPARE(legend.size(), 2);
        QVERIFY2(!legend.join(',').contains("Phase"), qPrintable(legend.join(',')));
        // The board's identify went by in the log, with its reply.
        QTRY_VERIFY_WITH_TIMEOUT(logText(window).contains(QRegularExpression("board > #\\d+ ID\\n")), 5000);
        QVERIFY(logText(window).contains(QRegularExpression("board < #\\d+ OK \\S+ fw=")));
        QVERIFY(logText(window).contains(QRegularExpression("laser > \\*IDN\\?")));

        // Watch the board's heaters through the whole run, as often as the event loop turns.
        int highestApplied = 0;
        QTimer sampler;
        sampler.setInterval(2);
        QObject::connect(&sampler, &QTimer::timeout, [&] {
            for (int code : emulator.heaterCodes()) highestApplied = std::max(highestApplied, code);
        });
        sampler.start();
        typeTarget(window, 1550.6);
        chooseMethod(window, "fast");
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        const int batchesBefore = window.trafficBatches();
        const long linesBefore = window.trafficLines();
        QElapsedTimer runClock;
        runClock.start();
        click(window, "alignButton");
        QVERIFY(finished.wait(120000));
        const double runS = runClock.elapsed() / 1000.0;
        const int batches = window.trafficBatches() - batchesBefore;
        const long lines = window.trafficLines() - linesBefore;
        // Batched at the snapshot rate (~30 Hz, plus one before each of the worker's own log lines).
        qInfo("traffic: %ld lines in %d batches over %.1f s", lines, batches, runS);
        QVERIFY(lines > 300);  // the alignment's round trips and the two swept spectra's fetches
        QVERIFY(batches * 10 < lines);
        QVERIFY(batches <= 35 * runS + 30);
        sampler.stop();
        for (int code : emulator.heaterCodes()) highestApplied = std::max(highestApplied, code);

        const QString log = logText(window);
        int requests = 0;
        const int highestLogged = highestLoggedCode(log, &requests);
        qInfo("run %s; %ld board requests; highest code applied (sampled) %d, in the %d logged settings %d; "
              "limit code %d; result '%s'",
              finished.first().first().toBool() ? "aligned" : "not aligned", emulator.boardRequests(), highestApplied,
              requests, highestLogged, limitCode, qPrintable(labelText(window, "resultLabel")));
        // Under 1 V each heater reaches a small part of an FSR (its v2pi is about 2.6 V): the run
        // cannot align, and the log and the result say which ring the limit keeps from resonance.
        QVERIFY(!finished.first().first().toBool());
        static const QRegularExpression named(
            "Not aligned: ring \\d+: its resonance lies beyond the [01]\\.\\d\\d V limit .*a whole FSR needs");
        QVERIFY2(log.contains(named), qPrintable(log.right(600)));
        QVERIFY2(labelText(window, "resultLabel").contains(QRegularExpression("[01]\\.\\d\\d V limit \\(ring \\d+ needs")),
                 qPrintable(labelText(window, "resultLabel")));
        QVERIFY(highestApplied > 0);  // the run did drive the heaters
        QVERIFY(highestApplied <= limitCode);
        QVERIFY(requests > 10);
        QVERIFY(highestLogged <= limitCode);
        QVERIFY(highestLogged > 0);
        for (double v : window.heaterPlot()->voltages()) QVERIFY(v <= limitInForceV + 1e-9);
        QCOMPARE(window.heaterPlot()->limitV(), limitInForceV);

        // Requests and replies of the run, as the user reads them: tagged, with direction arrows.
        QVERIFY(log.contains(QRegularExpression("\\d\\d:\\d\\d:\\d\\d\\.\\d\\d\\d  board > #\\d+ SETREAD( \\d+){6}\\n")));
        QVERIFY(log.contains(QRegularExpression("\\d\\d:\\d\\d:\\d\\d\\.\\d\\d\\d  board < #\\d+ OK [0-9.]+ [0-9.]+\\n")));
        QVERIFY(log.contains(QRegularExpression("laser > :WAV 15\\d\\d\\.\\d{4}\\n")));
        // A SWEEP reply (16 bytes a reading) is cut for display.
        for (const QString& line : log.split('\n'))
            if (line.contains(" board < ")) QVERIFY2(line.size() <= 14 + 8 + 160 + 3, qPrintable(line.left(80)));

        // Hidden: a spectrum sweep (hundreds of round trips) adds no device line.
        child<QCheckBox>(window, "trafficCheck")->setChecked(false);
        const QString lastLineBefore = logText(window).section('\n', -1);
        QSignalSpy shown(&window, &MainWindow::spectrumShown);
        click(window, "measureButton");
        QVERIFY(shown.wait(60000));
        QCoreApplication::processEvents();
        // Only the window's own line came: the spectrum's.
        QCOMPARE(logText(window).section('\n', -2, -2), lastLineBefore);
        QVERIFY(logText(window).section('\n', -1).contains("Spectrum "));
    }
};

RINGALIGN_GUI_TEST_MAIN(DeviceTrafficTest)
#include "test_device_traffic.moc"
