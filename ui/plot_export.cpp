#include "plot_export.hpp"

#include <qwt_plot.h>
#include <qwt_plot_renderer.h>

#include <QAction>
#include <QApplication>
#include <QClipboard>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QImage>
#include <QMessageBox>
#include <QPainter>
#include <stdexcept>

namespace ringalign::ui {

namespace {

const QSizeF kFigureSizeMm(kFigureWidthMm, kFigureHeightMm);

// A figure on white paper, not the window's frames and grey.
void configure(QwtPlotRenderer& renderer) {
    renderer.setDiscardFlag(QwtPlotRenderer::DiscardBackground);
    renderer.setDiscardFlag(QwtPlotRenderer::DiscardCanvasFrame);
}

}  // namespace

QString exportPlot(QwtPlot* plot, const QString& path) {
    const QString format = QFileInfo(path).suffix().toLower();
    if (format != "png" && format != "svg" && format != "pdf")
        return QString("%1: give the file a .png, .svg or .pdf suffix").arg(path);
    const QFileInfo dir(QFileInfo(path).absolutePath());
    if (!dir.isDir() || !dir.isWritable()) return QString("%1: the folder does not exist or is not writable").arg(path);
    QFile::remove(path);
    QwtPlotRenderer renderer;
    configure(renderer);
    renderer.renderDocument(plot, path, format, kFigureSizeMm, kFigureDpi);
    // QwtPlotRenderer reports nothing: a file that is not there, or empty, is the failure.
    if (QFileInfo(path).size() <= 0) return QString("%1: could not be written").arg(path);
    return {};
}

QImage plotImage(QwtPlot* plot) {
    const double dotsPerMm = kFigureDpi / 25.4;
    QImage image((kFigureSizeMm * dotsPerMm).toSize(), QImage::Format_ARGB32);
    image.setDotsPerMeterX(qRound(dotsPerMm * 1000));
    image.setDotsPerMeterY(qRound(dotsPerMm * 1000));
    image.fill(Qt::white);
    QPainter painter(&image);
    QwtPlotRenderer renderer;
    configure(renderer);
    renderer.render(plot, &painter, QRectF(QPointF(0, 0), image.size()));
    return image;
}

void copyPlotToClipboard(QwtPlot* plot) { QApplication::clipboard()->setImage(plotImage(plot)); }

void addPlotExportActions(QwtPlot* plot, QWidget* owner) {
    auto* copy = new QAction("Copy to clipboard", owner);
    copy->setShortcut(QKeySequence::Copy);
    copy->setShortcutContext(Qt::WidgetShortcut);
    QObject::connect(copy, &QAction::triggered, plot, [plot] { copyPlotToClipboard(plot); });
    owner->addAction(copy);
    for (const QString format : {"PNG", "SVG", "PDF"}) {
        auto* action = new QAction(QString("Export as %1…").arg(format), owner);
        QObject::connect(action, &QAction::triggered, plot, [plot, format] {
            const QString suffix = format.toLower();
            QString path = QFileDialog::getSaveFileName(plot, QString("Export plot as %1").arg(format),
                                                        plot->objectName() + "." + suffix,
                                                        QString("%1 (*.%2)").arg(format, suffix));
            if (path.isEmpty()) return;
            if (QFileInfo(path).suffix().isEmpty()) path += "." + suffix;
            const QString error = exportPlot(plot, path);
            if (!error.isEmpty()) QMessageBox::warning(plot, "Export plot", error);
        });
        owner->addAction(action);
    }
}

QStringList saveFigures(const QVector<std::pair<QwtPlot*, QString>>& plots, const QString& dir, const QString& stem) {
    QStringList written;
    for (const auto& [plot, name] : plots)
        for (const char* suffix : {"png", "svg", "pdf"}) {
            const QString path = QDir(dir).filePath(QString("%1-%2.%3").arg(stem, name, suffix));
            const QString error = exportPlot(plot, path);
            if (!error.isEmpty()) throw std::runtime_error(error.toStdString());
            written << path;
        }
    return written;
}

}  // namespace ringalign::ui
