#include "session_controller.hpp"

#include <QAction>
#include <QDateTime>
#include <QDir>
#include <QFileDialog>
#include <QFileInfo>
#include <QMenu>
#include <QSettings>
#include <QStandardPaths>

#include "plots.hpp"
#include "session_hdf5.hpp"

namespace ringalign::ui {

namespace {

const char* const kSessionFilter = "RingAlign sessions (*.json *.journal);;All files (*)";

QString runsDirectory() { return QStandardPaths::writableLocation(QStandardPaths::AppDataLocation) + "/runs"; }

// The path the user chose, with `suffix` when they typed none; "" when cancelled.
QString withSuffix(QString path, const QString& suffix) {
    if (!path.isEmpty() && QFileInfo(path).suffix().isEmpty()) path += suffix;
    return path;
}

}  // namespace

SessionController::SessionController(QWidget* dialogParent, const SpectrumPlot* spectra)
    : QObject(dialogParent), dialogParent_(dialogParent), spectra_(spectra) {}

void SessionController::addFileActions(QMenu* file) {
    QWidget* parent = dialogParent_;
    file->addAction("&Open session…", this, [this, parent] {
            const QString path = QFileDialog::getOpenFileName(parent, "Open session", QString(), kSessionFilter);
            if (!path.isEmpty()) open(path);
        })->setShortcut(QKeySequence::Open);
    file->addAction("&Save session as…", this, [this, parent] {
            if (!session_) {
                emit problem("nothing to save: run an alignment or open a session first");
                return;
            }
            const QString path = withSuffix(
                QFileDialog::getSaveFileName(parent, "Save session", currentFile_, "RingAlign sessions (*.json)"), ".json");
            if (!path.isEmpty()) save(path);
        })->setShortcut(QKeySequence::Save);
    file->addAction("&Export spectra as CSV…", this, [this, parent] {
        const QString path = withSuffix(QFileDialog::getSaveFileName(parent, "Export spectra", QString(), "CSV (*.csv)"), ".csv");
        if (!path.isEmpty()) exportSpectraCsv(path);
    });
    file->addAction("&Apply codes from session…", this, [this, parent] {
        const QString path = QFileDialog::getOpenFileName(parent, "Apply codes from session", QString(), kSessionFilter);
        if (!path.isEmpty()) emit applyCodesRequested(path);
    });
    file->addAction("Export session as &HDF5…", this, [this, parent] {
        const QString path = withSuffix(
            QFileDialog::getSaveFileName(parent, "Export session as HDF5", QString(), "HDF5 (*.h5 *.hdf5)"), ".h5");
        if (!path.isEmpty()) exportHdf5(path);
    });
    recentMenu_ = file->addMenu("Open &recent");
    recentMenu_->setObjectName("recentMenu");
    rebuildRecentMenu();
}

bool SessionController::open(const QString& path) {
    try {
        Session session = loadSession(path.toStdString());
        session_ = session;
        saved_ = true;
        currentFile_ = path;
        emit shown(session);
        addRecentFile(path);
        emit log(QString("Opened %1 (%2 reads, %3)")
                     .arg(path)
                     .arg(session.reads.size())
                     .arg(session.complete ? "complete" : "recovered from a journal"));
        return true;
    } catch (const std::exception& e) {
        emit problem(QString("cannot open session: %1").arg(e.what()));
        return false;
    }
}

bool SessionController::save(const QString& path) {
    if (!session_) {
        emit problem("nothing to save: run an alignment or open a session first");
        return false;
    }
    try {
        saveSession(*session_, path.toStdString());
        saved_ = true;
        currentFile_ = path;
        addRecentFile(path);
        emit log(QString("Saved session to %1").arg(path));
        return true;
    } catch (const std::exception& e) {
        emit problem(QString("cannot save session: %1").arg(e.what()));
        return false;
    }
}

bool SessionController::exportSpectraCsv(const QString& path) {
    const Spectrum& spectrum = spectra_->currentSpectrum();
    if (spectrum.empty()) {
        emit problem("no spectrum to export: measure one first");
        return false;
    }
    try {
        // what was measured goes along as "#" lines, when the spectra are a session's
        const std::vector<std::string> comments = session_ ? sessionCsvComments(*session_) : std::vector<std::string>{};
        writeSpectrumCsv(spectrum, path.toStdString(), comments);
        emit log(QString("Exported %1 points to %2").arg(spectrum.size()).arg(path));
        if (!spectra_->initialSpectrum().empty()) {
            const QString initialPath = QString::fromStdString(initialSpectrumCsvPath(path.toStdString()));
            writeSpectrumCsv(spectra_->initialSpectrum(), initialPath.toStdString(), comments);
            emit log(QString("Exported the initial spectrum to %1").arg(initialPath));
        }
        return true;
    } catch (const std::exception& e) {
        emit problem(QString("cannot export spectra: %1").arg(e.what()));
        return false;
    }
}

bool SessionController::exportHdf5(const QString& path) {
    if (!session_) {
        emit problem("nothing to export: run an alignment or open a session first");
        return false;
    }
    try {
        writeSessionHdf5(*session_, path.toStdString());
        emit log(QString("Exported the session (%1 reads) to %2").arg(session_->reads.size()).arg(path));
        return true;
    } catch (const std::exception& e) {
        emit problem(QString("cannot export HDF5: %1").arg(e.what()));
        return false;
    }
}

void SessionController::setRunSession(const Session& session) {
    session_ = session;
    saved_ = false;
    currentFile_.clear();
}

void SessionController::relabel(const SessionLabels& labels) {
    if (!session_) return;
    session_->labels = labels;
    saved_ = false;
    emit log(QString("Session labelled: sample \"%1\", operator \"%2\" (File > Save session as keeps it)")
                 .arg(QString::fromStdString(labels.sampleId), QString::fromStdString(labels.operatorName)));
}

QStringList SessionController::recentFiles() const { return QSettings().value("recentFiles").toStringList(); }

void SessionController::addRecentFile(const QString& path) {
    QStringList files = recentFiles();
    const QString absolute = QFileInfo(path).absoluteFilePath();
    files.removeAll(absolute);
    files.prepend(absolute);
    while (files.size() > kMaxRecentFiles) files.removeLast();
    QSettings().setValue("recentFiles", files);
    rebuildRecentMenu();
}

void SessionController::rebuildRecentMenu() {
    if (!recentMenu_) return;
    recentMenu_->clear();
    const QStringList files = recentFiles();
    for (const QString& file : files)
        recentMenu_->addAction(QFileInfo(file).fileName(), this, [this, file] { open(file); })->setToolTip(file);
    recentMenu_->setEnabled(!files.isEmpty());
}

QString SessionController::journalPathForNewRun() {
    // Every run is journaled where the user need not choose: a crash or a
    // forgotten save loses nothing (File > Open reads the journal).
    const QString dir = runsDirectory();
    QDir().mkpath(dir);
    return dir + "/run-" + QDateTime::currentDateTimeUtc().toString("yyyyMMdd-HHmmss-zzz") + ".json";
}

QStringList SessionController::unfinishedRuns() {
    QStringList paths;
    for (const QFileInfo& journal : QDir(runsDirectory()).entryInfoList({"*.journal"}, QDir::Files, QDir::Time))
        paths << journal.absoluteFilePath();
    return paths;
}

}  // namespace ringalign::ui
