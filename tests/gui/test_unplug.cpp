// The emulated controller board is unplugged mid-run (the emulator hangs up
// its pty): the window shows the fault in its status, does not hang, and
// keeps the session so far.
#include <QDialog>
#include <QTabWidget>
#include <chrono>

#include "emulator.hpp"
#include "gui_test_support.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class UnplugTest : public QObject {
    Q_OBJECT
private slots:
    void unpluggedBoardShowsInTheStatus() {
        EmulatorOptions options = emulatedStation();
        // Past connecting and the swept spectrum before the run (a few dozen requests), into the alignment.
        options.faults.closeBoardAfter = 200;
        Emulator emulator(options);
        emulator.start();

        MainWindow window;
        window.show();
        chooseEmulatedPorts(window, emulator);
        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        QVERIFY(connected.wait(20000));
        QCOMPARE(connected.first().first().toBool(), true);
        QVERIFY(labelText(window, "stateLabel").contains(QString::fromStdString(emulator.boardPath())));

        typeTarget(window, 1550.6);
        chooseMethod(window, "fast");
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        QVERIFY(finished.wait(60000));
        qInfo("board requests %ld, link closed %d, status '%s', result '%s'", emulator.boardRequests(),
              int(emulator.boardLinkClosed()), qPrintable(window.statusError()), qPrintable(labelText(window, "resultLabel")));
        QCOMPARE(finished.first().first().toBool(), false);
        QVERIFY(emulator.boardLinkClosed());

        const QString error = window.statusError();
        qInfo("status after the unplug: %s", qPrintable(error));
        QVERIFY(!error.isEmpty());
        QVERIFY(error.contains("board", Qt::CaseInsensitive) || error.contains("closed", Qt::CaseInsensitive));
        QVERIFY(labelText(window, "resultLabel").contains("failed"));
        QVERIFY(window.findChildren<QDialog*>().isEmpty());  // no dialog storm

        // The session so far: the reads before the hang-up, with the error recorded.
        QVERIFY(window.lastSession().has_value());
        QVERIFY(!window.lastSession()->reads.empty());
        QVERIFY(!window.isRunning());
        QVERIFY(child<QPushButton>(window, "connectButton")->isEnabled());
    }
};

RINGALIGN_GUI_TEST_MAIN(UnplugTest)
#include "test_unplug.moc"
