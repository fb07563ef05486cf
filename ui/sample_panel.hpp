#pragma once
// What the next run's session records about itself: sample id, operator,
// notes. The fields keep their text between runs and between launches
// (QSettings), and never stand between the user and Align: a run takes
// whatever they hold, empty or not.
#include <QGroupBox>

#include "session.hpp"  // SessionLabels

class QLineEdit;
class QPlainTextEdit;
class QPushButton;

namespace ringalign::ui {

class SamplePanel : public QGroupBox {
    Q_OBJECT
public:
    explicit SamplePanel(QWidget* parent = nullptr);

    SessionLabels labels() const;
    void setLabels(const SessionLabels& labels);
    // Whether "Label the shown session" applies (a session is shown).
    void setSessionShown(bool shown);

signals:
    // The user asked to write these labels into the shown session (then save it).
    void relabelSession(const ringalign::SessionLabels& labels);

private:
    void save() const;

    QLineEdit* sampleEdit_;
    QLineEdit* operatorEdit_;
    QPlainTextEdit* notesEdit_;
    QPushButton* relabelButton_;
};

}  // namespace ringalign::ui
