#pragma once
// The station lives in a worker thread: connecting, alignment runs and
// spectrum sweeps all block on devices, so none of them runs in the GUI
// thread. The window calls the slots through queued connections and hears
// back through queued signals; only requestAbort() is called directly.
#include <QElapsedTimer>
#include <QMutex>
#include <QObject>
#include <QStringList>
#include <atomic>
#include <memory>
#include <optional>

#include "hold_trace.hpp"
#include "run_snapshot.hpp"
#include "alignment_run.hpp"
#include "filter_design.hpp"
#include "station.hpp"
#include "station_profile.hpp"
#include "transport.hpp"  // TrafficLine

namespace ringalign::ui {

class StationWorker : public QObject {
    Q_OBJECT
public:
    explicit StationWorker(QObject* parent = nullptr);
    ~StationWorker() override;

    // Thread-safe, from the GUI thread: the worker's next read throws and the
    // run ends with the heaters in their safe state.
    void requestAbort();
    // Minimum time between snapshots (default 33 ms: at most ~30 plot updates/s).
    void setSnapshotIntervalMs(int ms) { snapshotIntervalMs_ = ms; }
    // Thread-safe: how long one simulated read takes from now on.
    void setReadPaceUs(int us) { readPaceUs_.store(us); }
    // Thread-safe: the rings whose detuning map a simulator's snapshots carry,
    // and the points of their live spectrum.
    void setMapRings(int ringX, int ringY);
    void setLiveSpectrumPoints(int points) { livePoints_.store(points); }
    // Thread-safe: whether the devices' lines go to traffic() (off: not even formatted).
    void setTrafficShown(bool shown) { trafficShown_.store(shown); }

    // The station profile the next connect uses (none: the built-in settings);
    // call in the worker's thread, just before connectSimulator/connectHardware.
    void setNextProfile(const std::optional<StationProfile>& profile) { nextProfile_ = profile; }

public slots:
    // die "A".."D", or empty for randomChip(seed) of the paper's design.
    void connectSimulator(const QString& die, quint64 seed, int readPaceUs);
    // voltageLimitV: the heaters' limit on top of the board's own; watchdogMs: 0 off.
    void connectHardware(const QString& boardPort, const QString& laserPort, const QString& laserModel,
                         double voltageLimitV, int watchdogMs);
    // keepHeaters: leave them as they are (a board keeps its codes, watchdog
    // off); otherwise every heater to 0 V first.
    void disconnectStation(bool keepHeaters = false);
    // The heater voltages now (call blocking while no run goes on).
    std::vector<double> heaterVoltages();
    // Sets these codes (clamped to the station's limits) and drives them now;
    // what was applied. Throws InputError for the wrong number of codes.
    HeaterSetting applyCodes(const std::vector<double>& codes);
    // applyCodes from the window's manual control: heatersSet, or failed.
    void setHeaters(const std::vector<double>& codes);
    // sessionPath: where runAlignment journals the run while it goes on (a crash
    // loses nothing) and writes the finished session.
    // labels: what the session records about the run (sample, operator, notes).
    void align(double targetNm, const QString& method, const QString& sessionPath, const SessionLabels& labels = {});
    void measureSpectrum(double centerNm);
    // Aligns, then holds for `seconds` (0: until Abort) with the simulated chip
    // drifting as `drift` says (simulators; "" none). Abort ends the hold and
    // leaves the heaters as they are (the filter stays aligned).
    void hold(double targetNm, double seconds, const QString& drift, const QString& sessionPath);
    // The map and phases the window shows outside a run (station_worker_view.cpp): viewComputed.
    void computeView(const ringalign::ui::ViewRequest& request);

signals:
    void connected(const ringalign::ui::StationInfo& info);
    void disconnected(const QString& reason);
    void snapshot(const ringalign::ui::RunSnapshot& snapshot);
    void runFinished(const ringalign::ui::RunOutcome& outcome);
    void spectrumMeasured(const ringalign::Spectrum& spectrum, const std::vector<double>& voltagesV);
    // A sweep as it comes in (at most ~30 a second): the points so far, of totalPoints.
    void spectrumProgress(const ringalign::Spectrum& partial, int totalPoints);
    void heatersSet(const ringalign::ui::HeaterSetting& setting);
    void viewComputed(const ringalign::ui::ViewResult& view);
    void holdProgress(const ringalign::ui::HoldTrace& trace);
    void holdFinished(const ringalign::ui::HoldOutcome& outcome);
    void failed(const QString& what);  // connect or measure errors (runs report through runFinished)
    void log(const QString& line);
    // What the devices said, formatted for the log (trafficLogLine), in batches:
    // at most one per snapshot interval, whatever the number of round trips.
    void traffic(const QStringList& lines);

private:
    void attach(std::unique_ptr<Station> station, const QString& how);
    void releaseStation(const QString& reason, bool keepHeaters = false);
    StationInfo info() const;
    void observe(const AlignmentProgress& progress);
    void emitSnapshot();
    void addSimulatorView(RunSnapshot& snapshot) const;  // station_worker_view.cpp
    void logLine(const QString& line);  // after the traffic before it
    void onTraffic(const devices::TrafficLine& line);  // any thread doing station I/O
    void flushTraffic();

    QMutex stationMutex_;              // guards station_ against requestAbort() from the GUI thread
    std::unique_ptr<Station> station_;
    // The filter's design as designed, for fast's model stage: the simulated
    // wafer's (paper5); none on hardware, whose design the window is not told.
    std::optional<FilterDesign> modelDesign_;
    QString connectNote_;              // what the connect being attached changed (HardwareStation::connectNote)
    // The profile of the station connected (recorded in its sessions, its
    // spectra's span and points), and the one the next connect takes.
    std::optional<StationProfile> profile_, nextProfile_;
    std::atomic<int> readPaceUs_{0};   // simulators: time one read takes, as on the board
    int snapshotIntervalMs_ = 33;
    // The run in progress (worker thread only).
    QElapsedTimer runClock_, snapshotClock_;
    RunSnapshot pending_;
    double runTargetNm_ = 0;
    std::atomic<int> mapRings_{1};      // ringX * 1024 + ringY; rings 1 and 2 to start
    std::atomic<int> livePoints_{2001};  // kDisplayPoints
    long runReads_ = 0;
    std::atomic<qint64> abortRequestedAt_{-1};  // ns on runClock_, set from the GUI thread
    std::atomic<bool> trafficShown_{true};
    QMutex trafficMutex_;              // guards the three below
    QStringList trafficBuffer_;        // formatted, not yet sent; at most kMaxBufferedTraffic
    long trafficDropped_ = 0;          // lines that did not fit the buffer since the last batch
    QElapsedTimer trafficClock_;       // since the last batch
};

// "12:03:04.123  board > #12 SETREAD 1 2 3 4 5 16", "... laser < 1"; the line
// escaped and cut at kTrafficDisplayChars ("..." after): a SWEEP reply is ~4 KB.
QString trafficLogLine(const devices::TrafficLine& line);
constexpr int kTrafficDisplayChars = 160;
constexpr int kMaxBufferedTraffic = 5000;  // the log pane's lines: more would scroll out unseen

// The span of a displayed spectrum: 1.6 free spectral ranges around the target
// (the passband and both neighbours' edges, as the paper's Fig. 12).
double spectrumSpanNm(double fsrNm);
constexpr int kDisplayPoints = 2001;
constexpr int kMapPoints = 81;  // detuning map grid: fine enough to see the ridges, cheap at 30 Hz

}  // namespace ringalign::ui
