#include "plots.hpp"

#include <qwt_color_map.h>
#include <qwt_column_symbol.h>
#include <qwt_legend.h>
#include <qwt_matrix_raster_data.h>
#include <qwt_plot_barchart.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_curve.h>
#include <qwt_plot_grid.h>
#include <qwt_plot_layout.h>
#include <qwt_plot_marker.h>
#include <qwt_plot_spectrogram.h>
#include <qwt_scale_draw.h>
#include <qwt_scale_widget.h>
#include <qwt_symbol.h>

#include <algorithm>
#include <cmath>

#include "metrics.hpp"

namespace ringalign::ui {
namespace {

const QColor kDropColor(31, 119, 180);      // blue
const QColor kThruColor(214, 96, 26);       // orange
const QColor kReferenceColor(20, 20, 20);
const QColor kLimitColor(200, 30, 30);

QColor dimmed(const QColor& color) {
    QColor c = color;
    c.setAlpha(120);
    return c;
}

void styleCommon(QwtPlot* plot, const QString& title) {
    QwtText text(title);
    QFont font = plot->font();
    font.setPointSizeF(font.pointSizeF() * 1.05);
    font.setBold(true);
    text.setFont(font);
    plot->setTitle(text);
    plot->setCanvasBackground(Qt::white);
    plot->setAutoReplot(false);
    if (auto* canvas = qobject_cast<QwtPlotCanvas*>(plot->canvas())) {
        canvas->setFrameStyle(QFrame::Box | QFrame::Plain);
        canvas->setLineWidth(1);
        // Paint straight into the widget's backing store: one copy fewer per refresh.
        canvas->setPaintAttribute(QwtPlotCanvas::BackingStore, false);
    }
    plot->plotLayout()->setAlignCanvasToScales(true);
    auto* grid = new QwtPlotGrid;
    grid->setMajorPen(QColor(0, 0, 0, 35), 0, Qt::DotLine);
    grid->attach(plot);
}

QwtText axisText(const QString& title) {
    QwtText text(title);
    return text;
}

QwtPlotCurve* makeCurve(QwtPlot* plot, const QString& title, const QColor& color, double width) {
    auto* curve = new QwtPlotCurve(title);
    curve->setPen(color, width);
    // Many points per pixel in a 10,000-point sweep: drop duplicates before painting.
    curve->setPaintAttribute(QwtPlotCurve::FilterPoints, true);
    curve->setPaintAttribute(QwtPlotCurve::ClipPolygons, true);
    curve->attach(plot);
    return curve;
}

void setCurveData(QwtPlotCurve* curve, const std::vector<double>& x, const std::vector<double>& y) {
    curve->setSamples(x.data(), y.data(), static_cast<int>(std::min(x.size(), y.size())));
}

// A dotted vertical line with a small label at the top: a passband figure's place.
QwtPlotMarker* makeEdgeMarker(QwtPlot* plot, const QString& title, const QColor& color, Qt::PenStyle style,
                              bool inLegend) {
    auto* marker = new QwtPlotMarker(title);
    marker->setLineStyle(QwtPlotMarker::VLine);
    marker->setLinePen(color, 1.0, style);
    marker->setLabelAlignment(Qt::AlignRight | Qt::AlignTop);
    marker->setItemAttribute(QwtPlotItem::Legend, inLegend);
    marker->setLegendIconSize(QSize(16, 8));
    marker->setVisible(false);
    marker->attach(plot);
    return marker;
}

// The value of a sampled curve at x (linear between samples); NaN outside it.
double valueAt(const std::vector<double>& x, const std::vector<double>& y, double at) {
    if (x.size() < 2 || at < x.front() || at > x.back()) return std::nan("");
    const size_t i = std::min<size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin(), x.size() - 1);
    const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
    return y[i - 1] + t * (y[i] - y[i - 1]);
}

QString decibels(double db) { return std::isfinite(db) ? QString("%1 dB").arg(db, 0, 'f', 2) : QString("—"); }

}  // namespace

// ---------------------------------------------------------------- spectrum

SpectrumPlot::SpectrumPlot(QWidget* parent) : QwtPlot(parent) {
    setObjectName("spectrumPlot");
    styleCommon(this, "Drop and through spectra");
    setAxisTitle(xBottom, axisText("Wavelength (nm)"));
    setAxisTitle(yLeft, axisText("Transmission (dB)"));
    initialThru_ = makeCurve(this, "Through, initial", dimmed(kThruColor), 1.3);
    initialDrop_ = makeCurve(this, "Drop, initial", dimmed(kDropColor), 1.3);
    thru_ = makeCurve(this, "Through", kThruColor, 1.6);
    drop_ = makeCurve(this, "Drop", kDropColor, 1.8);
    reference_ = new QwtPlotMarker("Reference");
    reference_->setLineStyle(QwtPlotMarker::VLine);
    reference_->setLinePen(kReferenceColor, 1.2, Qt::DashLine);
    reference_->setLabelAlignment(Qt::AlignRight | Qt::AlignBottom);
    reference_->setLabelOrientation(Qt::Horizontal);
    reference_->setItemAttribute(QwtPlotItem::Legend, true);
    reference_->setLegendIconSize(QSize(16, 8));
    reference_->setVisible(false);
    reference_->attach(this);
    const QColor edgeColor(60, 140, 60);
    centre_ = makeEdgeMarker(this, "Centre", edgeColor, Qt::SolidLine, true);
    for (int side = 0; side < 2; ++side) {
        edges1db_[side] = makeEdgeMarker(this, "1 dB edges", edgeColor, Qt::DashLine, side == 0);
        edges3db_[side] = makeEdgeMarker(this, "3 dB edges", edgeColor, Qt::DotLine, side == 0);
    }
    insertLegend(new QwtLegend, QwtPlot::BottomLegend);
    navigator_ = new PlotNavigator(this, [this](const QPointF& v) { return readout(v); });
    navigator_->setHome(QRectF(QPointF(1549, -60), QPointF(1552, 2)));
    connect(navigator_, &PlotNavigator::viewChanged, this, [this] {
        markPassband();
        replot();
    });
}

QString SpectrumPlot::readout(const QPointF& v) const {
    const Spectrum& s = current_.empty() ? initial_ : current_;
    QString text = QString("%1 nm, %2").arg(v.x(), 0, 'f', 4).arg(decibels(v.y()));
    if (!s.empty())
        text += QString("\ndrop %1, through %2")
                    .arg(decibels(valueAt(s.wavelengthNm, s.dropDb, v.x())),
                         decibels(valueAt(s.wavelengthNm, s.thruDb, v.x())));
    return text;
}

void SpectrumPlot::markPassband() {
    marked_ = current_.empty() ? PassbandMetrics{} : measurePassband(current_, referenceNm_ > 0 ? referenceNm_ : std::nan(""));
    auto place = [](QwtPlotMarker* marker, double nm, const QString& label) {
        marker->setVisible(std::isfinite(nm));
        if (!std::isfinite(nm)) return;
        marker->setXValue(nm);
        QwtText text(label);
        text.setColor(QColor(40, 110, 40));
        QFont font;
        font.setPointSizeF(font.pointSizeF() * 0.8);
        text.setFont(font);
        marker->setLabel(text);
    };
    // Edge labels only where they fit: on the whole sweep the band is a few pixels wide (the legend names the lines).
    const double viewNm = axisScaleDiv(xBottom).range();
    const bool roomy = std::isfinite(marked_.bw3dbNm) && marked_.bw3dbNm > viewNm / 6;
    place(centre_, marked_.centerNm, QString(" centre %1").arg(marked_.centerNm, 0, 'f', 3));
    place(edges1db_[0], marked_.edge1dbLowNm, roomy ? "1 dB " : "");
    place(edges1db_[1], marked_.edge1dbHighNm, roomy ? " 1 dB" : "");
    place(edges3db_[0], marked_.edge3dbLowNm, roomy ? "3 dB " : "");
    place(edges3db_[1], marked_.edge3dbHighNm, roomy ? " 3 dB" : "");
    // the low edges' labels sit left of their lines, the high ones right, so they do not overlap
    edges1db_[0]->setLabelAlignment(Qt::AlignLeft | Qt::AlignTop);
    edges3db_[0]->setLabelAlignment(Qt::AlignLeft | Qt::AlignBottom);
    edges3db_[1]->setLabelAlignment(Qt::AlignRight | Qt::AlignBottom);
}

void SpectrumPlot::setInitialSpectrum(const Spectrum& spectrum) {
    initial_ = spectrum;
    setCurveData(initialDrop_, spectrum.wavelengthNm, spectrum.dropDb);
    setCurveData(initialThru_, spectrum.wavelengthNm, spectrum.thruDb);
    rescale();
}

void SpectrumPlot::setCurrentSpectrum(const Spectrum& spectrum) {
    current_ = spectrum;
    setCurveData(drop_, spectrum.wavelengthNm, spectrum.dropDb);
    setCurveData(thru_, spectrum.wavelengthNm, spectrum.thruDb);
    markPassband();
    rescale();
}

void SpectrumPlot::setReferenceNm(double wavelengthNm) {
    referenceNm_ = wavelengthNm;
    reference_->setXValue(wavelengthNm);
    QwtText label(QString(" λref %1 nm").arg(wavelengthNm, 0, 'f', 3));
    label.setColor(kReferenceColor);
    reference_->setLabel(label);
    reference_->setVisible(true);
    markPassband();
}

void SpectrumPlot::clearSpectra() {
    current_ = Spectrum{};
    initial_ = Spectrum{};
    for (auto* curve : {drop_, thru_, initialDrop_, initialThru_}) curve->setSamples(QVector<QPointF>{});
    markPassband();
}

void SpectrumPlot::rescale() {
    const Spectrum& s = current_.empty() ? initial_ : current_;
    if (s.empty()) return;
    // Keep the top of the passband and ~60 dB below it: deeper is noise floor.
    double top = -300;
    for (const Spectrum* sp : {&current_, &initial_})
        for (size_t i = 0; i < sp->size(); ++i) top = std::max({top, sp->dropDb[i], sp->thruDb[i]});
    top = std::ceil(top / 5.0) * 5.0 + 2;
    navigator_->setHome(QRectF(QPointF(s.wavelengthNm.front(), top - 62), QPointF(s.wavelengthNm.back(), top)));
}

// ---------------------------------------------------------------- detuning map

namespace {

// A perceptual dark-blue -> yellow map, like the paper's Fig. 3.
class MapColors : public QwtLinearColorMap {
public:
    MapColors() : QwtLinearColorMap(QColor(13, 8, 135), QColor(240, 249, 33)) {
        addColorStop(0.25, QColor(84, 2, 163));
        addColorStop(0.5, QColor(185, 50, 137));
        addColorStop(0.75, QColor(249, 142, 9));
    }
};

}  // namespace

DetuningMapPlot::DetuningMapPlot(QWidget* parent) : QwtPlot(parent) {
    setObjectName("detuningMapPlot");
    styleCommon(this, "Drop detuning map");
    setAxisTitle(xBottom, axisText("φ ring 1 (rad)"));
    setAxisTitle(yLeft, axisText("φ ring 2 (rad)"));
    spectrogram_ = new QwtPlotSpectrogram("Drop power");
    spectrogram_->setRenderThreadCount(1);
    spectrogram_->setColorMap(new MapColors);
    raster_ = new QwtMatrixRasterData;
    raster_->setResampleMode(QwtMatrixRasterData::BilinearInterpolation);
    raster_->setInterval(Qt::ZAxis, QwtInterval(-50, 0));
    spectrogram_->setData(raster_);
    spectrogram_->attach(this);

    auto* colorBar = axisWidget(yRight);
    colorBar->setColorBarEnabled(true);
    colorBar->setColorBarWidth(12);
    colorBar->setColorMap(QwtInterval(-50, 0), new MapColors);
    setAxisTitle(yRight, axisText("Drop (dB re. aligned)"));
    setAxisScale(yRight, -50, 0);
    enableAxis(yRight);

    trajectory_ = new QwtPlotCurve("Trajectory");
    trajectory_->setStyle(QwtPlotCurve::NoCurve);  // phases wrap: points, not lines across the map
    trajectory_->setSymbol(new QwtSymbol(QwtSymbol::Ellipse, QBrush(QColor(255, 255, 255, 200)), QPen(Qt::NoPen),
                                         QSize(3, 3)));
    trajectory_->attach(this);
    auto makeMarker = [this](QwtSymbol::Style style, const QColor& fill, int size) {
        auto* marker = new QwtPlotMarker;
        marker->setSymbol(new QwtSymbol(style, QBrush(fill), QPen(Qt::black, 1), QSize(size, size)));
        marker->setVisible(false);
        marker->attach(this);
        return marker;
    };
    target_ = makeMarker(QwtSymbol::Ellipse, QColor(40, 200, 60), 11);
    target_->setValue(0, 0);
    target_->setVisible(true);
    start_ = makeMarker(QwtSymbol::Ellipse, QColor(220, 30, 30), 10);
    now_ = makeMarker(QwtSymbol::Cross, Qt::white, 13);
    now_->setSymbol(new QwtSymbol(QwtSymbol::XCross, QBrush(), QPen(Qt::white, 2.5), QSize(12, 12)));

    navigator_ = new PlotNavigator(this, [this](const QPointF& v) { return readout(v); });
    navigator_->setHome(QRectF(QPointF(-M_PI, -M_PI), QPointF(M_PI, M_PI)));
}

QString DetuningMapPlot::readout(const QPointF& v) const {
    QString text = QString("φ%1 %2 rad, φ%3 %4 rad")
                       .arg(ringNames_[0]).arg(v.x(), 0, 'f', 3).arg(ringNames_[1]).arg(v.y(), 0, 'f', 3);
    const QwtInterval xs = raster_->interval(Qt::XAxis), ys = raster_->interval(Qt::YAxis);
    if (xs.contains(v.x()) && ys.contains(v.y()) && raster_->numColumns() > 0)
        text += QString("\ndrop %1 re. aligned").arg(decibels(raster_->value(v.x(), v.y())));
    return text;
}

void DetuningMapPlot::setMap(const DetuningMap& map, double alignedPower) {
    const int n = map.points();
    if (n < 2) return;
    QVector<double> values(n * n);
    const double floorDb = -80;
    for (int row = 0; row < n; ++row)
        for (int col = 0; col < n; ++col) {
            const double ratio = map.dropPower(row, col) / alignedPower;
            values[row * n + col] = ratio > 0 ? std::max(floorDb, 10 * std::log10(ratio)) : floorDb;
        }
    // Samples sit on the grid points phaseAt(i); each raster cell is centred on one.
    const double half = 0.5 * (map.maxRad - map.minRad) / (n - 1);
    raster_->setValueMatrix(values, n);
    raster_->setInterval(Qt::XAxis, QwtInterval(map.minRad - half, map.maxRad + half));
    raster_->setInterval(Qt::YAxis, QwtInterval(map.minRad - half, map.maxRad + half));
    spectrogram_->invalidateCache();
    ringNames_[0] = QString::number(map.ringX + 1);
    ringNames_[1] = QString::number(map.ringY + 1);
    navigator_->setHome(QRectF(QPointF(map.minRad, map.minRad), QPointF(map.maxRad, map.maxRad)));
    setAxisTitle(xBottom, axisText(QString("φ ring %1 (rad)").arg(map.ringX + 1)));
    setAxisTitle(yLeft, axisText(QString("φ ring %1 (rad)").arg(map.ringY + 1)));
}

void DetuningMapPlot::setTrajectory(const QVector<QPointF>& phasesRad) {
    trajectory_->setSamples(phasesRad);
    start_->setVisible(!phasesRad.isEmpty());
    now_->setVisible(!phasesRad.isEmpty());
    if (!phasesRad.isEmpty()) {
        start_->setValue(phasesRad.front());
        now_->setValue(phasesRad.back());
    }
}

void DetuningMapPlot::setNote(const QString& note) {
    QwtText text(note);
    QFont font = this->font();
    font.setPointSizeF(font.pointSizeF() * 0.85);
    text.setFont(font);
    text.setColor(QColor(70, 70, 70));
    setFooter(text);
}

QString DetuningMapPlot::note() const { return footer().text(); }

int DetuningMapPlot::trajectoryPointCount() const { return static_cast<int>(trajectory_->dataSize()); }

// ---------------------------------------------------------------- heaters

namespace {

class HeaterBars : public QwtPlotBarChart {
public:
    double limitV = 0;
    QwtColumnSymbol* specialSymbol(int index, const QPointF& sample) const override {
        (void)index;
        auto* symbol = new QwtColumnSymbol(QwtColumnSymbol::Box);
        symbol->setFrameStyle(QwtColumnSymbol::Plain);
        symbol->setLineWidth(1);
        // A heater at its limit is drawn red: the method is pushing against it.
        const bool atLimit = limitV > 0 && sample.y() >= limitV - 1e-9;
        QPalette palette;
        palette.setColor(QPalette::Window, atLimit ? kLimitColor : QColor(230, 140, 40));
        palette.setColor(QPalette::Dark, QColor(90, 50, 10));
        symbol->setPalette(palette);
        return symbol;
    }
};

class RingScaleDraw : public QwtScaleDraw {
public:
    QwtText label(double value) const override {
        const double rounded = std::round(value);
        if (std::abs(value - rounded) > 1e-6 || rounded < 0) return QwtText();
        return QwtText(QString("R%1").arg(static_cast<int>(rounded) + 1));
    }
};

}  // namespace

HeaterPlot::HeaterPlot(QWidget* parent) : QwtPlot(parent) {
    setObjectName("heaterPlot");
    styleCommon(this, "Heater voltages");
    setAxisTitle(xBottom, axisText("Ring"));
    setAxisTitle(yLeft, axisText("Voltage (V)"));
    setAxisScaleDraw(xBottom, new RingScaleDraw);
    auto* bars = new HeaterBars;
    bars->setLayoutPolicy(QwtPlotAbstractBarChart::AutoAdjustSamples);
    bars->setSpacing(12);
    bars_ = bars;
    bars_->attach(this);
    limit_ = new QwtPlotMarker("Limit");
    limit_->setLineStyle(QwtPlotMarker::HLine);
    limit_->setLinePen(kLimitColor, 1.5, Qt::DashLine);
    limit_->setLabelAlignment(Qt::AlignLeft | Qt::AlignTop);
    limit_->attach(this);
    navigator_ = new PlotNavigator(this, [this](const QPointF& v) { return readout(v); });
    setRange(5, 3.0, 3.0);
}

QString HeaterPlot::readout(const QPointF& v) const {
    const int ring = static_cast<int>(std::lround(v.x()));
    QString text = QString("cursor %1 V").arg(v.y(), 0, 'f', 3);
    if (ring >= 0 && ring < voltages_.size())
        text = QString("R%1 %2 V (%3)").arg(ring + 1).arg(voltages_[ring], 0, 'f', 3).arg(text);
    return text;
}

void HeaterPlot::setRange(int ringCount, double voltageLimitV, double vMaxV) {
    ringCount_ = ringCount;
    static_cast<HeaterBars*>(bars_)->limitV = voltageLimitV;
    limit_->setYValue(voltageLimitV);
    QwtText label(QString("limit %1 V").arg(voltageLimitV, 0, 'f', 2));
    label.setColor(kLimitColor);
    limit_->setLabel(label);
    navigator_->setHome(QRectF(QPointF(-0.6, 0), QPointF(ringCount - 0.4, std::max(voltageLimitV, vMaxV) * 1.12)), 1.0);
    setAxisMaxMinor(xBottom, 0);
    if (voltages_.size() != ringCount) setVoltages(std::vector<double>(static_cast<size_t>(ringCount), 0.0));
}

double HeaterPlot::limitV() const { return limit_->yValue(); }

void HeaterPlot::setVoltages(const std::vector<double>& voltagesV) {
    voltages_ = QVector<double>(voltagesV.begin(), voltagesV.end());
    bars_->setSamples(voltages_);
}

// ---------------------------------------------------------------- convergence

ConvergencePlot::ConvergencePlot(QWidget* parent) : QwtPlot(parent) {
    setObjectName("convergencePlot");
    styleCommon(this, "Convergence");
    setAxisTitle(xBottom, axisText("Read number"));
    // a narrow plot: few enough labels that three-digit read counts do not run together
    setAxisMaxMajor(xBottom, 4);
    // Brute sweeps make every reading swing; the best reading so far shows the progress.
    drop_ = makeCurve(this, "Drop reading", QColor(31, 119, 180, 90), 1.0);
    bestDrop_ = makeCurve(this, "Best drop so far", kDropColor, 2.0);
    phaseError_ = makeCurve(this, "Phase error ‖φ‖", QColor(120, 40, 160, 170), 1.0);
    phaseError_->setYAxis(yRight);
    setAxisTitle(yRight, axisText("‖φ‖ (rad)"));
    insertLegend(new QwtLegend, QwtPlot::BottomLegend);
    setReadingUnit("V");
    showPhaseError(true);
    setAxisAutoScale(yRight);
    navigator_ = new PlotNavigator(this, [this](const QPointF& v) { return readout(v); });
    navigator_->setHome(QRectF());  // autoscale while the user has not zoomed
}

QString ConvergencePlot::readout(const QPointF& v) const {
    const long read = std::lround(v.x());
    QString text = QString("read %1, cursor %2 %3").arg(read).arg(v.y(), 0, 'g', 4).arg(readingUnit_);
    if (read >= 1 && read <= reads_.size())
        text += QString("\ndrop %1 %2, best %3 %2")
                    .arg(dropValues_[read - 1], 0, 'g', 4)
                    .arg(readingUnit_)
                    .arg(bestValues_[read - 1], 0, 'g', 4);
    return text;
}

void ConvergencePlot::setReadingUnit(const QString& unit) {
    readingUnit_ = unit;
    setAxisTitle(yLeft, axisText("Drop reading (" + unit + ")"));
}

void ConvergencePlot::clear() {
    reads_.clear();
    dropValues_.clear();
    phaseValues_.clear();
    phaseReads_.clear();
    bestValues_.clear();
    drop_->setSamples(QVector<QPointF>{});
    bestDrop_->setSamples(QVector<QPointF>{});
    phaseError_->setSamples(QVector<QPointF>{});
}

void ConvergencePlot::append(const std::vector<double>& dropReadings, const std::vector<double>& phaseErrorRad) {
    const int first = reads_.size();
    for (size_t i = 0; i < dropReadings.size(); ++i) {
        reads_.push_back(first + static_cast<double>(i) + 1);
        dropValues_.push_back(dropReadings[i]);
        bestValues_.push_back(bestValues_.isEmpty() ? dropReadings[i] : std::max(bestValues_.back(), dropReadings[i]));
        if (i < phaseErrorRad.size()) {
            phaseReads_.push_back(reads_.back());
            phaseValues_.push_back(phaseErrorRad[i]);
        }
    }
    drop_->setSamples(reads_, dropValues_);
    bestDrop_->setSamples(reads_, bestValues_);
    phaseError_->setSamples(phaseReads_, phaseValues_);
}

void ConvergencePlot::showPhaseError(bool show) {
    phaseError_->setVisible(show);
    // No legend entry for a curve hardware cannot have. Qwt 6.1 tells the legend
    // only while the attribute is on: taking it off needs the update asked for.
    phaseError_->setItemAttribute(QwtPlotItem::Legend, show);
    updateLegend(phaseError_);
    enableAxis(yRight, show);
}

}  // namespace ringalign::ui
