// A user saves a run, opens it again in a fresh window and sees its plots as
// they were at its end; a bad file gives a clear error and loses nothing.
#include <QFile>
#include <QSettings>

#include "alignment_run.hpp"
#include "chip.hpp"
#include "chip_station.hpp"
#include "gui_test_support.hpp"
#include "plots.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

class SessionOpenTest : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() {
        QVERIFY(dir_.isValid());
        sessionPath_ = dir_.filePath("die-d.json");
        MainWindow window;
        window.show();
        child<QSpinBox>(window, "paceSpin")->setValue(0);
        QVERIFY(pickDie(window, "D"));
        typeTarget(window, 1550.3);
        QSignalSpy finished(&window, &MainWindow::alignmentFinished);
        click(window, "alignButton");
        QVERIFY(finished.wait(120000));
        QVERIFY(window.saveSession(sessionPath_));
        saved_ = *window.lastSession();
        savedSpectrum_ = window.spectrumPlot()->currentSpectrum();
        savedVolts_ = window.heaterPlot()->voltages();
        savedResult_ = labelText(window, "resultLabel");
    }

    void openedSessionShowsItsEnd() {
        MainWindow window;  // fresh, not connected to anything
        window.show();
        QVERIFY(!window.isConnected());
        QSignalSpy view(&window, &MainWindow::viewShown);  // the chip's phases come from the worker
        QVERIFY(window.openSession(sessionPath_));
        QVERIFY(view.wait(10000));
        const Session& opened = *window.lastSession();
        QCOMPARE(opened.reads.size(), saved_.reads.size());
        QCOMPARE(window.spectrumPlot()->currentSpectrum().dropDb, savedSpectrum_.dropDb);
        QCOMPARE(window.spectrumPlot()->currentSpectrum().thruDb, savedSpectrum_.thruDb);
        QCOMPARE(window.spectrumPlot()->initialSpectrum().dropDb, saved_.spectrumBefore.dropDb);
        QCOMPARE(window.spectrumPlot()->referenceNm(), 1550.3);
        QCOMPARE(static_cast<size_t>(window.convergencePlot()->pointCount()), saved_.reads.size());
        QCOMPARE(static_cast<size_t>(window.mapPlot()->trajectoryPointCount()), saved_.reads.size());
        QCOMPARE(window.heaterPlot()->voltages().size(), savedVolts_.size());
        for (int i = 0; i < savedVolts_.size(); ++i)
            QVERIFY(std::fabs(window.heaterPlot()->voltages()[i] - savedVolts_[i]) < 1e-9);
        QCOMPARE(labelText(window, "resultLabel"), savedResult_);
        QCOMPARE(labelText(window, "readsLabel"), QString::number(saved_.reads.size()));
        // and it is in the recent files
        const QStringList recent = QSettings().value("recentFiles").toStringList();
        QVERIFY(!recent.isEmpty());
        QCOMPARE(recent.front(), QFileInfo(sessionPath_).absoluteFilePath());
    }

    void aRunAVoltageLimitStoppedSaysWhichRing() {
        // a random chip whose ring 3 needs more than a 2 V limit gives (core/heater_limits.hpp)
        const std::string path = dir_.filePath("limited.json").toStdString();
        ChipStation station(randomChip(11, loadDesign("paper5")), 1550.6, 1);
        station.setVoltageLimitV(2.0);
        AlignmentRunOptions o;
        o.targetNm = 1550.6;
        o.alignment.method = AlignmentMethod::Fast;
        o.sessionPath = path;
        o.spectrumPoints = 601;
        const AlignmentRun run = runAlignment(station, o);
        QVERIFY(!run.success);
        QVERIFY(!run.limits.empty());
        MainWindow window;
        window.show();
        QVERIFY(window.openSession(QString::fromStdString(path)));
        const QString result = labelText(window, "resultLabel");
        QVERIFY2(result.startsWith("not aligned: 2.00 V limit (ring "), qPrintable(result));
        QVERIFY2(result.contains(QString("ring %1 needs up to").arg(run.limits.front().ring + 1)), qPrintable(result));
    }

    void journalOfACutOffRunOpensWithItsReads() {
        const std::string sessionPath = dir_.filePath("cut-off.json").toStdString();
        Session header = saved_;
        header.reads.clear();
        header.complete = false;
        {
            SessionJournal journal(sessionPath, header);  // the run is cut off: never finished
            for (size_t i = 0; i < 40 && i < saved_.reads.size(); ++i) journal.append(saved_.reads[i]);
        }
        MainWindow window;
        window.show();
        QSignalSpy view(&window, &MainWindow::viewShown);
        QVERIFY(window.openSession(QString::fromStdString(journalPathFor(sessionPath))));
        QVERIFY(view.wait(10000));
        QVERIFY(!window.lastSession()->complete);
        QCOMPARE(window.lastSession()->reads.size(), std::min<size_t>(40, saved_.reads.size()));
        QCOMPARE(window.convergencePlot()->pointCount(), static_cast<int>(window.lastSession()->reads.size()));
        QCOMPARE(labelText(window, "resultLabel"), QString("cut off"));
    }

    void badFileIsAClearErrorAndLosesNothing() {
        MainWindow window;
        window.show();
        QVERIFY(window.openSession(sessionPath_));
        const Spectrum before = window.spectrumPlot()->currentSpectrum();
        const QString bad = dir_.filePath("not-a-session.json");
        QFile file(bad);
        QVERIFY(file.open(QIODevice::WriteOnly));
        file.write("{\"schema_version\": 1, \"reads\": 7}");
        file.close();
        QVERIFY(!window.openSession(bad));
        QVERIFY(window.statusError().contains("not-a-session.json"));
        QCOMPARE(window.spectrumPlot()->currentSpectrum().dropDb, before.dropDb);
        QCOMPARE(window.lastSession()->reads.size(), saved_.reads.size());
    }

    void exportsTheShownSpectraAsCsv() {
        MainWindow window;
        window.show();
        QVERIFY(window.openSession(sessionPath_));
        const QString csv = dir_.filePath("spectra.csv");
        QVERIFY(window.exportSpectraCsv(csv));
        const Spectrum read = readSpectrumCsv(csv.toStdString());
        QCOMPARE(read.size(), savedSpectrum_.size());
        QVERIFY(std::fabs(read.dropDb[read.size() / 2] - savedSpectrum_.dropDb[read.size() / 2]) < 1e-3);
        QVERIFY(QFile::exists(dir_.filePath("spectra-initial.csv")));
    }

private:
    QTemporaryDir dir_;
    QString sessionPath_;
    Session saved_;
    Spectrum savedSpectrum_;
    QVector<double> savedVolts_;
    QString savedResult_;
};

RINGALIGN_GUI_TEST_MAIN(SessionOpenTest)
#include "test_session_open.moc"
