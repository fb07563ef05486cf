#pragma once
// The log file every window of the process writes beside its log pane:
// rotating (core/rotating_log.hpp), in the data directory unless the command
// line names one (--log-file). Thread-safe.
#include <QString>

namespace ringalign::ui {

// Where the log goes when the command line does not say: DATA/logs/ringalign.log.
QString defaultLogFilePath();
// Opens (appending) the process's log file; creates its directory. Returns
// an empty string, or why it cannot (the window then logs to the pane only).
QString openLogFile(const QString& path);
// The open log file's path; empty if none.
QString logFilePath();
// Appends lines (each already stamped) to the log file, if one is open.
void writeLogFile(const QString& lines);

}  // namespace ringalign::ui
