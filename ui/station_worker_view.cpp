// What the window shows of a chip's physics, computed in the worker's thread
// so the window only draws: during a run each snapshot's reads' true ring
// phases, the live spectrum and the detuning map of the rings the window
// shows (hardware cannot observe any of it; its snapshots carry none); outside
// a run the map and a shown session's phases, on request (computeView).
#include <algorithm>
#include <cmath>

#include "chip.hpp"
#include "detuning_map.hpp"
#include "station_worker.hpp"

namespace ringalign::ui {

namespace {

QString trueMapNote(double targetNm) { return QString("True phases at %1 nm; other rings as now").arg(targetNm, 0, 'f', 3); }

// The true drop map of rings x and y at the target with the other rings where the codes hold them.
DetuningMap trueMap(const SimulatedChip& chip, double targetNm, const std::vector<double>& codes, int x, int y) {
    return computeDetuningMap(chip.response(), chip.ringPhasesRad(targetNm, codes), x, y, kMapPoints);
}

std::vector<double> wrappedPhases(const SimulatedChip& chip, double targetNm, const std::vector<double>& codes) {
    std::vector<double> phases = chip.ringPhasesRad(targetNm, codes);
    for (double& p : phases) p = wrapPhase(p);
    return phases;
}

}  // namespace

void StationWorker::setMapRings(int ringX, int ringY) { mapRings_.store(ringX * 1024 + ringY); }

void StationWorker::addSimulatorView(RunSnapshot& snapshot) const {
    const SimulatedChip* chip = station_ ? station_->simulatedChip() : nullptr;
    if (!chip) return;
    const double target = runTargetNm_;
    snapshot.newPhasesRad.reserve(snapshot.newReads.size());
    for (const ReadRecord& r : snapshot.newReads) {
        snapshot.newPhasesRad.push_back(wrappedPhases(*chip, target, r.codes));
    }
    if (snapshot.codes.empty()) return;
    const double span = spectrumSpanNm(chip->spec().design.fsrEstimateNm());
    snapshot.liveSpectrum = chip->spectrum(target - span / 2, target + span / 2, livePoints_.load(), snapshot.codes);
    const int pair = mapRings_.load(), x = pair / 1024, y = pair % 1024;
    const int rings = chip->spec().ringCount();
    if (pair >= 0 && x != y && x < rings && y < rings) {
        snapshot.map = trueMap(*chip, target, snapshot.codes, x, y);
        snapshot.mapNote = trueMapNote(target);
        snapshot.mapAlignedPower = chip->response().alignedDropPower();
        snapshot.mapRingX = x;
        snapshot.mapRingY = y;
    }
}

void StationWorker::computeView(const ViewRequest& request) {
    ViewResult view;
    view.serial = request.serial;
    view.mapRingX = request.ringX;
    view.mapRingY = request.ringY;
    const int x = request.ringX, y = request.ringY;
    const bool pair = x >= 0 && y >= 0 && x != y;
    try {
        if (request.chip) {
            const SimulatedChip chip(*request.chip);
            view.phasesRad.reserve(request.readCodes.size());
            for (const std::vector<double>& codes : request.readCodes)
                view.phasesRad.push_back(wrappedPhases(chip, request.phasesTargetNm, codes));
            const int rings = chip.spec().ringCount();
            if (pair && x < rings && y < rings && !request.codes.empty()) {
                view.map = trueMap(chip, request.targetNm, request.codes, x, y);
                view.mapAlignedPower = chip.response().alignedDropPower();
                view.note = trueMapNote(request.targetNm);
            }
        } else if (request.designModel) {
            // Hardware cannot see ring phases: the design's map with the other rings aligned.
            static const FilterResponse model(loadDesign("paper5"));
            if (pair && model.ringCount() > std::max(x, y)) {
                view.map = computeDetuningMap(model, std::vector<double>(static_cast<size_t>(model.ringCount()), 0.0), x,
                                              y, kMapPoints);
                view.mapAlignedPower = model.alignedDropPower();
            }
            view.note = "Hardware: design model; phases not observable";
        }
    } catch (const std::exception& e) {  // codes of another ring count than the chip's
        view.map.reset();
        view.phasesRad.clear();
        view.error = e.what();
    }
    emit viewComputed(view);
}

}  // namespace ringalign::ui
