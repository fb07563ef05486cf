#pragma once
// A plot as a figure for a report: PNG, SVG or PDF through QwtPlotRenderer
// (the plot as shown: a zoomed view exports zoomed), or an image on the
// clipboard. saveFigures writes every plot of the window in all three.
#include <QString>
#include <QStringList>
#include <QVector>
#include <utility>

class QwtPlot;
class QWidget;
class QImage;

namespace ringalign::ui {

// The figure's size on paper and the raster's resolution: a column-wide figure.
constexpr double kFigureWidthMm = 160, kFigureHeightMm = 100;
constexpr int kFigureDpi = 150;

// The format from the suffix (png, svg, pdf). Returns an empty string on
// success, else why the file could not be written.
QString exportPlot(QwtPlot* plot, const QString& path);
// The plot rendered at the figure size and resolution, on white.
QImage plotImage(QwtPlot* plot);
void copyPlotToClipboard(QwtPlot* plot);
// Adds "Copy to clipboard" and "Export as PNG/SVG/PDF…" to `owner`'s actions
// (its context menu); errors are reported in a message box.
void addPlotExportActions(QwtPlot* plot, QWidget* owner);

// Writes DIR/STEM-NAME.png, .svg and .pdf for each (plot, NAME); returns the
// files written, or throws std::runtime_error naming the first that failed.
QStringList saveFigures(const QVector<std::pair<QwtPlot*, QString>>& plots, const QString& dir, const QString& stem);

}  // namespace ringalign::ui
