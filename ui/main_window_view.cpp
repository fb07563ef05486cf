// What the window draws of a session (a run's end, or one opened from a
// file) and of the worker's views outside runs: the plots only draw, the
// physics (map, phases) comes from StationWorker::computeView. Part of MainWindow.
#include <cmath>

#include "alignment_panel.hpp"
#include "chip.hpp"
#include "main_window.hpp"
#include "plot_deck.hpp"
#include "plots.hpp"
#include "sample_panel.hpp"
#include "session_result.hpp"
#include "status_panel.hpp"

namespace ringalign::ui {

void MainWindow::resetRunPlots() {
    plots_->clearReads();
    // The spectrum before the run stays, dimmed, for comparison.
    if (!plots_->spectrum()->currentSpectrum().empty()) plots_->spectrum()->setInitialSpectrum(plots_->spectrum()->currentSpectrum());
    plots_->spectrum()->setReferenceNm(running_ ? runTargetNm_ : alignmentPanel_->targetNm());
    statusPanel_->clearProgress();
}

void MainWindow::requestView(const std::vector<std::vector<double>>& readCodes) {
    ViewRequest request;
    request.serial = ++viewSerial_;  // an answer to an older request is no longer drawn
    request.chip = chip_;
    request.designModel = !chip_ && station_.connected;
    // during a run the snapshots carry the map (StationWorker::setMapRings); the worker is busy until it ends
    if (running_ || (!request.chip && !request.designModel)) return;
    request.targetNm = alignmentPanel_->targetNm();
    request.codes = codes_;
    request.ringX = plots_->mapRingX();
    request.ringY = plots_->mapRingY();
    request.phasesTargetNm = runTargetNm_;
    request.readCodes = readCodes;
    QMetaObject::invokeMethod(worker_, [w = worker_, request] { w->computeView(request); });
}

void MainWindow::onViewComputed(const ViewResult& view) {
    // a newer request is on its way, or a run started since (its snapshots draw now)
    if (view.serial != viewSerial_ || running_) return;
    if (!view.error.isEmpty()) logLine(QString("No map or phases shown: %1").arg(view.error));
    if (!view.phasesRad.empty() || !shownReads_.empty()) {  // the shown session's reads, with their phases if any
        plots_->clearReads();
        plots_->appendReads(shownReads_, view.phasesRad);
    }
    shownReads_.clear();
    if (view.map) plots_->showMap(*view.map, view.mapAlignedPower, view.mapRingX, view.mapRingY, view.note);
    else if (!view.note.isEmpty() && plots_->mapRingsDiffer()) plots_->map()->setNote(view.note);
    plots_->map()->replot();
    plots_->convergence()->replot();
    emit viewShown();
}

void MainWindow::showSession(const Session& session) {
    samplePanel_->setSessionShown(true);
    SessionResult result;  // a loaded session's was checked by sessionFromJson; a run's is core's own
    try {
        result = sessionResult(session);
    } catch (const std::exception& e) {
        logLine(QString("Session result unreadable (%1): codes and figures not shown").arg(e.what()));
    }
    // The plots as they were at the session's end.
    if (std::isfinite(session.targetNm)) runTargetNm_ = session.targetNm;
    plots_->spectrum()->setInitialSpectrum(session.spectrumBefore);
    plots_->spectrum()->setCurrentSpectrum(session.spectrumAfter.empty() ? session.spectrumBefore : session.spectrumAfter);
    if (std::isfinite(session.targetNm)) plots_->spectrum()->setReferenceNm(session.targetNm);
    chip_.reset();
    if (session.chip.is_object()) {
        try {
            chip_ = chipFromJson(session.chip.dump(), "session chip");
        } catch (const std::exception& e) {
            logLine(QString("Session chip unreadable (%1): no phases shown").arg(e.what()));
        }
    }
    const int rings = chip_ ? chip_->ringCount()
                            : (session.reads.empty() ? station_.ringCount
                                                     : static_cast<int>(session.reads.back().codes.size()));
    if (rings >= 2) plots_->setRingCount(rings, true);
    plots_->convergence()->showPhaseError(chip_.has_value());
    shownReads_.clear();
    std::vector<std::vector<double>> readCodes;  // their phases come from the worker (onViewComputed)
    for (const SessionRead& r : session.reads) {
        shownReads_.push_back({r.stage, r.codes, r.reading});
        if (chip_) readCodes.push_back(r.codes);
    }
    if (readCodes.empty() || running_) {  // no phases to wait for: the reads now
        plots_->clearReads();
        plots_->appendReads(shownReads_, {});
        shownReads_.clear();
    }  // else the plots keep what they show (a run's end: the same reads) until the phases come
    if (!session.reads.empty()) codes_ = session.reads.back().codes;
    if (!result.codes.empty()) codes_ = result.codes;
    if (chip_) {
        plots_->heaters()->setRange(rings, chip_->voltageLimitV, chip_->vMax);
        std::vector<double> volts;
        for (double c : codes_) volts.push_back(chip_->vMax * c / chip_->codeMax());
        plots_->heaters()->setVoltages(volts);
    } else if (!result.voltagesV.empty()) {
        plots_->heaters()->setVoltages(result.voltagesV);
    }
    requestView(readCodes);

    statusPanel_->showSession(session, result);
    plots_->replotAll();
}

}  // namespace ringalign::ui
