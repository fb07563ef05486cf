#pragma once
// The Alignment box: the target wavelength, the method, Align / Abort /
// Measure spectrum, and the hold (its duration and, on simulators, the chip's
// drift). It says what the user asked (signals); the window does it through
// the worker and tells the box which controls work now (setState).
#include <QGroupBox>

class QComboBox;
class QDoubleSpinBox;
class QLineEdit;
class QPushButton;
class QSettings;

namespace ringalign::ui {

class AlignmentPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit AlignmentPanel(QWidget* parent = nullptr);

    void loadSettings(const QSettings& settings);  // target and method of the last launch
    void saveSettings(QSettings& settings) const;

    double targetNm() const;
    void setTargetNm(double nm);
    QString method() const;               // "fast" or "paper"
    void setMethod(const QString& method);  // an unknown name leaves the choice as it is
    double holdSeconds() const;           // 0: until Abort
    QString drift() const;                // as typed, trimmed ("ramp:1")
    void setHold(double seconds, const QString& drift);

    // connected: a station is there; idle: no run, hold, connect or sweep in
    // flight; running: a run or hold (target and method stay as it took them);
    // abortable: something Abort stops (a run, a hold, a Measure).
    void setState(bool connected, bool idle, bool running, bool abortable);

    QPushButton* alignButton() const { return alignButton_; }
    QPushButton* abortButton() const { return abortButton_; }
    QPushButton* measureButton() const { return measureButton_; }
    QPushButton* holdButton() const { return holdButton_; }

signals:
    void alignRequested();
    void abortRequested();
    void measureRequested();
    void holdRequested();
    void targetChanged(double nm);

private:
    QDoubleSpinBox* targetSpin_;
    QComboBox* methodCombo_;
    QPushButton* alignButton_;
    QPushButton* abortButton_;
    QPushButton* measureButton_;
    QPushButton* holdButton_;
    QDoubleSpinBox* holdSecondsSpin_;
    QLineEdit* driftEdit_;
};

}  // namespace ringalign::ui
