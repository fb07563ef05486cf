// What a run's snapshot shows of a simulated chip, computed in the worker's
// thread so the window only draws: every read's true ring phases, the live
// spectrum and the detuning map of the rings the window shows. Hardware
// cannot observe any of it; its snapshots carry none.
#include <cmath>

#include "chip.hpp"
#include "detuning_map.hpp"
#include "station_worker.hpp"

namespace ringalign::ui {

void StationWorker::setMapRings(int ringX, int ringY) { mapRings_.store(ringX * 1024 + ringY); }

void StationWorker::addSimulatorView(RunSnapshot& snapshot) const {
    const SimulatedChip* chip = station_ ? station_->simulatedChip() : nullptr;
    if (!chip) return;
    const double target = runTargetNm_;
    snapshot.newPhasesRad.reserve(snapshot.newReads.size());
    for (const ReadRecord& r : snapshot.newReads) {
        std::vector<double> phases = chip->ringPhasesRad(target, r.codes);
        for (double& p : phases) p = wrapPhase(p);
        snapshot.newPhasesRad.push_back(std::move(phases));
    }
    if (snapshot.codes.empty()) return;
    const double span = spectrumSpanNm(chip->spec().design.fsrEstimateNm());
    snapshot.liveSpectrum = chip->spectrum(target - span / 2, target + span / 2, livePoints_.load(), snapshot.codes);
    const int pair = mapRings_.load(), x = pair / 1024, y = pair % 1024;
    const int rings = chip->spec().ringCount();
    if (pair >= 0 && x != y && x < rings && y < rings) {
        // The true drop map at the target with the other rings where they are now.
        snapshot.map = computeDetuningMap(chip->response(), chip->ringPhasesRad(target, snapshot.codes), x, y, kMapPoints);
        snapshot.mapAlignedPower = chip->response().alignedDropPower();
        snapshot.mapRingX = x;
        snapshot.mapRingY = y;
    }
}

}  // namespace ringalign::ui
