#pragma once
// The window's live plots (Qwt 6.1). Each takes plain core data and knows
// nothing of stations or threads; the main window feeds them snapshots.
// Each has a PlotNavigator (zoom, pan, reset, cursor readout, export) that
// keeps the user's view while the data changes.
#include <qwt_plot.h>

#include <QVector>
#include <vector>

#include "detuning_map.hpp"
#include "metrics.hpp"
#include "plot_navigator.hpp"
#include "spectrum.hpp"

class QwtPlotCurve;
class QwtPlotMarker;
class QwtPlotSpectrogram;
class QwtPlotBarChart;
class QwtMatrixRasterData;

namespace ringalign::ui {

// Drop and through spectra in dB against wavelength; the initial spectrum stays
// dimmed behind the current one; the reference wavelength is a vertical line.
class SpectrumPlot : public QwtPlot {
    Q_OBJECT
public:
    explicit SpectrumPlot(QWidget* parent = nullptr);
    void setInitialSpectrum(const Spectrum& spectrum);
    void setCurrentSpectrum(const Spectrum& spectrum);
    void setReferenceNm(double wavelengthNm);
    void clearSpectra();
    const Spectrum& currentSpectrum() const { return current_; }
    const Spectrum& initialSpectrum() const { return initial_; }
    double referenceNm() const { return referenceNm_; }
    // The passband figures the markers show (of the current spectrum, at the reference).
    const PassbandMetrics& markedPassband() const { return marked_; }
    PlotNavigator* navigator() const { return navigator_; }
    // "1550.6123 nm, -3.02 dB | drop -2.95 dB, through -14.1 dB" (the curves at that wavelength).
    QString readout(const QPointF& value) const;

private:
    void rescale();
    void markPassband();
    QwtPlotCurve* drop_;
    QwtPlotCurve* thru_;
    QwtPlotCurve* initialDrop_;
    QwtPlotCurve* initialThru_;
    QwtPlotMarker* reference_;
    QwtPlotMarker* centre_;
    QwtPlotMarker* edges1db_[2];
    QwtPlotMarker* edges3db_[2];
    PlotNavigator* navigator_;
    Spectrum current_, initial_;
    PassbandMetrics marked_;
    double referenceNm_ = 0;
};

// The drop-port detuning map of two rings (paper Fig. 3) in dB of the aligned
// peak, with the run's trajectory of those two rings' phases drawn on it.
class DetuningMapPlot : public QwtPlot {
    Q_OBJECT
public:
    explicit DetuningMapPlot(QWidget* parent = nullptr);
    // alignedPower: the aligned filter's peak |T_D|^2, the map's 0 dB.
    void setMap(const DetuningMap& map, double alignedPower);
    // Wrapped phases of ringX / ringY along the run; the last point is "now".
    void setTrajectory(const QVector<QPointF>& phasesRad);
    void setNote(const QString& note);  // what the map shows (model, hardware caveat), under the plot
    QString note() const;
    int trajectoryPointCount() const;
    PlotNavigator* navigator() const { return navigator_; }
    // "φ1 0.123 rad, φ2 -1.234 rad: drop -12.3 dB"
    QString readout(const QPointF& value) const;

private:
    PlotNavigator* navigator_;
    QString ringNames_[2] = {"1", "2"};
    QwtPlotSpectrogram* spectrogram_;
    QwtMatrixRasterData* raster_;  // owned by spectrogram_
    QwtPlotCurve* trajectory_;
    QwtPlotMarker* start_;
    QwtPlotMarker* now_;
    QwtPlotMarker* target_;
};

// Heater voltages as bars, with the configured limit as a line.
class HeaterPlot : public QwtPlot {
    Q_OBJECT
public:
    explicit HeaterPlot(QWidget* parent = nullptr);
    void setRange(int ringCount, double voltageLimitV, double vMaxV);
    void setVoltages(const std::vector<double>& voltagesV);
    const QVector<double>& voltages() const { return voltages_; }
    double limitV() const;  // where the limit line is drawn
    PlotNavigator* navigator() const { return navigator_; }
    // "R3 1.234 V (cursor 1.50 V)"
    QString readout(const QPointF& value) const;

private:
    PlotNavigator* navigator_;
    QwtPlotBarChart* bars_;
    QwtPlotMarker* limit_;
    QVector<double> voltages_;
    int ringCount_ = 0;
};

// Convergence: drop reading against read number and, where the true phases
// are known (simulator), the phase error ||phi|| on the right axis.
class ConvergencePlot : public QwtPlot {
    Q_OBJECT
public:
    explicit ConvergencePlot(QWidget* parent = nullptr);
    void clear();
    void setReadingUnit(const QString& unit);
    // Appends readings (read numbers 1, 2, ... continue from the last call).
    void append(const std::vector<double>& dropReadings, const std::vector<double>& phaseErrorRad);
    void showPhaseError(bool show);
    int pointCount() const { return static_cast<int>(reads_.size()); }
    PlotNavigator* navigator() const { return navigator_; }
    QString readout(const QPointF& value) const;

private:
    PlotNavigator* navigator_;
    QString readingUnit_ = "V";
    QwtPlotCurve* drop_;
    QwtPlotCurve* bestDrop_;
    QwtPlotCurve* phaseError_;
    QVector<double> reads_, dropValues_, bestValues_, phaseValues_;
    QVector<double> phaseReads_;
};

}  // namespace ringalign::ui
