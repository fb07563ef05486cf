// The physics the window shows outside a run is the worker's: the detuning map
// of a ring pair and a shown session's ring phases are computed in the
// worker's thread (its signal comes from there), equal the chip's own, and the
// window draws them when the ring pair, the target or the heaters change while
// idle; an answer to an older request is never drawn. A run's snapshots carry
// the phases of their own reads only, one per read.
#include <QMutex>
#include <QTemporaryDir>
#include <QThread>
#include <qwt_text.h>
#include <cmath>

#include "gui_test_support.hpp"
#include "plots.hpp"
#include "station_worker.hpp"

using namespace ringalign;
using namespace ringalign::ui;
using namespace ringalign::ui::test;

namespace {

// Every viewComputed of a worker: the thread that emitted it and what it said.
struct ViewRecorder {
    QMutex mutex;
    QList<QThread*> threads;
    QList<ViewResult> views;
    void listen(const StationWorker* worker) {
        QObject::connect(worker, &StationWorker::viewComputed, worker, [this](const ViewResult& v) {
            QMutexLocker lock(&mutex);
            threads << QThread::currentThread();
            views << v;
        }, Qt::DirectConnection);
    }
    ViewResult last() {
        QMutexLocker lock(&mutex);
        return views.isEmpty() ? ViewResult{} : views.last();
    }
    int count() {
        QMutexLocker lock(&mutex);
        return views.size();
    }
    QList<QThread*> emitters() {
        QMutexLocker lock(&mutex);
        return threads;
    }
};

DetuningMap expectedMap(const ChipSpec& spec, double targetNm, const std::vector<double>& codes, int x, int y) {
    const SimulatedChip chip(spec);
    return computeDetuningMap(chip.response(), chip.ringPhasesRad(targetNm, codes), x, y, kMapPoints);
}

QString axisTitle(const QwtPlot& plot, int axis) { return plot.axisTitle(axis).text(); }

}  // namespace

class ViewWorkerTest : public QObject {
    Q_OBJECT
private slots:
    void initTestCase() {
        qRegisterMetaType<ViewRequest>();
        qRegisterMetaType<ViewResult>();
    }

    void workerComputesTheMapAndPhasesInItsThread() {
        QThread thread;
        auto* worker = new StationWorker;
        worker->moveToThread(&thread);
        thread.start();
        ViewRecorder recorder;
        recorder.listen(worker);
        // the worker emits from its thread: count what arrived rather than wait for the next one
        auto arrived = [&recorder] { return recorder.count(); };
        struct Stop {
            QThread& thread;
            ~Stop() { thread.quit(); thread.wait(); }
        } stop{thread};

        const ChipSpec spec = demoDie("B");
        const int rings = spec.ringCount();
        std::vector<double> codes(static_cast<size_t>(rings));
        for (int i = 0; i < rings; ++i) codes[static_cast<size_t>(i)] = 30.0 * (i + 1);
        ViewRequest request;
        request.serial = 7;
        request.chip = spec;
        request.targetNm = 1550.9;
        request.codes = codes;
        request.ringX = 1;
        request.ringY = rings - 1;
        request.phasesTargetNm = 1550.6;
        request.readCodes = {codes, std::vector<double>(static_cast<size_t>(rings), 0.0)};
        QMetaObject::invokeMethod(worker, [worker, request] { worker->computeView(request); });
        QTRY_COMPARE_WITH_TIMEOUT(arrived(), 1, 10000);
        QCOMPARE(recorder.emitters().first(), &thread);  // not the GUI thread
        QVERIFY(recorder.emitters().first() != QThread::currentThread());

        const ViewResult view = recorder.last();
        QCOMPARE(view.serial, quint64(7));
        QVERIFY(view.error.isEmpty());
        QVERIFY(view.map.has_value());
        const DetuningMap expected = expectedMap(spec, 1550.9, codes, 1, rings - 1);
        QCOMPARE(view.map->ringX, 1);
        QCOMPARE(view.map->ringY, rings - 1);
        QCOMPARE(view.map->points(), kMapPoints);
        QVERIFY((view.map->dropPower - expected.dropPower).cwiseAbs().maxCoeff() < 1e-12);
        QCOMPARE(view.mapAlignedPower, SimulatedChip(spec).response().alignedDropPower());
        QCOMPARE(view.note, QString("True phases at 1550.900 nm; other rings as now"));
        QCOMPARE(view.phasesRad.size(), size_t(2));
        const std::vector<double> truePhases = SimulatedChip(spec).ringPhasesRad(1550.6, codes);
        for (int i = 0; i < rings; ++i) {
            const double wrapped = view.phasesRad[0][static_cast<size_t>(i)];
            QVERIFY(wrapped >= -M_PI - 1e-12 && wrapped <= M_PI + 1e-12);
            QVERIFY(std::fabs(wrapped - wrapPhase(truePhases[static_cast<size_t>(i)])) < 1e-12);
        }

        // codes for another chip: said, nothing drawn; hardware: the design's map, said so
        request.codes = {1, 2};
        request.readCodes = {{1, 2}};
        QMetaObject::invokeMethod(worker, [worker, request] { worker->computeView(request); });
        QTRY_COMPARE_WITH_TIMEOUT(arrived(), 2, 10000);
        QVERIFY(!recorder.last().map && recorder.last().phasesRad.empty());
        QVERIFY2(recorder.last().error.contains("heater codes given for"), qPrintable(recorder.last().error));
        ViewRequest hardware;
        hardware.designModel = true;
        hardware.ringX = 0;
        hardware.ringY = 1;
        QMetaObject::invokeMethod(worker, [worker, hardware] { worker->computeView(hardware); });
        QTRY_COMPARE_WITH_TIMEOUT(arrived(), 3, 10000);
        for (QThread* t : recorder.emitters()) QCOMPARE(t, &thread);
        QVERIFY(recorder.last().map.has_value());
        QCOMPARE(recorder.last().note, QString("Hardware: design model; phases not observable"));

        QMetaObject::invokeMethod(worker, [worker] { worker->deleteLater(); });
    }

    void eachSnapshotCarriesItsOwnReadsPhases() {
        QThread thread;
        auto* worker = new StationWorker;
        worker->moveToThread(&thread);
        thread.start();
        struct Stop {
            QThread& thread;
            ~Stop() { thread.quit(); thread.wait(); }
        } stop{thread};
        qRegisterMetaType<StationInfo>();
        qRegisterMetaType<RunSnapshot>();
        qRegisterMetaType<RunOutcome>();
        worker->setSnapshotIntervalMs(0);  // a snapshot per read: the most chances to resend old phases
        QMutex mutex;
        long reads = 0, phases = 0, mismatched = 0;
        QObject::connect(worker, &StationWorker::snapshot, worker, [&](const RunSnapshot& s) {
            QMutexLocker lock(&mutex);
            reads += static_cast<long>(s.newReads.size());
            phases += static_cast<long>(s.newPhasesRad.size());
            if (s.newPhasesRad.size() != s.newReads.size()) ++mismatched;
        }, Qt::DirectConnection);
        QSignalSpy connected(worker, &StationWorker::connected);
        QSignalSpy finished(worker, &StationWorker::runFinished);
        QMetaObject::invokeMethod(worker, [worker] { worker->connectSimulator("C", 0, 0); });
        QTRY_COMPARE_WITH_TIMEOUT(connected.count(), 1, 20000);
        QTemporaryDir dir;
        const QString session = dir.filePath("run.json");
        QMetaObject::invokeMethod(worker, [worker, session] { worker->align(1550.6, "fast", session); });
        QTRY_COMPARE_WITH_TIMEOUT(finished.count(), 1, 60000);
        QMutexLocker lock(&mutex);
        QVERIFY(reads > 50);
        QCOMPARE(phases, reads);
        QCOMPARE(mismatched, 0L);
        QMetaObject::invokeMethod(worker, [worker] {
            worker->disconnectStation();
            worker->deleteLater();
        });
    }

    void windowDrawsTheWorkersMapWhenIdle() {
        MainWindow window;
        window.show();
        ViewRecorder recorder;
        recorder.listen(window.worker());
        QVERIFY(pickDie(window, "B"));
        QTRY_VERIFY_WITH_TIMEOUT(recorder.count() > 0, 10000);  // the map at connect
        const ChipSpec spec = *window.station().chip;
        const int rings = spec.ringCount();
        DetuningMapPlot& map = *window.mapPlot();

        // the user picks another pair: its map comes from the worker and is drawn
        QSignalSpy shown(&window, &MainWindow::viewShown);
        int before = recorder.count();
        child<QComboBox>(window, "mapRingY")->setCurrentIndex(rings - 1);
        QVERIFY(shown.wait(10000));
        QCOMPARE(recorder.count(), before + 1);
        QCOMPARE(axisTitle(map, QwtPlot::yLeft), QString("φ ring %1 (rad)").arg(rings));
        const std::vector<double> zero(static_cast<size_t>(rings), 0.0);
        QVERIFY((recorder.last().map->dropPower - expectedMap(spec, 1550.6, zero, 0, rings - 1).dropPower)
                    .cwiseAbs()
                    .maxCoeff() < 1e-12);

        // a new target while idle
        before = recorder.count();
        typeTarget(window, 1551.0);
        QTRY_VERIFY_WITH_TIMEOUT(map.note() == "True phases at 1551.000 nm; other rings as now", 10000);
        QVERIFY(recorder.count() > before);

        // heaters set by hand: the map with the others where they now are
        std::vector<double> codes(static_cast<size_t>(rings), 100.0);
        QSignalSpy applied(&window, &MainWindow::heatersApplied);
        shown.clear();
        window.setHeaterCodes(codes);
        QVERIFY(applied.wait(10000));
        QTRY_VERIFY_WITH_TIMEOUT(!shown.isEmpty(), 10000);
        QVERIFY((recorder.last().map->dropPower - expectedMap(spec, 1551.0, codes, 0, rings - 1).dropPower)
                    .cwiseAbs()
                    .maxCoeff() < 1e-12);
        for (QThread* t : recorder.emitters()) QVERIFY(t != QThread::currentThread());

        // two quick changes: only the answer to the last is drawn
        shown.clear();
        child<QComboBox>(window, "mapRingX")->setCurrentIndex(2);
        child<QComboBox>(window, "mapRingX")->setCurrentIndex(1);
        QVERIFY(shown.wait(10000));
        QTest::qWait(200);
        QCOMPARE(shown.count(), 1);
        QCOMPARE(axisTitle(map, QwtPlot::xBottom), QString("φ ring 2 (rad)"));
    }
};

RINGALIGN_GUI_TEST_MAIN(ViewWorkerTest)
#include "test_view_worker.moc"
