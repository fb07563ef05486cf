#pragma once
// Manual heater control: one row per ring with its DAC code and its heater
// voltage (either may be typed; the other follows), and Apply. The entries
// run up to the DAC's full scale so that a value past the configured limit
// can be typed: the station clamps it to the limit and the window says so.
#include <QWidget>
#include <vector>

class QDoubleSpinBox;
class QGridLayout;
class QLabel;
class QPushButton;
class QSpinBox;

namespace ringalign::ui {

class HeaterPanel : public QWidget {
    Q_OBJECT
public:
    explicit HeaterPanel(QWidget* parent = nullptr);

    // Rows for a station: codes 0..codeMax drive 0..vMaxV (linear DACs); no
    // heater goes past limitV. ringCount 0: no station, no rows.
    void setStation(int ringCount, double codeMax, double vMaxV, double limitV);
    // Shows what the heaters are at (after a connect, run, hold or apply).
    void showCodes(const std::vector<double>& codes);
    void showVoltages(const std::vector<double>& voltagesV);
    // The codes the rows ask for now (from the code column).
    std::vector<double> askedCodes() const;
    // The code nearest a voltage (the DACs are linear), within 0..codeMax.
    int codeForVoltage(double voltageV) const;

signals:
    void applyRequested(const std::vector<double>& codes);

private:
    QGridLayout* grid_;
    QLabel* limitLabel_;
    QPushButton* applyButton_;
    std::vector<QSpinBox*> codeSpins_;
    std::vector<QDoubleSpinBox*> voltageSpins_;
    std::vector<QWidget*> rowWidgets_;
    double codeMax_ = 0, vMaxV_ = 0;
};

}  // namespace ringalign::ui
