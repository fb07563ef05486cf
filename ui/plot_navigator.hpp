#pragma once
// What a reader does with a plot, for any QwtPlot of the window: rubber-band
// zoom (left drag; + and - walk the zoom stack), wheel zoom (and Page Up /
// Page Down), pan (middle drag), reset (Home, or the context menu), and a
// cursor readout in the plot's own terms. The view stays where the user put
// it while a run keeps updating the data: the plot hands its preferred view
// to setHome(), which only shows it while the user has not zoomed or panned.
// The context menu (right click) also exports the plot (plot_export.hpp).
#include <QObject>
#include <QRectF>
#include <functional>

class QwtPlot;
class QAction;

namespace ringalign::ui {

class ReadoutZoomer;

class PlotNavigator : public QObject {
    Q_OBJECT
public:
    // readout: the text shown at the cursor for a point in plot coordinates
    // (xBottom, yLeft), e.g. "1550.612 nm, -3.01 dB".
    using Readout = std::function<QString(const QPointF& value)>;
    PlotNavigator(QwtPlot* plot, Readout readout);

    // The view the plot wants (x from left to right, y from bottom to top);
    // shown now unless the user has zoomed or panned. An empty rect means
    // autoscale both axes.
    void setHome(const QRectF& view, double xStep = 0);
    bool isZoomed() const { return zoomed_; }
    // Back to the home view, and forgets the zoom stack.
    void reset();
    // Shows `view` as if the user had dragged a rubber band around it.
    void zoomTo(const QRectF& view);
    // The x and y ranges shown now (xBottom, yLeft).
    QRectF view() const;

    // The readout for a point of the canvas, as the tracker shows it.
    QString readoutAt(const QPoint& canvasPos) const;
    QString readoutAtValue(const QPointF& value) const { return readout_(value); }

    QwtPlot* plot() const { return plot_; }
    QAction* resetAction() const { return resetAction_; }

signals:
    // The user zoomed, panned or reset (not when the data moved the home view).
    void viewChanged();

private:
    void applyHome();
    void markZoomed();

    QwtPlot* plot_;
    Readout readout_;
    ReadoutZoomer* zoomer_;
    QAction* resetAction_;
    QRectF home_;
    double homeXStep_ = 0;
    bool zoomed_ = false;
};

}  // namespace ringalign::ui
