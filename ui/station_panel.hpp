#pragma once
// The Station box: the simulated wafer (dies, a random chip from a seed, the
// read time) or the hardware's ports, laser model, heater limit and watchdog;
// the station profile; Connect / Disconnect and the coloured state line. It
// says what the user asked for (signals); the window does it through the worker.
#include <QGroupBox>
#include <optional>

#include "station_profile.hpp"

class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QPushButton;
class QSettings;
class QSpinBox;
class QTabWidget;

namespace ringalign::ui {

class ProfilePicker;
class WaferMap;

// Connect on the Hardware tab, as the fields say.
struct HardwareRequest {
    QString boardPort, laserPort, laserModel;
    double voltageLimitV = 0;
    int watchdogMs = 0;  // 0 off, else at least what the board accepts
};

class StationPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit StationPanel(QWidget* parent = nullptr);

    void loadSettings(const QSettings& settings);  // then the profile chosen last
    void saveSettings(QSettings& settings) const;
    // Lists the serial ports again, keeping what was typed (a pty path is never listed).
    void refreshPorts();

    // The coloured state line: disconnected, connecting, connected, aligning, fault.
    void setState(const QString& text, const QString& color);
    QString stateText() const;
    // Connect, the tabs and Disconnect as the station allows.
    void setIdle(bool idle, bool connected);
    // The simulator tab with this die chosen (a click on the wafer, or a test).
    void chooseDie(const QString& die);
    // A board told its DAC's full scale: the heater limit goes up to it.
    void setDacFullScaleV(double volts);

    int readPaceUs() const;
    const std::optional<StationProfile>& profile() const;
    HardwareRequest hardwareRequest() const;
    QPushButton* connectButton() const { return connectButton_; }
    QPushButton* disconnectButton() const { return disconnectButton_; }

signals:
    void demoDieRequested(const QString& die);  // a wafer click, or Connect on the Simulator tab
    void randomChipRequested(quint64 seed);
    void hardwareRequested(const ringalign::ui::HardwareRequest& request);
    void disconnectRequested();
    void readPaceChanged(int us);
    void problem(const QString& what);  // for the status and the log
    void log(const QString& line);

private:
    QWidget* buildSimulatorTab();
    QWidget* buildHardwareTab();

    QTabWidget* tabs_ = nullptr;
    WaferMap* wafer_ = nullptr;
    QSpinBox* seedSpin_ = nullptr;
    QSpinBox* paceSpin_ = nullptr;
    QComboBox* boardPort_ = nullptr;
    QComboBox* laserPort_ = nullptr;
    QComboBox* laserModel_ = nullptr;
    QDoubleSpinBox* voltageLimitSpin_ = nullptr;
    QSpinBox* watchdogSpin_ = nullptr;
    ProfilePicker* profilePicker_ = nullptr;
    QPushButton* connectButton_ = nullptr;
    QPushButton* disconnectButton_ = nullptr;
    QLabel* stateLabel_ = nullptr;
};

}  // namespace ringalign::ui
