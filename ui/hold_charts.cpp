#include "hold_charts.hpp"

#include <qwt_legend.h>
#include <qwt_plot.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_marker.h>
#include <qwt_text.h>

#include <QPen>
#include <QVBoxLayout>
#include <cmath>

namespace ringalign::ui {

namespace {

QwtPlot* stripChart(const QString& title, const QString& yTitle, const char* name) {
    auto* plot = new QwtPlot;
    plot->setObjectName(name);
    QwtText t(title);
    QFont f = t.font();
    f.setPointSizeF(9.5);
    t.setFont(f);
    plot->setTitle(t);
    plot->setCanvasBackground(Qt::white);
    plot->setAxisTitle(QwtPlot::yLeft, yTitle);
    plot->setAxisTitle(QwtPlot::xBottom, "Time held (s)");
    auto* grid = new QwtPlotGrid;
    grid->setMajorPen(QPen(QColor(0, 0, 0, 30), 0, Qt::DotLine));
    grid->attach(plot);
    plot->setMinimumHeight(200);
    return plot;
}

QwtPlotCurve* curve(QwtPlot* plot, const QString& title, const QColor& color) {
    auto* c = new QwtPlotCurve(title);
    c->setPen(QPen(color, 1.4));
    c->setRenderHint(QwtPlotItem::RenderAntialiased);
    c->attach(plot);
    return c;
}

// Ring colours: the ten of the category10 palette, in order.
QColor ringColor(int ring) {
    static const QColor palette[] = {{31, 119, 180}, {255, 127, 14}, {44, 160, 44},  {214, 39, 40},
                                     {148, 103, 189}, {140, 86, 75}, {227, 119, 194}, {127, 127, 127},
                                     {188, 189, 34},  {23, 190, 207}};
    return palette[ring % 10];
}

}  // namespace

HoldCharts::HoldCharts(QWidget* parent) : QWidget(parent) {
    setObjectName("holdCharts");
    auto* layout = new QVBoxLayout(this);
    layout->setContentsMargins(2, 2, 2, 2);
    drop_ = stripChart("Drop while holding (relocks dashed)", "Drop (dB)", "holdDropPlot");
    heaters_ = stripChart("Heater voltages", "Heater (V)", "holdHeaterPlot");
    temperature_ = stripChart("Chip temperature change (simulator)", "ΔT (K)", "holdTemperaturePlot");
    dropCurve_ = curve(drop_, "Drop", QColor(31, 119, 180));
    temperatureCurve_ = curve(temperature_, "ΔT", QColor(214, 39, 40));
    heaters_->insertLegend(new QwtLegend, QwtPlot::RightLegend);
    for (QwtPlot* p : {drop_, heaters_, temperature_}) layout->addWidget(p, 1);
}

void HoldCharts::clear(int rings) {
    time_.clear();
    dropDb_.clear();
    temperatureK_.clear();
    relocks_.clear();
    voltsV_.assign(rings, {});
    for (QwtPlotCurve* c : heaterCurves_) {
        c->detach();
        delete c;
    }
    heaterCurves_.clear();
    for (int i = 0; i < rings; ++i) heaterCurves_.push_back(curve(heaters_, QString("ring %1").arg(i + 1), ringColor(i)));
    for (QwtPlot* p : {drop_, heaters_, temperature_}) p->detachItems(QwtPlotItem::Rtti_PlotMarker, true);
    replot();
}

void HoldCharts::append(const HoldTrace& trace) {
    for (const HoldSample& s : trace.samples) {
        time_.push_back(s.timeS);
        dropDb_.push_back(s.dropDb);
        temperatureK_.push_back(std::isfinite(s.temperatureK) ? s.temperatureK : 0.0);
        for (size_t i = 0; i < voltsV_.size() && i < s.voltagesV.size(); ++i) voltsV_[i].push_back(s.voltagesV[i]);
    }
    for (const HoldRelock& r : trace.relocks) {
        relocks_.push_back(r);
        for (QwtPlot* p : {drop_, heaters_, temperature_}) {
            auto* m = new QwtPlotMarker;
            m->setLineStyle(QwtPlotMarker::VLine);
            m->setLinePen(QPen(ringColor(r.ring), 1.2, Qt::DashLine));
            m->setXValue(r.timeS);
            if (p == drop_) {
                m->setLabel(QwtText(QString("relock %1").arg(r.ring + 1)));
                m->setLabelAlignment(Qt::AlignLeft | Qt::AlignBottom);
            }
            m->attach(p);
        }
    }
    // the true drop: its top 1.5 dB, where the goals are (relocks dip below it)
    if (trace.simulated)
        drop_->setAxisScale(QwtPlot::yLeft, -1.5, 0.1);
    else
        drop_->setAxisAutoScale(QwtPlot::yLeft);
    if (!trace.samples.empty() || !trace.relocks.empty()) replot();
}

void HoldCharts::replot() {
    const int n = static_cast<int>(time_.size());
    dropCurve_->setRawSamples(time_.data(), dropDb_.data(), n);
    temperatureCurve_->setRawSamples(time_.data(), temperatureK_.data(), n);
    for (size_t i = 0; i < heaterCurves_.size(); ++i)
        heaterCurves_[i]->setRawSamples(time_.data(), voltsV_[i].data(), static_cast<int>(voltsV_[i].size()));
    for (QwtPlot* p : {drop_, heaters_, temperature_}) p->replot();
}

}  // namespace ringalign::ui
