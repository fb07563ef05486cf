// The window's hold: started from the Alignment box's Hold, the strip charts
// in a dock, the lock state in the status line.
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QFormLayout>
#include <QHBoxLayout>
#include <QLabel>
#include <QLineEdit>
#include <QPushButton>

#include "alignment_panel.hpp"
#include "drift.hpp"
#include "error.hpp"
#include "hold_charts.hpp"
#include "heater_panel.hpp"
#include "hold_run.hpp"
#include "main_window.hpp"
#include "session_controller.hpp"
#include "status_panel.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"

namespace ringalign::ui {

void MainWindow::buildHoldDock() {
    holdCharts_ = new HoldCharts;
    auto* dock = new QDockWidget("Hold", this);
    dock->setObjectName("holdDock");
    dock->setWidget(holdCharts_);
    holdCharts_->setMinimumWidth(460);
    addDockWidget(Qt::RightDockWidgetArea, dock);
    dock->hide();  // until a hold starts
}

void MainWindow::setHold(double seconds, const QString& drift) { alignmentPanel_->setHold(seconds, drift); }

void MainWindow::startHold() {
    if (!station_.connected || running_ || busy_) return;
    const QString drift = station_.chip ? alignmentPanel_->drift() : QString();
    try {
        parseDriftProfile(drift.toStdString());
    } catch (const InputError& e) {
        showError(e.what());
        return;
    }
    runTargetNm_ = alignmentPanel_->targetNm();
    running_ = true;
    statusPanel_->startRun("holding…");
    holdCharts_->clear(station_.ringCount);
    if (auto* dock = findChild<QDockWidget*>("holdDock")) dock->show();
    updateControls();
    setState(QString("Aligning, then holding: %1").arg(station_.description), "#b8860b");
    lastJournal_ = SessionController::journalPathForNewRun();
    const double target = runTargetNm_, seconds = alignmentPanel_->holdSeconds();
    logLine(QString("Hold at %1 nm for %2 (drift %3, journal %4)")
                .arg(target, 0, 'f', 3)
                .arg(seconds > 0 ? QString("%1 s").arg(seconds) : QString("until Abort"))
                .arg(drift.isEmpty() ? QString("none") : drift, lastJournal_));
    const QString journal = lastJournal_;
    QMetaObject::invokeMethod(worker_, [w = worker_, target, seconds, drift, journal] {
        w->hold(target, seconds, drift, journal);
    });
}

bool MainWindow::applyCodesFromSession(const QString& path) {
    if (!station_.connected || running_ || busy_) {
        showError("connect a station (and let any run end) before applying codes");
        return false;
    }
    try {
        const SessionSettings settings = sessionSettings(path.toStdString(), station_.ringCount);
        HeaterSetting applied;
        QString error;
        QMetaObject::invokeMethod(
            worker_,
            [&] {
                try {
                    applied = worker_->applyCodes(settings.codes);
                } catch (const std::exception& e) {
                    error = e.what();
                }
            },
            Qt::BlockingQueuedConnection);
        if (!error.isEmpty()) throw InputError(error.toStdString());
        showHeaterSetting(applied, QString("the codes of %1").arg(path));
        return true;
    } catch (const std::exception& e) {
        showError(QString("cannot apply codes: %1").arg(e.what()));
        return false;
    }
}

void MainWindow::onHoldProgress(const HoldTrace& trace) {
    holdCharts_->append(trace);
    if (!trace.samples.empty()) {
        shownVoltagesV_ = trace.samples.back().voltagesV;
        plots_->heaters()->setVoltages(shownVoltagesV_);
    }
    if (!trace.state.isEmpty()) {
        statusPanel_->setStage(trace.state);
        if (running_) setState(QString("%1: %2").arg(trace.state, station_.description), "#2e8b57");
    }
}

void MainWindow::onHoldFinished(const HoldOutcome& outcome) {
    running_ = false;
    lastAbortLatencyMs_ = outcome.abortLatencyMs;
    if (!outcome.voltagesV.empty()) shownVoltagesV_ = outcome.voltagesV;
    heaterPanel_->showVoltages(shownVoltagesV_);
    if (!outcome.error.isEmpty()) showError(outcome.error);
    statusPanel_->setResult(outcome.error.isEmpty() ? outcome.summary : "hold failed");
    if (station_.connected) setState(QString("Connected: %1 (heaters as the hold left them)").arg(station_.description), "#2e8b57");
    updateControls();
    emit holdFinished(outcome.held);
}

}  // namespace ringalign::ui
