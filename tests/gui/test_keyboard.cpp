// The window from the keyboard: the wafer map takes arrows and Enter, the
// menus show the run shortcuts and the shortcuts work (Ctrl+Return aligns,
// Esc aborts, Ctrl+M measures, Ctrl+Shift+K / Ctrl+K disconnect and
// connect); every log line also goes to the log file; the log pane opens
// tall enough to read.
#include <QFile>
#include <QFontMetrics>
#include <QMenu>
#include <QMenuBar>
#include <QPlainTextEdit>

#include "gui_test_support.hpp"
#include "log_file.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

QAction* action(MainWindow& window, const char* name) {
    auto* a = window.findChild<QAction*>(name);
    if (!a) qFatal("no action %s", name);
    return a;
}

// Which menu of the menu bar holds the action ("" if none).
QString menuOf(MainWindow& window, QAction* wanted) {
    for (QAction* top : window.menuBar()->actions())
        if (top->menu() && top->menu()->actions().contains(wanted)) return top->text();
    return {};
}

void press(MainWindow& window, int key, Qt::KeyboardModifiers modifiers = Qt::NoModifier) {
    QTest::keyClick(QApplication::focusWidget() ? QApplication::focusWidget() : &window, static_cast<Qt::Key>(key),
                    modifiers);
}

}  // namespace

class KeyboardTest : public QObject {
    Q_OBJECT
private slots:
    void theMenusShowTheShortcuts() {
        MainWindow window;
        const struct {
            const char* action;
            QKeySequence keys;
            const char* menu;
        } expected[] = {
            {"alignButtonAction", QKeySequence(Qt::CTRL | Qt::Key_Return), "&Alignment"},
            {"abortButtonAction", QKeySequence(Qt::Key_Escape), "&Alignment"},
            {"measureButtonAction", QKeySequence(Qt::CTRL | Qt::Key_M), "&Alignment"},
            {"connectButtonAction", QKeySequence(Qt::CTRL | Qt::Key_K), "&Station"},
        };
        for (const auto& e : expected) {
            QAction* a = action(window, e.action);
            QCOMPARE(a->shortcut(), e.keys);
            QCOMPARE(menuOf(window, a), QString(e.menu));
        }
        QVERIFY(child<QPushButton>(window, "alignButton")->toolTip().contains(
            QKeySequence(Qt::CTRL | Qt::Key_Return).toString(QKeySequence::NativeText)));
        // the log pane opens at a usable height: several lines, not two
        auto* log = child<QPlainTextEdit>(window, "logPane");
        window.resize(1300, 900);
        window.show();
        QVERIFY(QTest::qWaitForWindowExposed(&window));
        QVERIFY2(log->height() >= 7 * QFontMetrics(log->font()).lineSpacing(), qPrintable(QString::number(log->height())));
    }

    void aRunDrivenFromTheKeyboard() {
        MainWindow window;
        window.resize(1300, 900);
        window.show();
        window.activateWindow();
        QVERIFY(QTest::qWaitForWindowActive(&window));
        child<QSpinBox>(window, "paceSpin")->setValue(20000);  // 20 ms a read: time to press Esc

        // Tab to the wafer map, choose die B with the arrows, Enter connects
        auto* wafer = child<WaferMap>(window, "waferMap");
        wafer->setFocus(Qt::TabFocusReason);
        QCOMPARE(wafer->selectedDie(), QString("A"));
        QSignalSpy shown(&window, &MainWindow::spectrumShown);
        press(window, Qt::Key_Right);
        QCOMPARE(wafer->selectedDie(), QString("B"));
        QVERIFY(!window.isConnected());
        press(window, Qt::Key_Return);
        QVERIFY(shown.wait(20000));
        QVERIFY(window.isConnected());
        QVERIFY(window.station().description.contains("B"));

        // Ctrl+Return aligns, Esc aborts
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        press(window, Qt::Key_Return, Qt::ControlModifier);
        QVERIFY(window.isRunning());
        QTest::qWait(300);
        press(window, Qt::Key_Escape);
        QVERIFY(finished.wait(20000));
        QVERIFY(!finished.first().first().toBool());
        QVERIFY2(labelText(window, "resultLabel").startsWith("aborted"), qPrintable(labelText(window, "resultLabel")));

        // Ctrl+M measures a spectrum
        shown.clear();
        press(window, Qt::Key_M, Qt::ControlModifier);
        QVERIFY(shown.wait(20000));

        // Ctrl+Shift+K disconnects, Ctrl+K connects again (the simulator tab: the die chosen)
        press(window, Qt::Key_K, Qt::ControlModifier | Qt::ShiftModifier);
        QTRY_VERIFY_WITH_TIMEOUT(!window.isConnected(), 5000);
        shown.clear();
        press(window, Qt::Key_K, Qt::ControlModifier);
        QVERIFY(shown.wait(20000));
        QVERIFY(window.isConnected());

        // all of it is in the log file too, with the date
        QCOMPARE(logFilePath(), defaultLogFilePath());
        QFile file(logFilePath());
        QVERIFY(file.open(QIODevice::ReadOnly));
        const QString text = QString::fromUtf8(file.readAll());
        QVERIFY2(text.contains("Align to 1550.600 nm"), qPrintable(text.right(600)));
        QVERIFY(text.contains("Run aborted"));
        QVERIFY(text.contains(QDate::currentDate().toString("yyyy-MM-dd")));
        const QString pane = child<QPlainTextEdit>(window, "logPane")->toPlainText();
        QVERIFY(pane.contains("Log file: " + logFilePath()));
    }
};

RINGALIGN_GUI_TEST_MAIN(KeyboardTest)
#include "test_keyboard.moc"
