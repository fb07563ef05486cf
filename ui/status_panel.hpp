#pragma once
// The Status box: where a run is (stage, reads, elapsed time), how it ended
// (result and passband figures) and the last error, one line each. A fault
// shows here and in the log, never in a dialog.
#include <QGroupBox>

#include "metrics.hpp"
#include "session.hpp"
#include "session_result.hpp"

class QLabel;

namespace ringalign::ui {

class StatusPanel : public QGroupBox {
    Q_OBJECT
public:
    explicit StatusPanel(QWidget* parent = nullptr);

    // A run or hold starts: no error, `result` ("running…"), no figures yet.
    void startRun(const QString& result);
    void setStage(const QString& stage);  // "" shows as "—"
    void setProgress(const QString& stage, long reads, double elapsedS);
    void clearProgress();                 // stage "—", 0 reads, 0 s
    void setResult(const QString& result);
    void setError(const QString& what);   // "" clears it
    QString error() const;                // "" when none
    // A session as at its end: its last stage, reads and time, whether it
    // aligned (a journal: "cut off"), the figures of its last spectrum and its
    // result's error; `result` is sessionResult(session), parsed once by the caller.
    void showSession(const Session& session, const SessionResult& result);

private:
    QLabel *stage_, *reads_, *elapsed_, *result_, *passband_, *centre_, *band_, *error_;
};

// "1.234 nm", or "—" for a figure that could not be measured.
QString formatFigure(double value, int decimals, const QString& unit);

}  // namespace ringalign::ui
