#include "heater_panel.hpp"

#include <QDoubleSpinBox>
#include <QGridLayout>
#include <QLabel>
#include <QPushButton>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QVBoxLayout>
#include <algorithm>
#include <cmath>

namespace ringalign::ui {

HeaterPanel::HeaterPanel(QWidget* parent) : QWidget(parent) {
    auto* layout = new QVBoxLayout(this);
    limitLabel_ = new QLabel("Connect a station to set its heaters by hand.");
    limitLabel_->setObjectName("heaterLimitLabel");
    limitLabel_->setWordWrap(true);
    layout->addWidget(limitLabel_);
    grid_ = new QGridLayout;
    layout->addLayout(grid_);
    applyButton_ = new QPushButton("Apply");
    applyButton_->setObjectName("applyHeatersButton");
    applyButton_->setToolTip("Drive these codes now (each clamped to the heater limit)");
    layout->addWidget(applyButton_);
    layout->addStretch(1);
    connect(applyButton_, &QPushButton::clicked, this, [this] { emit applyRequested(askedCodes()); });
    applyButton_->setEnabled(false);
}

int HeaterPanel::codeForVoltage(double voltageV) const {
    if (!(vMaxV_ > 0)) return 0;
    return static_cast<int>(std::lround(std::clamp(voltageV / vMaxV_, 0.0, 1.0) * codeMax_));
}

void HeaterPanel::setStation(int ringCount, double codeMax, double vMaxV, double limitV) {
    for (QWidget* w : rowWidgets_) delete w;
    rowWidgets_.clear();
    codeSpins_.clear();
    voltageSpins_.clear();
    codeMax_ = codeMax;
    vMaxV_ = vMaxV;
    applyButton_->setEnabled(ringCount > 0);
    if (ringCount <= 0) {
        limitLabel_->setText("Connect a station to set its heaters by hand.");
        return;
    }
    const int limitCode = static_cast<int>(std::floor(limitV / vMaxV * codeMax + 1e-9));
    limitLabel_->setText(QString("Limit %1 V (code %2 of %3): a higher entry is clamped to it.")
                             .arg(limitV, 0, 'f', 3)
                             .arg(limitCode)
                             .arg(static_cast<int>(codeMax)));
    for (const char* title : {"Ring", "Code", "Voltage"}) {
        auto* label = new QLabel(QString("<b>%1</b>").arg(title));
        grid_->addWidget(label, 0, static_cast<int>(rowWidgets_.size()));
        rowWidgets_.push_back(label);
    }
    for (int i = 0; i < ringCount; ++i) {
        auto* name = new QLabel(QString("R%1").arg(i + 1));
        auto* code = new QSpinBox;
        code->setObjectName(QString("heaterCode%1").arg(i + 1));
        code->setRange(0, static_cast<int>(codeMax));
        auto* volts = new QDoubleSpinBox;
        volts->setObjectName(QString("heaterVoltage%1").arg(i + 1));
        volts->setRange(0, vMaxV);
        volts->setDecimals(3);
        volts->setSingleStep(vMaxV / codeMax);
        volts->setSuffix(" V");
        // Either column may be typed; the other follows (the code is what is applied).
        connect(code, QOverload<int>::of(&QSpinBox::valueChanged), this, [this, volts](int c) {
            const QSignalBlocker block(volts);
            volts->setValue(c * vMaxV_ / codeMax_);
        });
        connect(volts, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, [this, code](double v) {
            const QSignalBlocker block(code);
            code->setValue(codeForVoltage(v));
        });
        grid_->addWidget(name, i + 1, 0);
        grid_->addWidget(code, i + 1, 1);
        grid_->addWidget(volts, i + 1, 2);
        rowWidgets_.insert(rowWidgets_.end(), {name, code, volts});
        codeSpins_.push_back(code);
        voltageSpins_.push_back(volts);
    }
}

void HeaterPanel::showCodes(const std::vector<double>& codes) {
    for (size_t i = 0; i < codes.size() && i < codeSpins_.size(); ++i) {
        const QSignalBlocker a(codeSpins_[i]), b(voltageSpins_[i]);
        codeSpins_[i]->setValue(static_cast<int>(std::lround(codes[i])));
        voltageSpins_[i]->setValue(codes[i] * vMaxV_ / codeMax_);
    }
}

void HeaterPanel::showVoltages(const std::vector<double>& voltagesV) {
    if (!(vMaxV_ > 0)) return;
    std::vector<double> codes;
    for (double v : voltagesV) codes.push_back(v / vMaxV_ * codeMax_);
    showCodes(codes);
}

std::vector<double> HeaterPanel::askedCodes() const {
    std::vector<double> codes;
    for (QSpinBox* spin : codeSpins_) codes.push_back(spin->value());
    return codes;
}

}  // namespace ringalign::ui
