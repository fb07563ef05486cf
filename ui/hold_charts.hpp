#pragma once
// The hold's strip charts: the drop (simulators: against the perfectly
// aligned filter's), every heater's voltage and (simulators) the chip's
// temperature change, against time, with each relock marked on all three.
#include <QWidget>
#include <vector>

#include "hold_trace.hpp"

class QwtPlot;
class QwtPlotCurve;

namespace ringalign::ui {

class HoldCharts : public QWidget {
    Q_OBJECT
public:
    explicit HoldCharts(QWidget* parent = nullptr);
    void clear(int rings);
    void append(const HoldTrace& trace);
    int sampleCount() const { return static_cast<int>(time_.size()); }
    int relockCount() const { return static_cast<int>(relocks_.size()); }

private:
    void replot();
    QwtPlot* drop_;
    QwtPlot* heaters_;
    QwtPlot* temperature_;
    QwtPlotCurve* dropCurve_;
    QwtPlotCurve* temperatureCurve_;
    std::vector<QwtPlotCurve*> heaterCurves_;
    std::vector<double> time_, dropDb_, temperatureK_;
    std::vector<std::vector<double>> voltsV_;
    std::vector<HoldRelock> relocks_;
};

}  // namespace ringalign::ui
