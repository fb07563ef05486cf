#pragma once
// The window's sessions: the one shown (the last run's, or one opened from a
// file), File > Open / Save as / Export (CSV, HDF5) / Open recent, where a new
// run is journaled and which journals were left behind. Errors and what was
// done go out as problem() and log() lines; never a dialog but the file choosers.
#include <QObject>
#include <QString>
#include <optional>

#include "session.hpp"

class QMenu;
class QWidget;

namespace ringalign::ui {

class SpectrumPlot;

class SessionController : public QObject {
    Q_OBJECT
public:
    // dialogParent: the file choosers' parent; spectra: what Export spectra writes (the shown ones).
    SessionController(QWidget* dialogParent, const SpectrumPlot* spectra);

    // Open, Save as, Export spectra as CSV, Apply codes from session, Export as
    // HDF5 and Open recent, in that order, at the end of `file`.
    void addFileActions(QMenu* file);

    bool open(const QString& path);             // shown(); recent files
    bool save(const QString& path);             // the shown session, atomically
    bool exportSpectraCsv(const QString& path);  // with the session's metadata as "#" lines
    bool exportHdf5(const QString& path);        // export/session_hdf5.hpp
    // A run ended: its session is the one shown, not saved anywhere yet.
    void setRunSession(const Session& session);
    // Writes the labels into the shown session (kept by the next save).
    void relabel(const SessionLabels& labels);

    const std::optional<Session>& session() const { return session_; }
    bool isSaved() const { return saved_; }  // no change since it was opened or saved
    QString currentFile() const { return currentFile_; }  // "" for a run not saved yet
    QStringList recentFiles() const;   // newest first, at most kMaxRecentFiles

    // Where a new run is journaled (the runs directory of the data directory).
    static QString journalPathForNewRun();
    // The journals of runs that were cut off (a crash, a power loss), newest first.
    static QStringList unfinishedRuns();

    static constexpr int kMaxRecentFiles = 8;

signals:
    void shown(const ringalign::Session& session);  // opened from a file: the window shows it
    void applyCodesRequested(const QString& path);
    void problem(const QString& what);
    void log(const QString& line);

private:
    void addRecentFile(const QString& path);
    void rebuildRecentMenu();

    QWidget* dialogParent_;
    const SpectrumPlot* spectra_;
    QMenu* recentMenu_ = nullptr;
    std::optional<Session> session_;
    bool saved_ = true;
    QString currentFile_;
};

}  // namespace ringalign::ui
