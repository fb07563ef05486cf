// Never throw an aligned state away: Disconnect with the heaters on asks
// whether to keep them or set them to 0 V; the answer reaches the board
// (the emulator holds the codes, or zeros), and "remember" stops the question.
#include <QCheckBox>
#include <QMessageBox>
#include <QSettings>
#include <QTimer>

#include "emulator.hpp"
#include "gui_test_support.hpp"
#include "heater_question.hpp"

using namespace ringalign;
using namespace ringalign::devices;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

// Answers the question when it shows: the button by name, "remember" ticked or not.
void answerWhenAsked(const char* button, bool remember, bool* asked) {
    QTimer::singleShot(50, [=] {
        for (QWidget* w : QApplication::topLevelWidgets()) {
            auto* box = qobject_cast<QMessageBox*>(w);
            if (!box || box->objectName() != "heaterQuestion") continue;
            *asked = true;
            box->findChild<QCheckBox*>("rememberHeaterAnswer")->setChecked(remember);
            box->findChild<QPushButton*>(button)->click();
            return;
        }
        answerWhenAsked(button, remember, asked);  // not up yet
    });
}

bool allZero(const std::vector<int>& codes) {
    return std::all_of(codes.begin(), codes.end(), [](int c) { return c == 0; });
}

}  // namespace

class DisconnectQuestionTest : public QObject {
    Q_OBJECT
private:
    std::vector<int> alignThenDisconnect(Emulator& emulator, MainWindow& window, const char* answer, bool remember,
                                         bool* asked) {
        chooseEmulatedPorts(window, emulator);
        QSignalSpy connected(&window, &MainWindow::stationConnected);
        click(window, "connectButton");
        if (!connected.wait(20000)) return {};
        typeTarget(window, 1550.6);
        chooseMethod(window, "fast");
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        if (!finished.wait(60000)) return {};
        if (answer) answerWhenAsked(answer, remember, asked);
        click(window, "disconnectButton");
        for (int k = 0; k < 200 && !labelText(window, "stateLabel").startsWith("Disconnected"); ++k) QTest::qWait(50);
        if (!labelText(window, "stateLabel").startsWith("Disconnected")) return {};
        return emulator.heaterCodes();
    }

private slots:
    void theAnswerReachesTheBoardAndCanBeRemembered() {
        forgetHeaterAnswer();
        Emulator emulator(emulatedStation());
        emulator.start();
        MainWindow window;
        window.show();

        bool asked = false;
        const std::vector<int> zeroed = alignThenDisconnect(emulator, window, "zeroHeatersButton", false, &asked);
        QVERIFY(asked);
        QVERIFY(!zeroed.empty());
        QVERIFY(allZero(zeroed));

        asked = false;
        const std::vector<int> kept = alignThenDisconnect(emulator, window, "keepHeatersButton", true, &asked);
        QVERIFY(asked);
        QVERIFY(!allZero(kept));  // the aligned codes stay on the board after the link closed
        QCOMPARE(QSettings().value("station/heatersOnDisconnect").toString(), QString("keep"));

        // remembered: no question, the heaters kept again
        asked = false;
        answerWhenAsked("zeroHeatersButton", false, &asked);  // would answer if it were asked
        const std::vector<int> again = alignThenDisconnect(emulator, window, nullptr, false, &asked);
        QTest::qWait(200);
        QVERIFY(!asked);
        QVERIFY(!allZero(again));
        forgetHeaterAnswer();
    }
};

RINGALIGN_GUI_TEST_MAIN(DisconnectQuestionTest)
#include "test_disconnect_question.moc"
