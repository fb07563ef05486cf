#pragma once
// The main window: the Station, Alignment, Sample and Status boxes in a dock,
// the plot deck in the middle, the heaters, hold and log docks, the session
// controller behind File. It wires them to the StationWorker, whose thread
// holds the station and computes the physics shown: the window never blocks.
// Parts: main_window_station.cpp (connect), main_window_view.cpp (sessions and
// views drawn), main_window_hold.cpp, main_window_heaters.cpp, window_actions.cpp (menus).
#include <QMainWindow>
#include <QThread>
#include <memory>
#include <optional>
#include <utility>

#include "run_snapshot.hpp"
#include "station_worker.hpp"

namespace ringalign::ui {

class SpectrumPlot;
class DetuningMapPlot;
class HeaterPlot;
class ConvergencePlot;
class HoldCharts;
class HeaterPanel;
class AlignmentPanel;
class LogDock;
class SamplePanel;
class SessionController;
class PlotDeck;
class StationPanel;
class StatusPanel;
class StationWorker;

class MainWindow : public QMainWindow {
    Q_OBJECT
public:
    explicit MainWindow(QWidget* parent = nullptr);
    ~MainWindow() override;

    // The user's actions, also for tests and --screenshot.
    void connectDemoDie(const QString& die);
    void setTargetNm(double nm);
    void setMethod(const QString& method);
    void startAlignment();
    void abortAlignment();
    // Aligns, then holds (simulators: drifting as `drift` says) for the hold
    // seconds set in the window (0: until Abort).
    void startHold();
    void setHold(double seconds, const QString& drift);
    HoldCharts* holdCharts() const { return holdCharts_; }
    // Puts a session's heater codes on the connected station (its limits
    // enforced); false with the reason in the status when it cannot.
    bool applyCodesFromSession(const QString& path);
    // Manual heater control (main_window_heaters.cpp): drives these codes
    // through the worker, each clamped to the station's limit (said in the
    // status and log); heatersApplied when the station has them.
    void setHeaterCodes(const std::vector<double>& codes);
    HeaterPanel* heaterPanel() const { return heaterPanel_; }
    // The heater voltages the window last showed after an apply or a hold.
    const std::vector<double>& shownHeaterVoltages() const { return shownVoltagesV_; }
    bool openSession(const QString& path);        // errors go to status + log
    bool saveSession(const QString& path);
    bool exportSpectraCsv(const QString& path);    // with the session's metadata as "#" lines
    bool exportSessionHdf5(const QString& path);   // export/session_hdf5.hpp
    // Every plot as PNG, SVG and PDF in dir (Plots > Save figures); the files written.
    QStringList saveFigures(const QString& dir);
    // Writes the labels into the shown session (saved with File > Save session as).
    void relabelSession(const SessionLabels& labels);

    bool isConnected() const { return station_.connected; }
    bool isRunning() const { return running_; }
    const StationInfo& station() const { return station_; }
    const std::optional<Session>& lastSession() const;
    QString statusError() const;
    int snapshotsApplied() const { return snapshotsApplied_; }
    // Device traffic received from the worker: batches and the lines in them.
    int trafficBatches() const;
    long trafficLines() const;
    double lastAbortLatencyMs() const { return lastAbortLatencyMs_; }
    // Points of the simulator's live spectrum during a run (default 2001).
    void setLiveSpectrumPoints(int points) { worker_->setLiveSpectrumPoints(points); }
    // The worker the window computes through (tests listen to its signals).
    const StationWorker* worker() const { return worker_; }
    // Feeds a snapshot to every plot as a run would, then repaints them now
    // (benchmark: the cost of one refresh).
    void applySnapshot(const RunSnapshot& snapshot);
    void repaintPlots();

    PlotDeck* plots() const { return plots_; }
    SpectrumPlot* spectrumPlot() const;
    DetuningMapPlot* mapPlot() const;
    HeaterPlot* heaterPlot() const;
    ConvergencePlot* convergencePlot() const;

signals:
    // Emitted once a run has ended (aligned, failed or aborted) and the window shows its end.
    void alignmentFinished(bool ok);
    void stationConnected(bool ok);
    void holdFinished(bool held);
    void heatersApplied(bool ok);
    void spectrumShown();
    // The worker's map (and a shown session's phases) for the latest request is drawn.
    void viewShown();

protected:
    void closeEvent(QCloseEvent* event) override;
    // The hold (main_window_hold.cpp): strip charts in a dock, the worker's progress.
    void buildHoldDock();
    void onHoldProgress(const HoldTrace& trace);
    void onHoldFinished(const HoldOutcome& outcome);
    HoldCharts* holdCharts_ = nullptr;
    // The worker's heater voltages (blocking; the worker is idle when asked).
    std::vector<double> heaterVoltagesNow();
    bool keepHeatersOnClose_ = false;
    void buildHeaterDock();
    void showHeaterSetting(const HeaterSetting& setting, const QString& what);
    HeaterPanel* heaterPanel_ = nullptr;
    std::vector<double> shownVoltagesV_;

private:
    QWidget* buildControls();
    void connectStationPanel();  // main_window_station.cpp
    void buildMenus();
    void buildPlotsMenu();
    void buildRunMenus();          // window_actions.cpp: Station and Alignment menus with shortcuts
    QString openDefaultLogFile();  // window_actions.cpp: "" or why not
    void loadSettings();
    void saveSettings() const;
    void updateControls();
    void setState(const QString& text, const QString& color);
    void logLine(const QString& line);
    void showError(const QString& what);

    void onConnected(const StationInfo& info);
    void onDisconnected(const QString& reason);
    void onSnapshot(const RunSnapshot& snapshot);
    void onRunFinished(const RunOutcome& outcome);
    void onSpectrum(const Spectrum& spectrum, const std::vector<double>& voltagesV);
    void onFailed(const QString& what);

    // Plots from the current codes and read history.
    void resetRunPlots();
    // Asks the worker for the map of the chosen rings at the target with the
    // heaters as now (and the phases of a shown session's reads): onViewComputed draws it.
    void requestView(const std::vector<std::vector<double>>& readCodes = {});
    void onViewComputed(const ViewResult& view);
    void showSession(const Session& session);

    StationPanel* stationPanel_ = nullptr;  // wafer, ports, profile, Connect, the state line
    AlignmentPanel* alignmentPanel_ = nullptr;  // target, method, Align/Abort/Measure, hold settings
    StatusPanel* statusPanel_ = nullptr;    // stage, reads, result, figures, last error
    LogDock* logDock_ = nullptr;  // the log pane, device traffic, the log file
    PlotDeck* plots_ = nullptr;  // the four plots, the map's ring choice, the trajectory

    QThread workerThread_;
    StationWorker* worker_ = nullptr;  // lives in workerThread_
    StationInfo station_;
    std::optional<ChipSpec> chip_;     // the shown chip (simulator's or session's): its physics is the worker's
    quint64 viewSerial_ = 0;           // the latest ViewRequest
    std::vector<ReadRecord> shownReads_;  // a shown session's reads, until their phases come
    bool running_ = false;
    int snapshotsApplied_ = 0;
    double lastAbortLatencyMs_ = -1;
    bool busy_ = false;                // a connect or sweep in flight
    bool measuring_ = false;           // Measure spectrum in flight: Abort stops it
    double runTargetNm_ = 0;
    std::vector<double> codes_;
    SamplePanel* samplePanel_ = nullptr;  // sample id, operator, notes for the next run
    SessionController* sessions_ = nullptr;  // the session shown, File's open/save/export/recent
    QString lastJournal_;
};

}  // namespace ringalign::ui
