#pragma once
// The Log dock: every line the window logs, stamped with the time, and (when
// "Show device traffic" is ticked) what the devices said, one append per
// batch; each line also goes to the log file (log_file.hpp). It opens at
// about ten lines and never shrinks below eight.
#include <QDockWidget>
#include <QStringList>

class QCheckBox;
class QPlainTextEdit;
class QSettings;

namespace ringalign::ui {

class LogDock : public QDockWidget {
    Q_OBJECT
public:
    explicit LogDock(QWidget* parent = nullptr);

    void loadSettings(const QSettings& settings);  // whether traffic is shown (default yes)
    void saveSettings(QSettings& settings) const;

    void logLine(const QString& line);            // "HH:mm:ss.zzz  line" (the file: with the date)
    void logTraffic(const QStringList& lines);    // one batch of the devices' lines
    bool trafficShown() const;
    int trafficBatches() const { return trafficBatches_; }  // received, shown or not
    long trafficLines() const { return trafficLines_; }
    int startHeight() const;  // about ten lines: for QMainWindow::resizeDocks

signals:
    void trafficShownChanged(bool shown);

private:
    QPlainTextEdit* pane_;
    QCheckBox* trafficCheck_;
    int trafficBatches_ = 0;
    long trafficLines_ = 0;
};

}  // namespace ringalign::ui
