#pragma once
// What the window's hold charts receive from the worker: samples of the drop,
// the heater voltages and (simulators) the chip's temperature against time,
// and the relocks, in batches.
#include <QMetaType>
#include <QString>
#include <vector>

namespace ringalign::ui {

struct HoldSample {
    double timeS = 0;              // since the hold began (simulated time on simulators)
    double dropDb = 0;             // simulators: the true drop against the aligned filter's; hardware: the reading, dB
    std::vector<double> voltagesV;
    double temperatureK = 0;       // simulators: the change since the start; hardware: NaN
};

struct HoldRelock {
    double timeS = 0;
    int ring = 0;
};

struct HoldTrace {
    std::vector<HoldSample> samples;
    std::vector<HoldRelock> relocks;
    QString state;                 // "aligning", "calibrating", "holding: 3 relocks", ...
    bool simulated = false;        // dropDb is the true drop against the aligned filter's
};

struct HoldOutcome {
    bool held = false;
    bool aborted = false;
    QString summary;               // one line for the status and the log
    QString error;
    double abortLatencyMs = -1;    // Abort to the lock's last read, when aborted
    std::vector<double> voltagesV; // the heaters the hold left
};

}  // namespace ringalign::ui

Q_DECLARE_METATYPE(ringalign::ui::HoldTrace)
Q_DECLARE_METATYPE(ringalign::ui::HoldOutcome)
