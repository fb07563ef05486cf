#pragma once
// What crosses from the worker thread to the window: plain values, copied
// through queued signals, never pointers into the worker's station.
#include <QMetaType>
#include <QString>
#include <optional>
#include <string>
#include <vector>

#include "chip.hpp"
#include "detuning_map.hpp"
#include "objective.hpp"
#include "session.hpp"
#include "spectrum.hpp"

namespace ringalign::ui {

// The connected station as the window sees it.
struct StationInfo {
    bool connected = false;
    QString description;               // "simulator: die A", "board /dev/ttyACM0 + TSL-570 /dev/ttyUSB0"
    int ringCount = 0;
    double codeMax = 255;
    double voltageLimitV = 0;          // configured heater limit
    double vMaxV = 0;                  // DAC full scale
    std::optional<ChipSpec> chip;      // simulators: the true chip, for phases and the detuning map
    QString readingUnit = "V";
    std::vector<double> codes;         // the heaters at connect (a board keeps what it held)
    QString connectNote;               // what connecting changed, e.g. codes clamped to the limit; "" none
};

// One read as the method made it.
struct ReadRecord {
    std::string stage;
    std::vector<double> codes;
    Reading reading;
};

// Throttled progress of a run (at most ~30 per second): the reads since the
// previous snapshot, and where the run is now.
struct RunSnapshot {
    QString stage;
    long reads = 0;                    // reads so far in this run
    double elapsedS = 0;
    std::vector<ReadRecord> newReads;  // since the previous snapshot
    std::vector<double> codes;         // applied now
    std::vector<double> voltagesV;     // applied now
    // Simulators only, computed in the worker's thread (station_worker_view.cpp):
    std::vector<std::vector<double>> newPhasesRad;  // each new read's wrapped ring phases at the target
    Spectrum liveSpectrum;             // the true spectrum with the heaters as now
    std::optional<DetuningMap> map;    // of rings mapRingX x mapRingY, the others as now
    double mapAlignedPower = 1;
    int mapRingX = -1, mapRingY = -1;
    QString mapNote;                   // what the map shows
};

// What the window asks the worker to compute while no run goes on (the ring
// pair or the target changed, heaters were set, a session was opened): the
// detuning map, and for a shown session every read's ring phases.
struct ViewRequest {
    quint64 serial = 0;                // the window draws only the answer to its latest request
    std::optional<ChipSpec> chip;      // the chip whose true physics to show (simulator or session)
    bool designModel = false;          // no chip (hardware): the design's map with the other rings aligned
    double targetNm = 0;               // of the map
    std::vector<double> codes;         // the heaters the map holds the other rings at
    int ringX = -1, ringY = -1;        // the map's pair; no map unless they differ
    double phasesTargetNm = 0;         // of readCodes' phases (the session's target)
    std::vector<std::vector<double>> readCodes;  // a shown session's reads: their phases too
};

struct ViewResult {
    quint64 serial = 0;
    std::optional<DetuningMap> map;
    double mapAlignedPower = 1;
    int mapRingX = -1, mapRingY = -1;
    QString note;                      // what the map shows, or why there is none
    std::vector<std::vector<double>> phasesRad;  // wrapped, one per read of the request
    QString error;                     // the chip could not take the codes; "" none
};

// The end of a run, a spectrum measurement or a connection attempt.
struct RunOutcome {
    bool ok = false;                   // false: fault (error says why) or aborted
    bool aborted = false;
    QString error;                     // device fault or bad request, for status + log
    Session session;                   // the run so far (also when it failed)
    std::vector<double> voltagesV;     // heaters at the end (safe state after a fault/abort)
    double abortLatencyMs = -1;        // abort request to heaters at 0 V (aborted runs)
};

// Heaters set by hand (or from a session): what was asked, what the station
// applied (clamped to its limits), and which rings were clamped.
struct HeaterSetting {
    std::vector<double> askedCodes;
    std::vector<double> codes;
    std::vector<double> voltagesV;
    std::vector<int> clampedRings;     // 0-based
};

}  // namespace ringalign::ui

Q_DECLARE_METATYPE(ringalign::ui::StationInfo)
Q_DECLARE_METATYPE(ringalign::ui::HeaterSetting)
Q_DECLARE_METATYPE(ringalign::ui::RunSnapshot)
Q_DECLARE_METATYPE(ringalign::ui::RunOutcome)
Q_DECLARE_METATYPE(ringalign::Spectrum)
Q_DECLARE_METATYPE(ringalign::ui::ViewRequest)
Q_DECLARE_METATYPE(ringalign::ui::ViewResult)
