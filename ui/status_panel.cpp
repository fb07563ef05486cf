#include "status_panel.hpp"

#include <QFormLayout>
#include <QLabel>
#include <cmath>

namespace ringalign::ui {

namespace {

// A run's limits (the rings a heater voltage limit kept from resonance), for the result label.
QString limitsText(const std::vector<SessionResult::Limit>& limits) {
    if (limits.empty()) return {};
    QStringList rings;
    for (const SessionResult::Limit& l : limits) rings << QString("ring %1 needs up to %2 V").arg(l.ring).arg(l.fullFsrV, 0, 'f', 2);
    return QString(": %1 V limit (%2)").arg(limits.back().limitV, 0, 'f', 2).arg(rings.join(", "));
}

const QString kNone = QString::fromUtf8("—");
}

QString formatFigure(double value, int decimals, const QString& unit) {
    return std::isfinite(value) ? QString("%1 %2").arg(value, 0, 'f', decimals).arg(unit) : kNone;
}

StatusPanel::StatusPanel(QWidget* parent) : QGroupBox("Status", parent) {
    setObjectName("statusPanel");
    auto* form = new QFormLayout(this);
    auto make = [&](const QString& label, const QString& name) {
        auto* value = new QLabel(kNone);
        value->setObjectName(name);
        value->setWordWrap(name == "errorLabel");  // only an error message may be long
        value->setTextInteractionFlags(Qt::TextSelectableByMouse);
        form->addRow(label, value);
        return value;
    };
    stage_ = make("Stage", "stageLabel");
    reads_ = make("Reads", "readsLabel");
    elapsed_ = make("Elapsed", "elapsedLabel");
    result_ = make("Result", "resultLabel");
    passband_ = make("Passband", "passbandLabel");
    centre_ = make("Centre", "centreLabel");
    band_ = make("1 dB band", "bandLabel");
    error_ = make("Last error", "errorLabel");
    error_->setStyleSheet("color: #b00020;");
}

void StatusPanel::startRun(const QString& result) {
    error_->setText(kNone);
    result_->setText(result);
    passband_->setText(kNone);
    centre_->setText(kNone);
    band_->setText(kNone);
}

void StatusPanel::setStage(const QString& stage) { stage_->setText(stage.isEmpty() ? kNone : stage); }

void StatusPanel::setProgress(const QString& stage, long reads, double elapsedS) {
    setStage(stage);
    reads_->setText(QString::number(reads));
    elapsed_->setText(QString("%1 s").arg(elapsedS, 0, 'f', 2));
}

void StatusPanel::clearProgress() {
    stage_->setText(kNone);
    reads_->setText("0");
    elapsed_->setText("0 s");
}

void StatusPanel::setResult(const QString& result) { result_->setText(result); }

void StatusPanel::setError(const QString& what) { error_->setText(what.isEmpty() ? kNone : what); }

QString StatusPanel::error() const { return error_->text() == kNone ? QString() : error_->text(); }

void StatusPanel::showSession(const Session& session, const SessionResult& result) {
    const PassbandMetrics& m = session.metricsAfter;
    if (session.reads.empty()) {
        stage_->setText(kNone);
        reads_->setText("0");
        elapsed_->setText(kNone);
    } else {
        setProgress(QString::fromStdString(session.reads.back().stage), static_cast<long>(session.reads.size()),
                    session.reads.back().timeS);
    }
    // A journal is a run that never reached its end, whatever its header says.
    result_->setText(!session.complete ? "cut off" : result.success ? "aligned" : "not aligned" + limitsText(result.limits));
    passband_->setText(QString("IL %1, ripple %2").arg(formatFigure(m.insertionLossDb, 2, "dB"), formatFigure(m.rippleDb, 2, "dB")));
    centre_->setText(formatFigure(m.centerNm, 3, "nm"));
    band_->setText(formatFigure(m.bw1dbNm, 3, "nm"));
    if (!result.error.empty()) error_->setText(QString::fromStdString(result.error));
}

}  // namespace ringalign::ui
