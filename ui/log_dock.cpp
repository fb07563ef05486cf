#include "log_dock.hpp"

#include <QCheckBox>
#include <QDateTime>
#include <QFontDatabase>
#include <QFontMetrics>
#include <QHBoxLayout>
#include <QLabel>
#include <QPlainTextEdit>
#include <QSettings>

#include "log_file.hpp"

namespace ringalign::ui {

LogDock::LogDock(QWidget* parent) : QDockWidget("Log", parent) {
    setObjectName("logDock");
    setFeatures(QDockWidget::DockWidgetMovable | QDockWidget::DockWidgetFloatable);
    pane_ = new QPlainTextEdit;
    pane_->setObjectName("logPane");
    pane_->setReadOnly(true);
    pane_->setMaximumBlockCount(5000);
    pane_->setFont(QFontDatabase::systemFont(QFontDatabase::FixedFont));
    setWidget(pane_);
    trafficCheck_ = new QCheckBox("Show device traffic");
    trafficCheck_->setObjectName("trafficCheck");
    trafficCheck_->setChecked(true);
    trafficCheck_->setToolTip("List every line sent to and received from the board and the laser "
                              "(> sent, < received; long lines cut at 160 characters)");
    connect(trafficCheck_, &QCheckBox::toggled, this, &LogDock::trafficShownChanged);
    // The checkbox rides in the dock's title bar: the pane keeps every row it had.
    auto* title = new QWidget;
    auto* row = new QHBoxLayout(title);
    row->setContentsMargins(4, 1, 4, 1);
    row->addWidget(new QLabel("Log"));
    row->addStretch(1);
    row->addWidget(trafficCheck_);
    setTitleBarWidget(title);
    // at least eight lines: a run's stages and a fault's context fit without scrolling
    pane_->setMinimumHeight(QFontMetrics(pane_->font()).lineSpacing() * 8 + 12);
}

int LogDock::startHeight() const { return QFontMetrics(pane_->font()).lineSpacing() * 10 + 12; }

void LogDock::loadSettings(const QSettings& settings) {
    trafficCheck_->setChecked(settings.value("log/showTraffic", true).toBool());
}

void LogDock::saveSettings(QSettings& settings) const { settings.setValue("log/showTraffic", trafficCheck_->isChecked()); }

bool LogDock::trafficShown() const { return trafficCheck_->isChecked(); }

void LogDock::logLine(const QString& line) {
    const QDateTime now = QDateTime::currentDateTime();
    pane_->appendPlainText(now.toString("HH:mm:ss.zzz  ") + line);
    writeLogFile(now.toString("yyyy-MM-dd HH:mm:ss.zzz  ") + line);  // the file outlives the day: with the date
}

void LogDock::logTraffic(const QStringList& lines) {
    // One append per batch: a run's thousands of round trips never flood the event loop.
    ++trafficBatches_;
    trafficLines_ += lines.size();
    if (!trafficCheck_->isChecked()) return;
    const QString text = lines.join('\n');
    pane_->appendPlainText(text);
    writeLogFile(text);
}

}  // namespace ringalign::ui
