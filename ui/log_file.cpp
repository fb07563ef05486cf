#include "log_file.hpp"

#include <QDir>
#include <QFileInfo>
#include <QMutex>
#include <QStandardPaths>
#include <memory>

#include "rotating_log.hpp"

namespace ringalign::ui {

namespace {

QMutex logMutex;
std::unique_ptr<RotatingLog> logFile;  // guarded by logMutex

// 1 MB a file and three old ones: weeks of a station's log, never a full disk.
constexpr std::uintmax_t kLogFileBytes = 1u << 20;
constexpr int kOldLogFiles = 3;

}  // namespace

QString defaultLogFilePath() {
    return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/logs/ringalign.log";
}

QString openLogFile(const QString& path) {
    QMutexLocker lock(&logMutex);
    if (logFile && logFile->path() == path.toStdString()) return {};
    QDir().mkpath(QFileInfo(path).absolutePath());
    try {
        logFile = std::make_unique<RotatingLog>(path.toStdString(), kLogFileBytes, kOldLogFiles);
        return {};
    } catch (const std::exception& e) {
        logFile.reset();
        return QString::fromStdString(e.what());
    }
}

QString logFilePath() {
    QMutexLocker lock(&logMutex);
    return logFile ? QString::fromStdString(logFile->path()) : QString();
}

void writeLogFile(const QString& lines) {
    QMutexLocker lock(&logMutex);
    if (logFile) logFile->append(lines.toStdString());
}

}  // namespace ringalign::ui
