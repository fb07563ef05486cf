#include "alignment_panel.hpp"

#include <QComboBox>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLineEdit>
#include <QPushButton>
#include <QSettings>
#include <algorithm>

#include "named_button.hpp"

namespace ringalign::ui {

AlignmentPanel::AlignmentPanel(QWidget* parent) : QGroupBox("Alignment", parent) {
    setObjectName("alignmentPanel");
    auto* form = new QFormLayout(this);
    targetSpin_ = new QDoubleSpinBox;
    targetSpin_->setObjectName("targetSpin");
    targetSpin_->setRange(1260, 1675);  // O to U band: what tunable lasers cover
    targetSpin_->setDecimals(3);
    targetSpin_->setSingleStep(0.1);
    targetSpin_->setValue(1550.6);
    targetSpin_->setSuffix(" nm");
    form->addRow("Target λ", targetSpin_);
    methodCombo_ = new QComboBox;
    methodCombo_->setObjectName("methodCombo");
    methodCombo_->addItem("fast", "fast");
    methodCombo_->addItem("paper", "paper");
    methodCombo_->setItemData(0, "Through-port pass, then fits along each ring (few hundred reads)", Qt::ToolTipRole);
    methodCombo_->setItemData(1, "Coordinate descent then Nelder-Mead (Mak et al. 2015)", Qt::ToolTipRole);
    form->addRow("Method", methodCombo_);
    alignButton_ = namedButton("Align to λ", "alignButton", this);
    alignButton_->setDefault(true);
    abortButton_ = namedButton("Abort", "abortButton", this);
    measureButton_ = namedButton("Measure spectrum", "measureButton", this);
    auto* runRow = new QHBoxLayout;
    runRow->addWidget(alignButton_, 2);
    runRow->addWidget(abortButton_, 1);
    form->addRow(runRow);
    form->addRow(measureButton_);

    holdButton_ = namedButton("Hold", "holdButton", this);
    holdButton_->setToolTip("Align, then keep the filter aligned while the chip drifts (Abort stops; heaters stay)");
    holdSecondsSpin_ = new QDoubleSpinBox;
    holdSecondsSpin_->setObjectName("holdSecondsSpin");
    holdSecondsSpin_->setRange(0, 1e6);
    holdSecondsSpin_->setDecimals(1);
    holdSecondsSpin_->setValue(30);
    holdSecondsSpin_->setSuffix(" s");
    holdSecondsSpin_->setSpecialValueText("until Abort");
    holdSecondsSpin_->setToolTip("How long to hold (simulated time on a simulator)");
    driftEdit_ = new QLineEdit("ramp:1");
    driftEdit_->setObjectName("driftEdit");
    driftEdit_->setToolTip("Simulators: the chip's temperature against time (ramp:K_PER_S, sine:AMPLITUDE_K:PERIOD_S, "
                           "walk:K_PER_SQRT_S, step:K[:AT_S], none)");
    auto* holdRow = new QHBoxLayout;
    holdRow->addWidget(holdButton_, 1);
    holdRow->addWidget(holdSecondsSpin_, 1);
    form->addRow(holdRow);
    form->addRow("Drift (simulator)", driftEdit_);

    connect(alignButton_, &QPushButton::clicked, this, &AlignmentPanel::alignRequested);
    connect(abortButton_, &QPushButton::clicked, this, &AlignmentPanel::abortRequested);
    connect(measureButton_, &QPushButton::clicked, this, &AlignmentPanel::measureRequested);
    connect(holdButton_, &QPushButton::clicked, this, &AlignmentPanel::holdRequested);
    connect(targetSpin_, QOverload<double>::of(&QDoubleSpinBox::valueChanged), this, &AlignmentPanel::targetChanged);
}

void AlignmentPanel::loadSettings(const QSettings& settings) {
    targetSpin_->setValue(settings.value("align/targetNm", 1550.6).toDouble());
    methodCombo_->setCurrentIndex(std::max(0, methodCombo_->findData(settings.value("align/method", "fast").toString())));
}

void AlignmentPanel::saveSettings(QSettings& settings) const {
    settings.setValue("align/targetNm", targetSpin_->value());
    settings.setValue("align/method", method());
}

double AlignmentPanel::targetNm() const { return targetSpin_->value(); }
void AlignmentPanel::setTargetNm(double nm) { targetSpin_->setValue(nm); }
QString AlignmentPanel::method() const { return methodCombo_->currentData().toString(); }

void AlignmentPanel::setMethod(const QString& method) {
    const int index = methodCombo_->findData(method);
    if (index >= 0) methodCombo_->setCurrentIndex(index);
}

double AlignmentPanel::holdSeconds() const { return holdSecondsSpin_->value(); }
QString AlignmentPanel::drift() const { return driftEdit_->text().trimmed(); }

void AlignmentPanel::setHold(double seconds, const QString& drift) {
    holdSecondsSpin_->setValue(seconds);
    driftEdit_->setText(drift);
}

void AlignmentPanel::setState(bool connected, bool idle, bool running, bool abortable) {
    alignButton_->setEnabled(idle && connected);
    measureButton_->setEnabled(idle && connected);
    holdButton_->setEnabled(idle && connected);
    abortButton_->setEnabled(abortable);
    targetSpin_->setEnabled(!running);
    methodCombo_->setEnabled(!running);
}

}  // namespace ringalign::ui
