// The window's manual heater control: a dock of per-ring codes and voltages,
// applied through the worker (the window never waits for the board), shown
// in the heater plot; the limits are the station's, and a clamp is said.
#include <QDockWidget>
#include <QLabel>
#include <QStatusBar>

#include "heater_panel.hpp"
#include "main_window.hpp"
#include "status_panel.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"

namespace ringalign::ui {

void MainWindow::buildHeaterDock() {
    heaterPanel_ = new HeaterPanel;
    heaterPanel_->setObjectName("heaterPanel");
    auto* dock = new QDockWidget("Heaters", this);
    dock->setObjectName("heaterDock");
    dock->setWidget(heaterPanel_);
    addDockWidget(Qt::LeftDockWidgetArea, dock);
    connect(heaterPanel_, &HeaterPanel::applyRequested, this, &MainWindow::setHeaterCodes);
    connect(worker_, &StationWorker::heatersSet, this, [this](const HeaterSetting& s) {
        busy_ = false;
        showHeaterSetting(s, "the codes typed");
        updateControls();
        emit heatersApplied(true);
    });
}

void MainWindow::setHeaterCodes(const std::vector<double>& codes) {
    if (!station_.connected || running_ || busy_) {
        showError("connect a station (and let any run end) before setting heaters");
        emit heatersApplied(false);
        return;
    }
    busy_ = true;  // until the worker answers (heatersSet or failed)
    updateControls();
    QMetaObject::invokeMethod(worker_, [w = worker_, codes] { w->setHeaters(codes); });
}

void MainWindow::showHeaterSetting(const HeaterSetting& s, const QString& what) {
    shownVoltagesV_ = s.voltagesV;
    codes_ = s.codes;
    plots_->heaters()->setVoltages(s.voltagesV);
    plots_->heaters()->replot();
    heaterPanel_->showCodes(s.codes);
    if (chip_) requestView();
    QStringList text;
    for (double v : s.voltagesV) text << QString::number(v, 'f', 3);
    logLine(QString("Applied %1: heaters at %2 V").arg(what, text.join(", ")));
    if (!s.clampedRings.empty()) {
        QStringList rings;
        for (int i : s.clampedRings)
            rings << QString("R%1 code %2 -> %3").arg(i + 1).arg(s.askedCodes[i], 0, 'f', 0).arg(s.codes[i], 0, 'f', 0);
        const QString note = QString("clamped to the heater limit %1 V: %2")
                                 .arg(station_.voltageLimitV, 0, 'f', 3)
                                 .arg(rings.join(", "));
        statusPanel_->setError(note);
        logLine(note);
        statusBar()->showMessage(note, 10000);
    }
}

}  // namespace ringalign::ui
