// Time to refresh every plot of the main window with a 10,000-point drop and
// through spectrum pair (initial and live), offscreen: the snapshot applied
// (its live spectrum, detuning map and read phases drawn: the worker computes
// them, here before the clock starts, as station_worker_view.cpp does) and all
// four plots repainted. Goal: under 16 ms per refresh. Run by hand:
//   QT_QPA_PLATFORM=offscreen build/tests/bench/bench_gui_refresh
#include <QApplication>
#include <QEventLoop>
#include <QTimer>
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <vector>

#include "chip.hpp"
#include "main_window.hpp"
#include "plots.hpp"
#include "station_worker.hpp"  // kMapPoints

using namespace ringalign;
using namespace ringalign::ui;
using Clock = std::chrono::steady_clock;

namespace {

double threadCpuMs() {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec / 1e6;
}

void report(const char* what, std::vector<double> ms) {
    std::sort(ms.begin(), ms.end());
    double sum = 0;
    for (double v : ms) sum += v;
    std::printf("  %s: median %.2f ms, mean %.2f ms, 95th percentile %.2f ms, max %.2f ms\n", what, ms[ms.size() / 2],
                sum / ms.size(), ms[ms.size() * 95 / 100], ms.back());
}

}  // namespace

int main(int argc, char** argv) {
    qputenv("QT_QPA_PLATFORM", "offscreen");
    const QByteArray home = qgetenv("TMPDIR").isEmpty() ? "/tmp/ringalign-bench-gui" : qgetenv("TMPDIR") + "/ringalign-bench-gui";
    qputenv("XDG_CONFIG_HOME", home + "/config");  // never the user's settings
    qputenv("XDG_DATA_HOME", home + "/data");
    QApplication app(argc, argv);
    MainWindow window;
    window.resize(1500, 940);
    window.show();
    {
        QEventLoop loop;
        QObject::connect(&window, &MainWindow::spectrumShown, &loop, &QEventLoop::quit);
        QTimer::singleShot(20000, &loop, &QEventLoop::quit);
        window.connectDemoDie("A");
        loop.exec();
    }
    if (!window.isConnected()) {
        std::fprintf(stderr, "bench_gui_refresh: the demo station did not connect\n");
        return 1;
    }
    constexpr int points = 10000;
    window.setLiveSpectrumPoints(points);
    const SimulatedChip chip(*window.station().chip);
    const int rings = chip.spec().ringCount();
    window.spectrumPlot()->setInitialSpectrum(chip.spectrum(1548.6, 1552.6, points, std::vector<double>(rings, 0.0)));

    // Snapshots as a run sends them: ~30 new reads each, heaters moving.
    constexpr int refreshes = 120;
    std::vector<double> ms, cpuMs;
    std::vector<double> codes(static_cast<size_t>(rings), 0.0);
    long reads = 0;
    for (int i = 0; i < refreshes; ++i) {
        RunSnapshot snapshot;
        for (int r = 0; r < 30; ++r) {
            codes[static_cast<size_t>((i + r) % rings)] = (i * 7 + r * 3) % 200;
            snapshot.newReads.push_back({"bench", codes, Reading{0.1 + 0.001 * r, 1.0}});
        }
        reads += 30;
        snapshot.reads = reads;
        snapshot.stage = "bench";
        snapshot.codes = codes;
        for (double c : codes) snapshot.voltagesV.push_back(chip.voltageForCode(c));
        // What the worker adds for a simulator (not the GUI thread's work, so not timed).
        for (const ReadRecord& r : snapshot.newReads) {
            std::vector<double> phases = chip.ringPhasesRad(1550.6, r.codes);
            for (double& p : phases) p = wrapPhase(p);
            snapshot.newPhasesRad.push_back(phases);
        }
        snapshot.liveSpectrum = chip.spectrum(1548.6, 1552.6, points, codes);
        snapshot.map = computeDetuningMap(chip.response(), chip.ringPhasesRad(1550.6, codes), 0, 1, kMapPoints);
        snapshot.mapAlignedPower = chip.response().alignedDropPower();
        snapshot.mapRingX = 0;
        snapshot.mapRingY = 1;
        const auto t0 = Clock::now();
        const double cpu0 = threadCpuMs();
        window.applySnapshot(snapshot);
        window.repaintPlots();
        cpuMs.push_back(threadCpuMs() - cpu0);
        ms.push_back(std::chrono::duration<double, std::milli>(Clock::now() - t0).count());
    }
    std::printf("GUI refresh, all four plots, %d-point drop+through pair (initial and live), %d reads plotted at the end,"
                " 1500x940 offscreen, %d refreshes (goal < 16 ms):\n", points, static_cast<int>(reads), refreshes);
    report("wall time", ms);
    report("GUI-thread CPU time (what a loaded machine cannot inflate)", cpuMs);
    return 0;
}
