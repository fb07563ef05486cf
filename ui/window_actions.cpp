// The window's run actions as menu items with keyboard shortcuts (Station and
// Alignment menus), the log file beside the log pane. Part of MainWindow,
// kept apart from its layout code.
#include <QAction>
#include <QDateTime>
#include <QMenu>
#include <QMenuBar>
#include <QPushButton>

#include "alignment_panel.hpp"
#include "log_file.hpp"
#include "main_window.hpp"
#include "station_panel.hpp"

namespace ringalign::ui {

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
