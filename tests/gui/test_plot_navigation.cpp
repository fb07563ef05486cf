// What an engineer does with the plots after an alignment: drags a rubber band
// around the passband, reads the 1 dB edge off the cursor, finds the edge
// markers where the passband figures say, keeps the zoom while the data
// changes, zooms with the wheel, pans, resets, and exports every plot as
// PNG, SVG and PDF (checked as real files) and to the clipboard.
// RINGALIGN_SCREENSHOT_DIR (optional): where the zoomed screenshot and the figures go.
#include <qwt_plot_canvas.h>
#include <qwt_scale_map.h>

#include <QClipboard>
#include <QFile>
#include <QImage>
#include <QSvgRenderer>
#include <QXmlStreamReader>
#include <cmath>

#include "gui_test_support.hpp"
#include "plot_export.hpp"
#include "plot_navigator.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

QPoint canvasPoint(QwtPlot& plot, double x, double y) {
    return QPoint(qRound(plot.transform(QwtPlot::xBottom, x)), qRound(plot.transform(QwtPlot::yLeft, y)));
}

void send(QWidget* w, QEvent::Type type, const QPoint& at, Qt::MouseButton button, Qt::MouseButtons held) {
    QMouseEvent event(type, at, w->mapToGlobal(at), button, held, Qt::NoModifier);
    QApplication::sendEvent(w, &event);
}

// A press-drag-release with `button`, as a hand does it (a few moves on the way).
void drag(QWidget* canvas, const QPoint& from, const QPoint& to, Qt::MouseButton button) {
    send(canvas, QEvent::MouseButtonPress, from, button, button);
    for (int step = 1; step <= 4; ++step)
        send(canvas, QEvent::MouseMove, from + (to - from) * step / 4, Qt::NoButton, button);
    send(canvas, QEvent::MouseButtonRelease, to, button, Qt::NoButton);
    QApplication::processEvents();
}

void hover(QWidget* canvas, const QPoint& at) {
    QEnterEvent enter(at, at, canvas->mapToGlobal(at));
    QApplication::sendEvent(canvas, &enter);
    send(canvas, QEvent::MouseMove, at, Qt::NoButton, Qt::NoButton);
    QApplication::processEvents();
}

// The first number after `label` in the text, NaN if none.
double numberAfter(const QString& text, const QString& label) {
    const int at = text.indexOf(label);
    if (at < 0) return std::nan("");
    QString rest = text.mid(at + label.size()).trimmed();
    rest.replace(QChar(0x2212), '-');
    return rest.section(' ', 0, 0).toDouble();
}

QByteArray readAll(const QString& path) {
    QFile f(path);
    return f.open(QIODevice::ReadOnly) ? f.readAll() : QByteArray();
}

}  // namespace

class PlotNavigationTest : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() {
        window_ = new MainWindow;
        window_->resize(1400, 900);
        window_->show();
        child<QSpinBox>(*window_, "paceSpin")->setValue(0);
        QVERIFY(pickDie(*window_, "C"));
        typeTarget(*window_, 1550.6);
        QSignalSpy finished(window_, &MainWindow::alignmentFinished);
        click(*window_, "alignButton");
        QVERIFY(finished.wait(120000));
        QVERIFY(finished.first().first().toBool());
        QApplication::processEvents();
    }
    void cleanupTestCase() { delete window_; }

    void markersSitOnThePassbandFigures() {
        const SpectrumPlot& plot = *window_->spectrumPlot();
        const PassbandMetrics& m = plot.markedPassband();
        const Session& s = *window_->lastSession();
        // the markers are the figures of the spectrum shown, as the session measured them
        QCOMPARE(m.centerNm, s.metricsAfter.centerNm);
        QCOMPARE(m.edge3dbHighNm - m.edge3dbLowNm, s.metricsAfter.bw3dbNm);
        QCOMPARE(m.edge1dbHighNm - m.edge1dbLowNm, s.metricsAfter.bw1dbNm);
        QVERIFY(m.edge3dbLowNm < m.edge1dbLowNm && m.edge1dbLowNm < m.centerNm);
        QVERIFY(m.centerNm < m.edge1dbHighNm && m.edge1dbHighNm < m.edge3dbHighNm);
    }

    void rubberBandZoomsToThePassbandAndTheCursorReadsTheEdge() {
        SpectrumPlot& plot = *window_->spectrumPlot();
        PlotNavigator& nav = *plot.navigator();
        const QRectF home = nav.view();
        const PassbandMetrics& m = plot.markedPassband();
        const double pad = 0.3 * m.bw3dbNm;
        const double top = m.insertionLossDb + 1.0, bottom = m.insertionLossDb - 5.0;
        drag(plot.canvas(), canvasPoint(plot, m.edge3dbLowNm - pad, top),
             canvasPoint(plot, m.edge3dbHighNm + pad, bottom), Qt::LeftButton);
        QVERIFY(nav.isZoomed());
        const QRectF view = nav.view();
        const double pixelNm = home.width() / plot.canvas()->width();
        QVERIFY2(std::fabs(view.left() - (m.edge3dbLowNm - pad)) < 2 * pixelNm, qPrintable(QString::number(view.left(), 'f', 4)));
        QVERIFY(std::fabs(view.right() - (m.edge3dbHighNm + pad)) < 2 * pixelNm);
        QVERIFY(view.width() < home.width() / 5);
        QVERIFY(std::fabs(view.bottom() - top) < 0.2 && std::fabs(view.top() - bottom) < 0.2);
        plot.replot();

        // The cursor on the upper 1 dB edge reads its wavelength and the drop there: 1 dB under the peak.
        const QPoint edge = canvasPoint(plot, m.edge1dbHighNm, m.insertionLossDb - 1.0);
        const QString text = nav.readoutAt(edge);
        const double readNm = text.section(' ', 0, 0).toDouble();
        const double zoomedPixelNm = view.width() / plot.canvas()->width();
        QVERIFY2(std::fabs(readNm - m.edge1dbHighNm) < zoomedPixelNm, qPrintable(text));
        const double dropDb = numberAfter(text, "drop");
        QVERIFY2(std::fabs(dropDb - (m.insertionLossDb - 1.0)) < 0.05, qPrintable(text));
        QVERIFY(text.contains("through"));
        hover(plot.canvas(), edge);

        if (qEnvironmentVariableIsSet("RINGALIGN_SCREENSHOT_DIR")) {
            const QString path = qEnvironmentVariable("RINGALIGN_SCREENSHOT_DIR") + "/zoomed-passband.png";
            QVERIFY(window_->grab().save(path));
            qInfo("screenshot: %s", qPrintable(path));
        }

        // A run updating the spectrum does not take the view away; reset brings the data's view back.
        plot.setCurrentSpectrum(window_->lastSession()->spectrumBefore);
        QCOMPARE(nav.view(), view);
        plot.setCurrentSpectrum(window_->lastSession()->spectrumAfter);
        nav.reset();
        QVERIFY(!nav.isZoomed());
        QCOMPARE(nav.view(), home);
    }

    void wheelZoomsAndMiddleDragPans() {
        SpectrumPlot& plot = *window_->spectrumPlot();
        PlotNavigator& nav = *plot.navigator();
        const QRectF home = nav.view();
        const QPoint centre = plot.canvas()->rect().center();
        QWheelEvent wheel(centre, plot.canvas()->mapToGlobal(centre), QPoint(), QPoint(0, 120), Qt::NoButton,
                          Qt::NoModifier, Qt::NoScrollPhase, false);
        QApplication::sendEvent(plot.canvas(), &wheel);
        plot.replot();
        QVERIFY(nav.isZoomed());
        QVERIFY2(nav.view().width() < 0.95 * home.width(), qPrintable(QString::number(nav.view().width())));
        const QRectF zoomed = nav.view();
        drag(plot.canvas(), centre, centre + QPoint(plot.canvas()->width() / 4, 0), Qt::MiddleButton);
        plot.replot();
        QVERIFY2(nav.view().left() < zoomed.left() - 0.1 * zoomed.width(), "dragging right shows shorter wavelengths");
        QVERIFY(std::fabs(nav.view().width() - zoomed.width()) < 1e-9 * home.width() + 1e-9);
        nav.reset();
        QCOMPARE(nav.view(), home);
    }

    void mapAndHeaterReadouts() {
        DetuningMapPlot& map = *window_->mapPlot();
        // both rings on resonance is the aligned peak: 0 dB re. aligned
        const QString text = map.navigator()->readoutAtValue(QPointF(0, 0));
        QVERIFY2(text.startsWith("φ1 0.000 rad, φ2 0.000 rad"), qPrintable(text));
        QVERIFY2(std::fabs(numberAfter(text, "drop")) < 0.2, qPrintable(text));
        QVERIFY2(numberAfter(map.navigator()->readoutAtValue(QPointF(2.5, -2.5)), "drop") < -6, "far off resonance");

        HeaterPlot& heaters = *window_->heaterPlot();
        const QVector<double> volts = heaters.voltages();
        const QString h = heaters.navigator()->readoutAtValue(QPointF(2.1, 1.5));
        QVERIFY2(h.startsWith(QString("R3 %1 V").arg(volts[2], 0, 'f', 3)), qPrintable(h));
        QVERIFY(h.contains("cursor 1.500 V"));
        const QString c = window_->convergencePlot()->navigator()->readoutAtValue(QPointF(10, 1));
        QVERIFY2(c.startsWith("read 10,") && c.contains("drop"), qPrintable(c));
    }

    void savesEveryFigureAsRealFiles() {
        QTemporaryDir dir;
        const QStringList written = window_->saveFigures(dir.path());
        QCOMPARE(written.size(), 12);
        for (const QString& path : written) {
            const QByteArray bytes = readAll(path);
            QVERIFY2(bytes.size() > 2000, qPrintable(path));
            if (path.endsWith(".png")) {
                QVERIFY(bytes.startsWith("\x89PNG\r\n\x1a\n"));
                const QImage image(path);
                QCOMPARE(image.size(), QSize(qRound(kFigureWidthMm / 25.4 * kFigureDpi), qRound(kFigureHeightMm / 25.4 * kFigureDpi)));
                // not a blank page: the curves and axes put dark pixels on it
                int dark = 0;
                for (int y = 0; y < image.height(); y += 3)
                    for (int x = 0; x < image.width(); x += 3) dark += qGray(image.pixel(x, y)) < 128;
                QVERIFY2(dark > 200, qPrintable(path));
            } else if (path.endsWith(".svg")) {
                QXmlStreamReader xml(bytes);
                int paths = 0;
                while (!xml.atEnd())
                    if (xml.readNext() == QXmlStreamReader::StartElement && (xml.name() == "path" || xml.name() == "polyline")) ++paths;
                QVERIFY2(!xml.hasError(), qPrintable(path + ": " + xml.errorString()));
                QVERIFY2(paths > 10, qPrintable(path));
                QVERIFY(QSvgRenderer(path).isValid());
            } else {
                QVERIFY(path.endsWith(".pdf"));
                QVERIFY(bytes.startsWith("%PDF-"));
                QVERIFY(bytes.trimmed().endsWith("%%EOF"));
                QVERIFY(bytes.contains("/Type /Page") || bytes.contains("/Type/Page"));
            }
        }
        QVERIFY(written.contains(dir.filePath("ringalign-spectrum.svg")));
        QVERIFY(written.contains(dir.filePath("ringalign-detuning-map.pdf")));
        QVERIFY(!exportPlot(window_->spectrumPlot(), dir.filePath("plot.bmp")).isEmpty());
        QVERIFY(!exportPlot(window_->spectrumPlot(), dir.filePath("no/such/dir/plot.png")).isEmpty());
        QVERIFY(window_->saveFigures(dir.filePath("no/such/dir")).isEmpty());
        QVERIFY(window_->statusError().contains("no/such/dir"));

        if (qEnvironmentVariableIsSet("RINGALIGN_SCREENSHOT_DIR"))  // the figures, to open and look at
            QCOMPARE(window_->saveFigures(qEnvironmentVariable("RINGALIGN_SCREENSHOT_DIR")).size(), 12);

        copyPlotToClipboard(window_->spectrumPlot());
        const QImage copied = QApplication::clipboard()->image();
        QCOMPARE(copied.size(), plotImage(window_->spectrumPlot()).size());
    }

private:
    MainWindow* window_ = nullptr;
};

RINGALIGN_GUI_TEST_MAIN(PlotNavigationTest)
#include "test_plot_navigation.moc"
