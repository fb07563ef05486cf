#include "station_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QPushButton>
#include <QSettings>
#include <QSpinBox>
#include <QTabWidget>
#include <QToolButton>
#include <QVBoxLayout>
#include <algorithm>

#include "hardware_station.hpp"
#include "named_button.hpp"
#include "profile_picker.hpp"
#include "transport.hpp"
#include "wafer_map.hpp"

namespace ringalign::ui {

namespace {
constexpr double kDefaultDacFullScaleV = 3.0;  // the board's MAX509 at its 3 V reference (PROTOCOL.md)
constexpr int kWatchdogMinMs = 50, kWatchdogMaxMs = 600000;  // what the board's WDOG accepts (0: off)
}  // namespace

StationPanel::StationPanel(QWidget* parent) : QGroupBox("Station", parent) {
    setObjectName("stationPanel");
    auto* layout = new QVBoxLayout(this);
    tabs_ = new QTabWidget;
    tabs_->setObjectName("stationTabs");
    tabs_->addTab(buildSimulatorTab(), "Simulator");
    tabs_->addTab(buildHardwareTab(), "Hardware");
    layout->addWidget(tabs_);

    profilePicker_ = new ProfilePicker;
    auto* profileForm = new QFormLayout;
    profileForm->addRow("&Profile", profilePicker_);
    layout->addLayout(profileForm);
    profilePicker_->setBaseline([this] {
        StationProfile baseline;  // the built-in settings, with the limits the hardware tab holds now
        baseline.heaterLimitV = std::max(0.01, voltageLimitSpin_->value());
        baseline.watchdogMs = watchdogSpin_->value();
        return baseline;
    });
    connect(profilePicker_, &ProfilePicker::profileChosen, this, [this](const std::optional<StationProfile>& p) {
        if (!p) return;
        voltageLimitSpin_->setValue(std::min(p->heaterLimitV, voltageLimitSpin_->maximum()));
        watchdogSpin_->setValue(p->watchdogMs);
    });
    connect(profilePicker_, &ProfilePicker::problem, this, &StationPanel::problem);
    connect(profilePicker_, &ProfilePicker::saved, this,
            [this](const QString& path) { emit log(QString("Saved station profile to %1").arg(path)); });

    auto* connectRow = new QHBoxLayout;
    connectButton_ = namedButton("Connect", "connectButton", this);
    disconnectButton_ = namedButton("Disconnect", "disconnectButton", this);
    connectRow->addWidget(connectButton_);
    connectRow->addWidget(disconnectButton_);
    layout->addLayout(connectRow);
    stateLabel_ = new QLabel;
    stateLabel_->setObjectName("stateLabel");
    stateLabel_->setAlignment(Qt::AlignCenter);
    stateLabel_->setWordWrap(true);
    layout->addWidget(stateLabel_);

    connect(connectButton_, &QPushButton::clicked, this, [this] {
        if (tabs_->currentIndex() == 0)
            emit demoDieRequested(wafer_->selectedDie());
        else
            emit hardwareRequested(hardwareRequest());
    });
    connect(disconnectButton_, &QPushButton::clicked, this, &StationPanel::disconnectRequested);
}

QWidget* StationPanel::buildSimulatorTab() {
    auto* simTab = new QWidget;
    auto* simLayout = new QVBoxLayout(simTab);
    wafer_ = new WaferMap;
    simLayout->addWidget(wafer_, 1);
    auto* simForm = new QFormLayout;
    auto* randomRow = new QHBoxLayout;
    seedSpin_ = new QSpinBox;
    seedSpin_->setObjectName("seedSpin");
    seedSpin_->setRange(1, 999999);
    seedSpin_->setValue(1234);
    seedSpin_->setToolTip("Seed of a randomly made chip (reproducible)");
    auto* randomButton = namedButton("Random chip", "randomChipButton", simTab);
    randomButton->setToolTip("Connect to a random chip of the paper's design made from the seed");
    randomRow->addWidget(seedSpin_, 1);
    randomRow->addWidget(randomButton);
    simForm->addRow("Seed", randomRow);
    paceSpin_ = new QSpinBox;
    paceSpin_->setObjectName("paceSpin");
    paceSpin_->setRange(0, 20000);
    paceSpin_->setSingleStep(100);
    paceSpin_->setValue(300);
    paceSpin_->setSuffix(" µs");
    paceSpin_->setToolTip("Time one simulated read takes (the paper's board: about a millisecond)");
    simForm->addRow("Read time", paceSpin_);
    simLayout->addLayout(simForm);
    connect(paceSpin_, QOverload<int>::of(&QSpinBox::valueChanged), this, &StationPanel::readPaceChanged);
    connect(wafer_, &WaferMap::dieClicked, this, &StationPanel::demoDieRequested);
    connect(randomButton, &QPushButton::clicked, this,
            [this] { emit randomChipRequested(static_cast<quint64>(seedSpin_->value())); });
    return simTab;
}

QWidget* StationPanel::buildHardwareTab() {
    auto* hwTab = new QWidget;
    auto* hwForm = new QFormLayout(hwTab);
    boardPort_ = new QComboBox;
    boardPort_->setObjectName("boardPort");
    boardPort_->setEditable(true);
    laserPort_ = new QComboBox;
    laserPort_->setObjectName("laserPort");
    laserPort_->setEditable(true);
    laserModel_ = new QComboBox;
    laserModel_->setObjectName("laserModel");
    for (const std::string& model : devices::laserModelNames()) laserModel_->addItem(QString::fromStdString(model));
    auto* refresh = new QToolButton;
    refresh->setObjectName("refreshPorts");
    refresh->setText("Refresh");
    refresh->setToolTip("List the serial ports again");
    connect(refresh, &QToolButton::clicked, this, &StationPanel::refreshPorts);
    hwForm->addRow("Board port", boardPort_);
    hwForm->addRow("Laser port", laserPort_);
    hwForm->addRow("Laser model", laserModel_);
    voltageLimitSpin_ = new QDoubleSpinBox;
    voltageLimitSpin_->setObjectName("voltageLimitSpin");
    voltageLimitSpin_->setRange(0, kDefaultDacFullScaleV);  // to the DAC's full scale, once a board told it
    voltageLimitSpin_->setDecimals(2);
    voltageLimitSpin_->setSingleStep(0.1);
    voltageLimitSpin_->setValue(kDefaultDacFullScaleV);
    voltageLimitSpin_->setSuffix(" V");
    voltageLimitSpin_->setToolTip("Highest voltage any heater gets, whatever a method asks (the board's own "
                                  "limit applies too; full scale: the board's limit only). Applied at Connect.");
    hwForm->addRow("Heater limit", voltageLimitSpin_);
    watchdogSpin_ = new QSpinBox;
    watchdogSpin_->setObjectName("watchdogSpin");
    watchdogSpin_->setRange(0, kWatchdogMaxMs);
    watchdogSpin_->setSingleStep(1000);
    watchdogSpin_->setValue(devices::HardwareStationOptions{}.watchdogMs);
    watchdogSpin_->setSuffix(" ms");
    watchdogSpin_->setSpecialValueText("off");
    watchdogSpin_->setToolTip("The board switches every heater off when it hears nothing from this computer for "
                              "this long while connected (a crash or a pulled cable leaves the chip unpowered). "
                              "Longer than the laser takes to settle; 0: off. Applied at Connect.");
    connect(watchdogSpin_, &QSpinBox::editingFinished, this, [this] {
        // The board accepts 50 ms and more.
        if (watchdogSpin_->value() > 0 && watchdogSpin_->value() < kWatchdogMinMs) watchdogSpin_->setValue(kWatchdogMinMs);
    });
    hwForm->addRow("Watchdog", watchdogSpin_);
    hwForm->addRow("", refresh);
    return hwTab;
}

void StationPanel::loadSettings(const QSettings& settings) {
    boardPort_->setCurrentText(settings.value("station/boardPort").toString());
    laserPort_->setCurrentText(settings.value("station/laserPort").toString());
    const int model = laserModel_->findText(settings.value("station/laserModel").toString());
    laserModel_->setCurrentIndex(std::max(0, model));
    tabs_->setCurrentIndex(settings.value("station/tab", 0).toInt() == 1 ? 1 : 0);
    const QString die = settings.value("station/die", "A").toString();
    wafer_->selectDie(die.isEmpty() ? "A" : die);
    paceSpin_->setValue(settings.value("station/readTimeUs", paceSpin_->value()).toInt());
    voltageLimitSpin_->setMaximum(settings.value("station/dacFullScaleV", kDefaultDacFullScaleV).toDouble());
    profilePicker_->restoreChoice();  // first: the limits as last shown (below) win over the profile's
    voltageLimitSpin_->setValue(settings.value("station/voltageLimitV", voltageLimitSpin_->maximum()).toDouble());
    watchdogSpin_->setValue(settings.value("station/watchdogMs", watchdogSpin_->value()).toInt());
}

void StationPanel::saveSettings(QSettings& settings) const {
    settings.setValue("station/boardPort", boardPort_->currentText());
    settings.setValue("station/laserPort", laserPort_->currentText());
    settings.setValue("station/laserModel", laserModel_->currentText());
    settings.setValue("station/tab", tabs_->currentIndex());
    settings.setValue("station/die", wafer_->selectedDie());
    settings.setValue("station/readTimeUs", paceSpin_->value());
    settings.setValue("station/dacFullScaleV", voltageLimitSpin_->maximum());
    settings.setValue("station/voltageLimitV", voltageLimitSpin_->value());
    settings.setValue("station/watchdogMs", watchdogSpin_->value());
}

void StationPanel::refreshPorts() {
    const QString board = boardPort_->currentText(), laser = laserPort_->currentText();
    boardPort_->clear();
    laserPort_->clear();
    try {
        for (const auto& port : devices::listSerialPorts()) {
            const QString label = QString::fromStdString(port.path);
            const QString tip = QString::fromStdString(port.description);
            boardPort_->addItem(label);
            boardPort_->setItemData(boardPort_->count() - 1, tip, Qt::ToolTipRole);
            laserPort_->addItem(label);
            laserPort_->setItemData(laserPort_->count() - 1, tip, Qt::ToolTipRole);
        }
    } catch (const std::exception& e) {
        emit log(QString("Could not list serial ports: %1").arg(e.what()));
    }
    boardPort_->setCurrentText(board);
    laserPort_->setCurrentText(laser);
}

void StationPanel::setState(const QString& text, const QString& color) {
    stateLabel_->setText(text);
    stateLabel_->setStyleSheet(QString("QLabel { background: %1; color: white; border-radius: 4px; padding: 5px; "
                                       "font-weight: bold; }")
                                   .arg(color));
}

QString StationPanel::stateText() const { return stateLabel_->text(); }

void StationPanel::setIdle(bool idle, bool connected) {
    connectButton_->setEnabled(idle);
    disconnectButton_->setEnabled(idle && connected);
    tabs_->setEnabled(idle);
}

void StationPanel::chooseDie(const QString& die) {
    tabs_->setCurrentIndex(0);
    wafer_->selectDie(die);
}

void StationPanel::setDacFullScaleV(double volts) { voltageLimitSpin_->setMaximum(volts); }

int StationPanel::readPaceUs() const { return paceSpin_->value(); }

const std::optional<StationProfile>& StationPanel::profile() const { return profilePicker_->profile(); }

HardwareRequest StationPanel::hardwareRequest() const {
    HardwareRequest r;
    r.boardPort = boardPort_->currentText().trimmed();
    r.laserPort = laserPort_->currentText().trimmed();
    r.laserModel = laserModel_->currentText();
    r.voltageLimitV = voltageLimitSpin_->value();
    r.watchdogMs = watchdogSpin_->value() > 0 ? std::max(watchdogSpin_->value(), kWatchdogMinMs) : 0;
    return r;
}

}  // namespace ringalign::ui
