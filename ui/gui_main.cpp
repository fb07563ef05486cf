// The desktop application: `ringalign [--demo] [FILE...]`,
// `ringalign --screenshot OUT.png [--demo [--align NM] | FILE]`.
#include <QApplication>
#include <QElapsedTimer>
#include <QEventLoop>
#include <QTimer>
#include <algorithm>
#include <cstdio>
#include <memory>

#include "gui_main.hpp"

#include "log_file.hpp"
#include "main_window.hpp"

namespace {

// Runs the event loop until `signal` fires or timeoutMs passes; true if it fired.
template <typename Signal>
bool waitFor(ringalign::ui::MainWindow& window, Signal signal, int timeoutMs) {
    QEventLoop loop;
    bool fired = false;
    auto connection = QObject::connect(&window, signal, &loop, [&] {
        fired = true;
        loop.quit();
    });
    QTimer::singleShot(timeoutMs, &loop, &QEventLoop::quit);
    loop.exec();
    QObject::disconnect(connection);
    return fired;
}

// Renders the window to path: after connecting the demo die (and aligning,
// if asked), or with a session loaded. Exit code as documented for --screenshot.
int takeScreenshot(ringalign::ui::MainWindow& window, const ringalign::ui::GuiLaunch& launch) {
    window.resize(1500, 940);
    window.show();
    if (!launch.files.empty() && !window.openSession(QString::fromStdString(launch.files.front()))) {
        std::fprintf(stderr, "ringalign: cannot open %s: %s\n", launch.files.front().c_str(),
                     qPrintable(window.statusError()));
        return 2;
    }
    if (launch.demo) {
        window.connectDemoDie("A");
        if (!waitFor(window, &ringalign::ui::MainWindow::spectrumShown, 30000)) {
            std::fprintf(stderr, "ringalign: the demo station did not come up: %s\n", qPrintable(window.statusError()));
            return 3;
        }
    }
    bool aligned = true;
    if (launch.alignFirst && launch.holdSeconds > 0) {
        window.setTargetNm(launch.alignNm);
        window.setHold(launch.holdSeconds, QString::fromStdString(launch.holdDrift));
        QObject::connect(&window, &ringalign::ui::MainWindow::holdFinished, [&aligned](bool held) { aligned = held; });
        window.startHold();
        if (!waitFor(window, &ringalign::ui::MainWindow::holdFinished, 600000)) {
            std::fprintf(stderr, "ringalign: the hold did not finish within 600 s\n");
            return 3;
        }
        std::fprintf(stderr, "ringalign: %s\n", aligned ? "held" : "lost the filter");
    } else if (launch.alignFirst) {
        window.setTargetNm(launch.alignNm);
        QElapsedTimer clock;
        clock.start();
        QObject::connect(&window, &ringalign::ui::MainWindow::alignmentFinished, [&aligned](bool ok) { aligned = ok; });
        window.startAlignment();
        if (!waitFor(window, &ringalign::ui::MainWindow::alignmentFinished, 300000)) {
            std::fprintf(stderr, "ringalign: alignment did not finish within 300 s\n");
            return 3;
        }
        std::fprintf(stderr, "ringalign: %s after %.1f s\n", aligned ? "aligned" : "not aligned", clock.elapsed() / 1000.0);
    }
    QApplication::processEvents();
    const QString path = QString::fromStdString(launch.screenshotPath);
    if (!window.grab().save(path, "PNG")) {
        std::fprintf(stderr, "ringalign: cannot write the screenshot to %s\n", qPrintable(path));
        return 3;
    }
    std::fprintf(stderr, "ringalign: screenshot written to %s\n", qPrintable(path));
    return aligned ? 0 : 1;
}

}  // namespace

namespace ringalign::ui {

int runGui(const char* program, const GuiLaunch& launch) {
    static int argc = 1;  // QApplication keeps references to both
    static char* argv[] = {const_cast<char*>(program), nullptr};
    QApplication app(argc, argv);
    QApplication::setOrganizationName("RingAlign");
    QApplication::setApplicationName("RingAlign");
    QApplication::setApplicationVersion(RINGALIGN_UI_VERSION);
    QApplication::setDesktopFileName("io.github.ringalign.RingAlign");
    if (!launch.logFile.empty()) {
        const QString problem = openLogFile(QString::fromStdString(launch.logFile));
        if (!problem.isEmpty()) {
            std::fprintf(stderr, "ringalign: --log-file: %s\n", qPrintable(problem));
            return 3;
        }
    }

    if (!launch.screenshotPath.empty()) {
        MainWindow window;
        return takeScreenshot(window, launch);
    }
    // One window per file (a file manager may hand over several); errors show in each window's status.
    std::vector<std::unique_ptr<MainWindow>> windows;
    const size_t count = std::max<size_t>(1, launch.files.size());
    for (size_t i = 0; i < count; ++i) {
        windows.push_back(std::make_unique<MainWindow>());
        windows.back()->show();
        if (i < launch.files.size()) windows.back()->openSession(QString::fromStdString(launch.files[i]));
    }
    if (launch.demo) windows.front()->connectDemoDie("A");
    return app.exec();
}

}  // namespace ringalign::ui
