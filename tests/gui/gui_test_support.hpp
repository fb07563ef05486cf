#pragma once
// Shared by the GUI tests: a private settings and data directory per test
// process (never the user's), offscreen, and small helpers that do what a
// user does.
#include <QApplication>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QLabel>
#include <QPushButton>
#include <QSignalSpy>
#include <QSpinBox>
#include <QTabWidget>
#include <QTemporaryDir>
#include <QTest>

#include <chrono>

#include "chip.hpp"
#include "emulator.hpp"
#include "main_window.hpp"
#include "wafer_map.hpp"

namespace ringalign::ui::test {

template <typename T>
T* child(QWidget& window, const char* name) {
    T* widget = window.findChild<T*>(name);
    if (!widget) qFatal("no widget named %s", name);
    return widget;
}

// The user clicks a die on the wafer map and waits until its initial spectrum is shown.
inline bool pickDie(MainWindow& window, const QString& die) {
    QSignalSpy shown(&window, &MainWindow::spectrumShown);
    auto* wafer = child<WaferMap>(window, "waferMap");
    QTest::mouseClick(wafer, Qt::LeftButton, Qt::NoModifier, wafer->dieCenter(die));
    return shown.wait(20000) && window.isConnected();
}

// The user types a target wavelength into the spin box.
inline void typeTarget(MainWindow& window, double nm) {
    auto* spin = child<QDoubleSpinBox>(window, "targetSpin");
    spin->selectAll();
    QTest::keyClicks(spin, QString::number(nm, 'f', 3));
    QTest::keyClick(spin, Qt::Key_Enter);
}

inline void chooseMethod(MainWindow& window, const QString& method) {
    auto* combo = child<QComboBox>(window, "methodCombo");
    combo->setCurrentIndex(combo->findData(method));
}

inline void click(MainWindow& window, const char* button) {
    QTest::mouseClick(child<QPushButton>(window, button), Qt::LeftButton);
}

inline QString labelText(MainWindow& window, const char* name) { return child<QLabel>(window, name)->text(); }

// The emulated station of the hardware GUI tests: demo die C behind a
// TSL-570 that tunes at once.
inline devices::EmulatorOptions emulatedStation() {
    devices::EmulatorOptions options;
    options.chip = demoDie("C");
    options.laserModel = "santec-tsl570";
    options.laser.tuneTime = std::chrono::milliseconds(1);
    options.laser.ldOnTime = std::chrono::milliseconds(1);
    options.pacedLinks = false;  // the window's behaviour, not the links' speed, is under test
    return options;
}

// The hardware tab filled in with the emulator's ports, as a user would.
inline void chooseEmulatedPorts(MainWindow& window, const devices::Emulator& emulator) {
    child<QTabWidget>(window, "stationTabs")->setCurrentIndex(1);
    child<QComboBox>(window, "boardPort")->setCurrentText(QString::fromStdString(emulator.boardPath()));
    child<QComboBox>(window, "laserPort")->setCurrentText(QString::fromStdString(emulator.laserPath()));
    auto* model = child<QComboBox>(window, "laserModel");
    model->setCurrentIndex(model->findText("santec-tsl570"));
}

}  // namespace ringalign::ui::test

// Like QTEST_MAIN, but settings, journals and sessions go to a temporary
// directory and the platform is offscreen whatever the environment says.
#define RINGALIGN_GUI_TEST_MAIN(TestClass)                                  \
    int main(int argc, char** argv) {                                       \
        QTemporaryDir home;                                                 \
        qputenv("XDG_CONFIG_HOME", (home.path() + "/config").toUtf8());     \
        qputenv("XDG_DATA_HOME", (home.path() + "/data").toUtf8());         \
        qputenv("QT_QPA_PLATFORM", "offscreen");                            \
        QApplication app(argc, argv);                                       \
        QApplication::setOrganizationName("RingAlign");                     \
        QApplication::setApplicationName("RingAlignTest");                  \
        TestClass test;                                                     \
        return QTest::qExec(&test, argc, argv);                             \
    }
