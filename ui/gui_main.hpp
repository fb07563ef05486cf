#pragma once
// The desktop application's entry point, called by app/main.cpp once the
// command line (parsed there) asks for the window.
#include <string>
#include <vector>

namespace ringalign::ui {

struct GuiLaunch {
    bool demo = false;               // open on the demo wafer, die A connected
    std::string screenshotPath;      // non-empty: render offscreen to this PNG and exit
    bool alignFirst = false;         // with demo and a screenshot: align to alignNm first
    double alignNm = 0;
    double holdSeconds = 0;          // with alignFirst: > 0 holds instead, drifting as holdDrift says
    std::string holdDrift;
    std::vector<std::string> files;  // session files or journals, one window each
    std::string logFile;             // the log file (rotating); empty: DATA/logs/ringalign.log
};

// Runs the window until it closes; the process exit code.
int runGui(const char* program, const GuiLaunch& launch);

}  // namespace ringalign::ui
