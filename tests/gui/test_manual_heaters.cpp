// Manual heater control through the emulator: a ring set by its code and one
// by its voltage reach the board; a value past the heater limit is clamped to
// it and the window says so; the panel is off while a run drives the heaters.
#include <QDockWidget>
#include <QTimer>
#include <cmath>

#include "emulator.hpp"
#include "gui_test_support.hpp"
#include "heater_panel.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class ManualHeatersTest : public QObject {
    Q_OBJECT
private slots:
    void setsRingsByCodeAndVoltageWithinTheLimit() {
        Emulator emulator(emulatedStation());
        emulator.start();
        MainWindow window;
        window.show();
        chooseEmulatedPorts(window, emulator);
        child<QDoubleSpinBox>(window, "voltageLimitSpin")->setValue(2.0);  // below the DAC's full scale
        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        QVERIFY(connected.wait(20000));
        QVERIFY(window.isConnected());
        const StationInfo& station = window.station();
        const double voltsPerCode = station.vMaxV / station.codeMax;
        const int limitCode = static_cast<int>(std::floor(2.0 / voltsPerCode + 1e-9));
        QVERIFY(limitCode < station.codeMax);

        // ring 1 by code (typed), ring 2 by voltage (typed), ring 3 past the limit
        auto typeInto = [&](const char* name, const QString& text) {
            QAbstractSpinBox* spin = child<QAbstractSpinBox>(window, name);
            spin->selectAll();
            QTest::keyClicks(spin, text);
            QTest::keyClick(spin, Qt::Key_Tab);
        };
        typeInto("heaterCode1", "57");
        typeInto("heaterVoltage2", "1.250");
        typeInto("heaterCode3", QString::number(static_cast<int>(station.codeMax)));
        const int ring2Code = static_cast<int>(std::lround(1.25 / voltsPerCode));
        QCOMPARE(child<QSpinBox>(window, "heaterCode2")->value(), ring2Code);  // the code follows the voltage

        QSignalSpy applied(&window, &MainWindow::heatersApplied);
        QVERIFY(child<QPushButton>(window, "applyHeatersButton")->isEnabled());
        QTest::mouseClick(child<QPushButton>(window, "applyHeatersButton"), Qt::LeftButton);
        QVERIFY(applied.wait(10000));
        QCOMPARE(applied.first().first().toBool(), true);

        const std::vector<int> board = emulator.heaterCodes();
        QCOMPARE(board[0], 57);
        QCOMPARE(board[1], ring2Code);
        QCOMPARE(board[2], limitCode);  // clamped, never past the limit
        QCOMPARE(board[3], 0);
        QVERIFY(window.statusError().contains("clamped"));
        QVERIFY(window.statusError().contains("R3"));
        QCOMPARE(child<QSpinBox>(window, "heaterCode3")->value(), limitCode);  // the panel shows what was applied
        // the heater plot shows the voltages the board got
        const QVector<double>& plotted = window.heaterPlot()->voltages();
        QVERIFY(std::fabs(plotted[0] - 57 * voltsPerCode) < 1e-9);
        QVERIFY(std::fabs(plotted[2] - limitCode * voltsPerCode) < 1e-9);
        QVERIFY(plotted[2] <= 2.0 + 1e-9);

        // a typed voltage past the limit is clamped the same way
        typeInto("heaterVoltage4", "2.900");
        applied.clear();
        QTest::mouseClick(child<QPushButton>(window, "applyHeatersButton"), Qt::LeftButton);
        QVERIFY(applied.wait(10000));
        QCOMPARE(emulator.heaterCodes()[3], limitCode);
        QVERIFY(window.statusError().contains("R4"));

        // disabled while a run drives the heaters; back after it
        typeTarget(window, 1550.6);
        chooseMethod(window, "fast");
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        QVERIFY(!window.heaterPanel()->isEnabled());
        window.setHeaterCodes(std::vector<double>(static_cast<size_t>(station.ringCount), 1.0));  // refused meanwhile
        QVERIFY(finished.wait(60000));
        QVERIFY(window.heaterPanel()->isEnabled());
        const std::vector<int> aligned = emulator.heaterCodes();
        for (int i = 0; i < station.ringCount; ++i) {
            QVERIFY(aligned[i] <= limitCode);
            QCOMPARE(child<QSpinBox>(window, qPrintable(QString("heaterCode%1").arg(i + 1)))->value(), aligned[i]);
        }
    }

    void offWithoutAStation() {
        MainWindow window;
        window.show();
        QVERIFY(!window.heaterPanel()->isEnabled());
        QSignalSpy applied(&window, &MainWindow::heatersApplied);
        window.setHeaterCodes({1, 2, 3, 4, 5});
        QCOMPARE(applied.count(), 1);
        QCOMPARE(applied.first().first().toBool(), false);
    }
};

RINGALIGN_GUI_TEST_MAIN(ManualHeatersTest)
#include "test_manual_heaters.moc"
