#include "profile_dialog.hpp"

#include <QDialogButtonBox>
#include <QDoubleSpinBox>
#include <QFileInfo>
#include <QFormLayout>
#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>
#include <QMessageBox>
#include <QRegularExpressionValidator>
#include <QSpinBox>
#include <QVBoxLayout>

namespace ringalign::ui {

namespace {

QDoubleSpinBox* number(const QString& name, double lowest, double highest, int decimals, const QString& suffix) {
    auto* spin = new QDoubleSpinBox;
    spin->setObjectName(name);
    spin->setRange(lowest, highest);
    spin->setDecimals(decimals);
    spin->setSuffix(suffix);
    return spin;
}

QSpinBox* whole(const QString& name, int lowest, int highest, const QString& suffix = QString()) {
    auto* spin = new QSpinBox;
    spin->setObjectName(name);
    spin->setRange(lowest, highest);
    spin->setSuffix(suffix);
    return spin;
}

}  // namespace

ProfileDialog::ProfileDialog(const StationProfile& start, const QString& directory, QWidget* parent)
    : QDialog(parent), directory_(directory) {
    using L = ProfileLimits;
    setObjectName("profileDialog");
    setWindowTitle("Save station profile");
    auto* layout = new QVBoxLayout(this);
    auto* top = new QFormLayout;
    nameEdit_ = new QLineEdit(QString::fromStdString(start.name));
    nameEdit_->setObjectName("profileNameEdit");
    nameEdit_->setPlaceholderText("probe station 2, 1550 nm");
    nameEdit_->setValidator(new QRegularExpressionValidator(QRegularExpression("[A-Za-z0-9_.-][A-Za-z0-9 _.-]{0,63}"), nameEdit_));
    nameEdit_->setToolTip("Letters, digits, spaces, '-', '_', '.': the file NAME.json, and --profile NAME");
    top->addRow("&Name", nameEdit_);
    laserPower_ = number("laserPowerSpin", 0.001, 1000, 3, " mW");
    top->addRow("&Laser power", laserPower_);
    layout->addLayout(top);

    auto* detectorBox = new QGroupBox("Detector chain");
    auto* detector = new QFormLayout(detectorBox);
    tap_ = number("tapSpin", 0.001, 1, 3, "");
    couplerLoss_ = number("couplerLossSpin", 0, 60, 2, " dB");
    responsivity_ = number("responsivitySpin", 0.01, 10, 3, " A/W");
    dropGain_ = number("dropGainSpin", 1, 1e9, 0, " Ω");
    thruGain_ = number("thruGainSpin", 1, 1e9, 0, " Ω");
    adcBits_ = whole("adcBitsSpin", 1, 24, " bits");
    adcFullScale_ = number("adcFullScaleSpin", 0.01, 100, 3, " V");
    samples_ = whole("samplesSpin", 1, L::kMaxSamplesPerRead);
    detector->addRow("Monitor &tap", tap_);
    detector->addRow("&Coupler loss", couplerLoss_);
    detector->addRow("&Responsivity", responsivity_);
    detector->addRow("&Drop transimpedance", dropGain_);
    detector->addRow("Thro&ugh transimpedance", thruGain_);
    detector->addRow("ADC &bits", adcBits_);
    detector->addRow("ADC &full scale", adcFullScale_);
    detector->addRow("&Averaging (samples per read)", samples_);
    layout->addWidget(detectorBox);

    auto* sweepBox = new QGroupBox("Spectra and heaters");
    auto* sweep = new QFormLayout(sweepBox);
    halfWidth_ = number("halfWidthSpin", 0.01, L::kMaxHalfWidthNm, 3, " nm");
    halfWidth_->setPrefix("± ");
    halfWidth_->setToolTip("Spectra before and after a run cover the target ± this");
    points_ = whole("pointsSpin", L::kMinPoints, L::kMaxPoints);
    speed_ = number("speedSpin", 0, L::kMaxSpeedNmPerS, 2, " nm/s");
    speed_->setSpecialValueText("automatic");
    speed_->setToolTip("A swept laser's speed; automatic: the fastest whose trigger pulses the board still captures");
    heaterLimit_ = number("profileHeaterLimitSpin", 0.01, L::kMaxHeaterLimitV, 2, " V");
    watchdog_ = whole("profileWatchdogSpin", 0, L::kMaxWatchdogMs, " ms");
    watchdog_->setSpecialValueText("off");
    watchdog_->setSingleStep(1000);
    sweep->addRow("&Span", halfWidth_);
    sweep->addRow("&Points", points_);
    sweep->addRow("S&weep speed", speed_);
    sweep->addRow("&Heater limit", heaterLimit_);
    sweep->addRow("&Watchdog", watchdog_);
    layout->addWidget(sweepBox);

    problem_ = new QLabel;
    problem_->setObjectName("profileProblem");
    problem_->setWordWrap(true);
    problem_->setStyleSheet("color: #b00020;");
    problem_->hide();
    layout->addWidget(problem_);
    auto* buttons = new QDialogButtonBox(QDialogButtonBox::Save | QDialogButtonBox::Cancel);
    connect(buttons, &QDialogButtonBox::accepted, this, &ProfileDialog::accept);
    connect(buttons, &QDialogButtonBox::rejected, this, &ProfileDialog::reject);
    layout->addWidget(buttons);

    laserPower_->setValue(start.laserPowerMw);
    tap_->setValue(start.detector.tapFraction);
    couplerLoss_->setValue(start.detector.couplerLossDb);
    responsivity_->setValue(start.detector.responsivityAPerW);
    dropGain_->setValue(start.detector.transimpedanceOhm);
    thruGain_->setValue(start.detector.thruTransimpedanceOhm);
    adcBits_->setValue(start.detector.adcBits);
    adcFullScale_->setValue(start.detector.adcFullScaleV);
    samples_->setValue(start.detector.samplesPerRead);
    halfWidth_->setValue(start.sweepHalfWidthNm);
    points_->setValue(start.sweepPoints);
    speed_->setValue(start.sweepSpeedNmPerS);
    heaterLimit_->setValue(start.heaterLimitV);
    watchdog_->setValue(start.watchdogMs);
}

StationProfile ProfileDialog::profile() const {
    StationProfile p;
    p.name = nameEdit_->text().trimmed().toStdString();
    p.laserPowerMw = laserPower_->value();
    p.detector.laserPowerMw = p.laserPowerMw;
    p.detector.tapFraction = tap_->value();
    p.detector.couplerLossDb = couplerLoss_->value();
    p.detector.responsivityAPerW = responsivity_->value();
    p.detector.transimpedanceOhm = dropGain_->value();
    p.detector.thruTransimpedanceOhm = thruGain_->value();
    p.detector.adcBits = adcBits_->value();
    p.detector.adcFullScaleV = adcFullScale_->value();
    p.detector.samplesPerRead = samples_->value();
    p.sweepHalfWidthNm = halfWidth_->value();
    p.sweepPoints = points_->value();
    p.sweepSpeedNmPerS = speed_->value();
    p.heaterLimitV = heaterLimit_->value();
    p.watchdogMs = watchdog_->value();
    return p;
}

void ProfileDialog::accept() {
    const StationProfile p = profile();
    try {
        p.validate();
        const QString path = directory_ + "/" + QString::fromStdString(p.name) + ".json";
        if (QFileInfo::exists(path) &&
            QMessageBox::question(this, "Replace profile",
                                  QString("A profile named \"%1\" exists. Replace it?").arg(QString::fromStdString(p.name)),
                                  QMessageBox::Yes | QMessageBox::No, QMessageBox::No) != QMessageBox::Yes)
            return;
        savedPath_ = QString::fromStdString(saveProfile(p, directory_.toStdString()));
    } catch (const std::exception& e) {
        problem_->setText(e.what());  // the dialog stays open with what was typed
        problem_->show();
        return;
    }
    QDialog::accept();
}

}  // namespace ringalign::ui
