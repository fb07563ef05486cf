#include "plot_navigator.hpp"

#include <qwt_plot.h>
#include <qwt_plot_canvas.h>
#include <qwt_plot_magnifier.h>
#include <qwt_plot_panner.h>
#include <qwt_plot_zoomer.h>
#include <qwt_scale_div.h>

#include <QAction>
#include <QColor>

#include "plot_export.hpp"

namespace ringalign::ui {

// The rubber band and the tracker: the readout follows the cursor over the canvas.
class ReadoutZoomer : public QwtPlotZoomer {
public:
    ReadoutZoomer(QWidget* canvas, PlotNavigator::Readout readout)
        : QwtPlotZoomer(canvas, false), readout_(std::move(readout)) {
        setTrackerMode(AlwaysOn);
        setRubberBandPen(QPen(QColor(20, 20, 20), 1, Qt::DashLine));
        setTrackerPen(QPen(QColor(20, 20, 20)));
        // Right click is the context menu: no zooming on it.
        setMousePattern(MouseSelect2, Qt::NoButton);
        setMousePattern(MouseSelect3, Qt::NoButton);
        setMousePattern(MouseSelect6, Qt::NoButton);
        setKeyPattern(KeyHome, Qt::Key_Home);  // Escape is the window's Abort
    }
    std::function<void()> beforeFirstZoom;
    QString readoutAt(const QPoint& canvasPos) const { return trackerText(canvasPos).text(); }

protected:
    QwtText trackerTextF(const QPointF& pos) const override {
        QwtText text(readout_(pos));
        text.setBackgroundBrush(QColor(255, 255, 255, 220));
        text.setColor(QColor(20, 20, 20));
        return text;
    }
    void begin() override {
        // The stack's base is whatever is shown now (the data may have moved it since the last zoom).
        if (zoomRectIndex() == 0 && beforeFirstZoom) beforeFirstZoom();
        QwtPlotZoomer::begin();
    }

private:
    PlotNavigator::Readout readout_;
};

namespace {

// Wheel zoom about the plot's centre; says when it has zoomed.
class NotifyingMagnifier : public QwtPlotMagnifier {
public:
    NotifyingMagnifier(QWidget* canvas, std::function<void()> zoomed)
        : QwtPlotMagnifier(canvas), zoomed_(std::move(zoomed)) {
        setMouseButton(Qt::NoButton);  // right button: the context menu
        setWheelFactor(1 / 0.9);       // Qwt's default zooms out on the wheel turned forward; in, as elsewhere
        setZoomInKey(Qt::Key_PageUp, Qt::NoModifier);
        setZoomOutKey(Qt::Key_PageDown, Qt::NoModifier);
        setAxisEnabled(QwtPlot::yRight, false);  // a colour bar or a second quantity keeps its scale
    }

protected:
    void rescale(double factor) override {
        QwtPlotMagnifier::rescale(factor);
        zoomed_();
    }

private:
    std::function<void()> zoomed_;
};

}  // namespace

PlotNavigator::PlotNavigator(QwtPlot* plot, Readout readout)
    : QObject(plot), plot_(plot), readout_(std::move(readout)) {
    QWidget* canvas = plot->canvas();
    canvas->setFocusPolicy(Qt::StrongFocus);  // Tab reaches the plot; then +, -, Home, Page Up/Down
    canvas->setMouseTracking(true);
    zoomer_ = new ReadoutZoomer(canvas, readout_);
    zoomer_->beforeFirstZoom = [this] { zoomer_->setZoomBase(false); };
    connect(zoomer_, &QwtPlotZoomer::zoomed, this, [this](const QRectF&) {
        if (zoomer_->zoomRectIndex() == 0) {
            zoomed_ = false;  // walked back to the start: the data's view again
            applyHome();
        } else {
            zoomed_ = true;
        }
        emit viewChanged();
    });
    auto* panner = new QwtPlotPanner(canvas);
    panner->setMouseButton(Qt::MiddleButton);
    panner->setAxisEnabled(QwtPlot::yRight, false);
    connect(panner, &QwtPlotPanner::panned, this, [this] { markZoomed(); });
    new NotifyingMagnifier(canvas, [this] { markZoomed(); });

    // The context menu: reset and export, also reachable from the keyboard (the menu key).
    canvas->setContextMenuPolicy(Qt::ActionsContextMenu);
    resetAction_ = new QAction("Reset view", canvas);
    resetAction_->setShortcut(Qt::Key_Home);
    resetAction_->setShortcutContext(Qt::WidgetShortcut);
    connect(resetAction_, &QAction::triggered, this, &PlotNavigator::reset);
    canvas->addAction(resetAction_);
    addPlotExportActions(plot, canvas);
}

void PlotNavigator::setHome(const QRectF& view, double xStep) {
    home_ = view;
    homeXStep_ = xStep;
    if (!zoomed_) applyHome();
}

void PlotNavigator::applyHome() {
    if (home_.isEmpty()) {
        plot_->setAxisAutoScale(QwtPlot::xBottom);
        plot_->setAxisAutoScale(QwtPlot::yLeft);
        return;
    }
    plot_->setAxisScale(QwtPlot::xBottom, home_.left(), home_.right(), homeXStep_);
    plot_->setAxisScale(QwtPlot::yLeft, home_.top(), home_.bottom());  // top() is the lower y of a QRectF
}

void PlotNavigator::markZoomed() {
    zoomed_ = true;
    emit viewChanged();
}

void PlotNavigator::reset() {
    zoomed_ = false;
    applyHome();
    plot_->replot();
    zoomer_->setZoomBase(false);
    emit viewChanged();
}

void PlotNavigator::zoomTo(const QRectF& view) {
    if (zoomer_->zoomRectIndex() == 0) zoomer_->setZoomBase(false);
    zoomer_->zoom(view.normalized());
}

QRectF PlotNavigator::view() const {
    const QwtScaleDiv& x = plot_->axisScaleDiv(QwtPlot::xBottom);
    const QwtScaleDiv& y = plot_->axisScaleDiv(QwtPlot::yLeft);
    return QRectF(QPointF(x.lowerBound(), y.lowerBound()), QPointF(x.upperBound(), y.upperBound()));
}

QString PlotNavigator::readoutAt(const QPoint& canvasPos) const { return zoomer_->readoutAt(canvasPos); }

}  // namespace ringalign::ui
