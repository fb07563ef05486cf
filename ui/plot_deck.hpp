#pragma once
// The window's plots in one place: the spectrum across the top, the detuning
// map (with its ring choice and the run's trajectory), the heater bars and the
// convergence below. It draws what it is given and says which ring pair the
// user chose; it computes no physics (the worker does, station_worker_view.cpp).
#include <QVector>
#include <QWidget>
#include <utility>
#include <vector>

#include "detuning_map.hpp"
#include "run_snapshot.hpp"

class QComboBox;
class QMenu;
class QwtPlot;

namespace ringalign::ui {

class SpectrumPlot;
class DetuningMapPlot;
class HeaterPlot;
class ConvergencePlot;
class PlotNavigator;

class PlotDeck : public QWidget {
    Q_OBJECT
public:
    explicit PlotDeck(QWidget* parent = nullptr);

    SpectrumPlot* spectrum() const { return spectrum_; }
    DetuningMapPlot* map() const { return map_; }
    HeaterPlot* heaters() const { return heaters_; }
    ConvergencePlot* convergence() const { return convergence_; }
    // The four plots and their figure names (spectrum, detuning-map, heaters, convergence).
    QVector<std::pair<QwtPlot*, QString>> figures() const;

    // The map's ring choice lists `rings` rings, rings 1 and 2 chosen (1 and 1
    // for a single ring); no mapRingsChanged. keepChoice: nothing changes when
    // the count is already `rings`.
    void setRingCount(int rings, bool keepChoice = false);
    int mapRingX() const;  // 0-based, -1 none
    int mapRingY() const;
    bool mapRingsDiffer() const;  // a map of the chosen pair can be drawn

    // A run or a shown session starts over: no reads, no trajectory.
    void clearReads();
    // The reads' drops, and (simulators) their wrapped ring phases, to the
    // convergence plot and the trajectory of the chosen rings.
    void appendReads(const std::vector<ReadRecord>& reads, const std::vector<std::vector<double>>& phasesRad);
    // The map of rings x and y with its note; false (nothing drawn) when the
    // user has chosen another pair since it was asked for.
    bool showMap(const DetuningMap& map, double alignedPower, int ringX, int ringY, const QString& note);
    int trajectoryLength() const;  // reads with phases so far

    void replotAll();
    void repaintAll();  // now, with axes and legends, not at the next event loop turn
    // "Reset all views" (Ctrl+0) in `menu`.
    void addResetAction(QMenu* menu);
    // Each plot's own context menu (reset, copy, export) as a submenu of `menu`:
    // reachable from the keyboard too.
    void addPlotMenus(QMenu* menu);

signals:
    // The user chose another ring pair (the trajectory is already redrawn).
    void mapRingsChanged(int ringX, int ringY);

private:
    void redrawTrajectory();

    SpectrumPlot* spectrum_;
    DetuningMapPlot* map_;
    HeaterPlot* heaters_;
    ConvergencePlot* convergence_;
    QComboBox* mapRingX_;
    QComboBox* mapRingY_;
    std::vector<std::vector<double>> phaseHistory_;  // wrapped ring phases per read (simulators)
};

// The navigator (zoom, pan, reset, export) a plot was built with.
PlotNavigator* plotNavigator(QwtPlot* plot);

}  // namespace ringalign::ui
