// The window's menus: File (the session controller's actions, Quit), the run
// actions with keyboard shortcuts (Station and Alignment), Plots (reset, Save
// figures, each plot's own menu), Help; the log file beside the log pane.
// Part of MainWindow, kept apart from its layout code.
#include <QAction>
#include <QFileDialog>
#include <QFileInfo>
#include <QMessageBox>
#include <QDateTime>
#include <QMenu>
#include <QMenuBar>
#include <QPushButton>

#include "alignment_panel.hpp"
#include "log_file.hpp"
#include "main_window.hpp"
#include "plot_deck.hpp"
#include "plot_export.hpp"
#include "session_controller.hpp"
#include "station_panel.hpp"

namespace ringalign::ui {

void MainWindow::buildMenus() {
    QMenu* file = menuBar()->addMenu("&File");
    sessions_->addFileActions(file);
    file->addSeparator();
    QAction* quit = file->addAction("&Quit", this, &QWidget::close);
    quit->setShortcut(QKeySequence::Quit);
    buildRunMenus();
    buildPlotsMenu();
    QMenu* help = menuBar()->addMenu("&Help");
    help->addAction("&About RingAlign", this, [this] {
        QMessageBox::about(this, "About RingAlign",
                           "RingAlign: automatic resonance alignment of high-order microring filters, "
                           "after Mak et al., IEEE JQE 2015.");
    });
}

void MainWindow::buildPlotsMenu() {
    QMenu* plots = menuBar()->addMenu("&Plots");
    plots_->addResetAction(plots);
    QAction* figuresAction = plots->addAction("Save &figures…", this, [this] {
        const QString dir = QFileDialog::getExistingDirectory(this, "Save figures (PNG, SVG, PDF of every plot) in");
        if (!dir.isEmpty()) saveFigures(dir);
    });
    figuresAction->setShortcut(QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_F));
    plots->addSeparator();
    plots_->addPlotMenus(plots);
}

QStringList MainWindow::saveFigures(const QString& dir) {
    // Named after the session file when there is one: the figures of run-20261213-071026 stay together.
    const QString file = sessions_->currentFile();
    const QString stem = file.isEmpty() ? QString("ringalign") : QFileInfo(file).completeBaseName();
    try {
        const QStringList written = ui::saveFigures(plots_->figures(), dir, stem);
        logLine(QString("Saved %1 figures to %2 (%3-*.png, .svg, .pdf)").arg(written.size()).arg(dir, stem));
        return written;
    } catch (const std::exception& e) {
        showError(QString("cannot save figures: %1").arg(e.what()));
        return {};
    }
}

void MainWindow::buildRunMenus() {
    // Each item clicks its button, so the two can never do different things;
    // a click on a disabled button does nothing, so neither does its shortcut.
    auto add = [this](QMenu* menu, QPushButton* button, const QKeySequence& keys) {
        QAction* action = menu->addAction(button->text());
        action->setObjectName(button->objectName() + "Action");
        action->setShortcut(keys);
        action->setShortcutContext(Qt::WindowShortcut);
        connect(action, &QAction::triggered, button, &QPushButton::click);
        const QString hint = keys.toString(QKeySequence::NativeText);
        button->setToolTip(button->toolTip().isEmpty() ? hint : button->toolTip() + " (" + hint + ")");
        connect(menu, &QMenu::aboutToShow, action, [action, button] { action->setEnabled(button->isEnabled()); });
        // after the menu closes the shortcut must work whatever the button's state was when it showed
        connect(menu, &QMenu::aboutToHide, action, [action] { action->setEnabled(true); });
        return action;
    };
    QMenu* station = menuBar()->addMenu("&Station");
    add(station, stationPanel_->connectButton(), QKeySequence(Qt::CTRL | Qt::Key_K));
    add(station, stationPanel_->disconnectButton(), QKeySequence(Qt::CTRL | Qt::SHIFT | Qt::Key_K));
    QMenu* alignment = menuBar()->addMenu("&Alignment");
    add(alignment, alignmentPanel_->alignButton(), QKeySequence(Qt::CTRL | Qt::Key_Return));
    add(alignment, alignmentPanel_->abortButton(), QKeySequence(Qt::Key_Escape));
    add(alignment, alignmentPanel_->measureButton(), QKeySequence(Qt::CTRL | Qt::Key_M));
}

QString MainWindow::openDefaultLogFile() {
    if (!logFilePath().isEmpty()) return {};  // the command line chose one, or another window opened it
    return openLogFile(defaultLogFilePath());
}

}  // namespace ringalign::ui
