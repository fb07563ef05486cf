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
    insertLegend(new QwtLegend, QwtPlot::BottomLegend);
    setAxisScale(xBottom, 1549, 1552);
    setAxisScale(yLeft, -60, 2);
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
    rescale();
}

void SpectrumPlot::setReferenceNm(double wavelengthNm) {
    referenceNm_ = wavelengthNm;
    reference_->setXValue(wavelengthNm);
    QwtText label(QString(" λref %1 nm").arg(wavelengthNm, 0, 'f', 3));
    label.setColor(kReferenceColor);
    reference_->setLabel(label);
    reference_->setVisible(true);
}

void SpectrumPlot::clearSpectra() {
    current_ = Spectrum{};
    initial_ = Spectrum{};
    for (auto* curve : {drop_, thru_, initialDrop_, initialThru_}) curve->setSamples(QVector<QPointF>{});
}

void SpectrumPlot::rescale() {
    const Spectrum& s = current_.empty() ? initial_ : current_;
    if (s.empty()) return;
    setAxisScale(xBottom, s.wavelengthNm.front(), s.wavelengthNm.back());
    // Keep the top of the passband and ~60 dB below it: deeper is noise floor.
    double top = -300;
    for (const Spectrum* sp : {&current_, &initial_})
        for (size_t i = 0; i < sp->size(); ++i) top = std::max({top, sp->dropDb[i], sp->thruDb[i]});
    top = std::ceil(top / 5.0) * 5.0 + 2;
    setAxisScale(yLeft, top - 62, top);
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

    setAxisScale(xBottom, -M_PI, M_PI);
    setAxisScale(yLeft, -M_PI, M_PI);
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
    setAxisScale(xBottom, map.minRad, map.maxRad);
    setAxisScale(yLeft, map.minRad, map.maxRad);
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
    setRange(5, 3.0, 3.0);
}

void HeaterPlot::setRange(int ringCount, double voltageLimitV, double vMaxV) {
    ringCount_ = ringCount;
    static_cast<HeaterBars*>(bars_)->limitV = voltageLimitV;
    limit_->setYValue(voltageLimitV);
    QwtText label(QString("limit %1 V").arg(voltageLimitV, 0, 'f', 2));
    label.setColor(kLimitColor);
    limit_->setLabel(label);
    setAxisScale(yLeft, 0, std::max(voltageLimitV, vMaxV) * 1.12);
    setAxisScale(xBottom, -0.6, ringCount - 0.4, 1.0);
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
    // Brute sweeps make every reading swing; the best reading so far shows the progress.
    drop_ = makeCurve(this, "Drop reading", QColor(31, 119, 180, 90), 1.0);
    bestDrop_ = makeCurve(this, "Best drop so far", kDropColor, 2.0);
    phaseError_ = makeCurve(this, "Phase error ‖φ‖", QColor(120, 40, 160, 170), 1.0);
    phaseError_->setYAxis(yRight);
    setAxisTitle(yRight, axisText("‖φ‖ (rad)"));
    insertLegend(new QwtLegend, QwtPlot::BottomLegend);
    setReadingUnit("V");
    showPhaseError(true);
    setAxisAutoScale(xBottom);
    setAxisAutoScale(yLeft);
    setAxisAutoScale(yRight);
}

void ConvergencePlot::setReadingUnit(const QString& unit) { setAxisTitle(yLeft, axisText("Drop reading (" + unit + ")")); }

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
