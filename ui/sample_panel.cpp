#include "sample_panel.hpp"

#include <QFontMetrics>
#include <QFormLayout>
#include <QLineEdit>
#include <QPlainTextEdit>
#include <QPushButton>
#include <QSettings>

namespace ringalign::ui {

SamplePanel::SamplePanel(QWidget* parent) : QGroupBox("Sample", parent) {
    setObjectName("samplePanel");
    auto* form = new QFormLayout(this);
    sampleEdit_ = new QLineEdit;
    sampleEdit_->setObjectName("sampleIdEdit");
    sampleEdit_->setPlaceholderText("wafer 7, die B3");
    sampleEdit_->setToolTip("The sample measured, as the lab names it (recorded in the session as sample_id)");
    operatorEdit_ = new QLineEdit;
    operatorEdit_->setObjectName("operatorEdit");
    operatorEdit_->setToolTip("Who runs the measurement (recorded as operator)");
    notesEdit_ = new QPlainTextEdit;
    notesEdit_->setObjectName("notesEdit");
    notesEdit_->setTabChangesFocus(true);  // Tab moves on, as in the other fields
    notesEdit_->setToolTip("Free-text notes kept with the session");
    notesEdit_->setFixedHeight(QFontMetrics(notesEdit_->font()).lineSpacing() * 3 + 10);
    relabelButton_ = new QPushButton("Label the shown session");
    relabelButton_->setObjectName("relabelButton");
    relabelButton_->setToolTip("Write these fields into the session shown (an opened or finished run); "
                               "File > Save session as keeps them");
    relabelButton_->setEnabled(false);
    form->addRow("Sample &id", sampleEdit_);
    form->addRow("&Operator", operatorEdit_);
    form->addRow("&Notes", notesEdit_);
    form->addRow(relabelButton_);

    QSettings settings;
    setLabels({settings.value("sample/id").toString().toStdString(),
               settings.value("sample/operator").toString().toStdString(),
               settings.value("sample/notes").toString().toStdString()});
    connect(sampleEdit_, &QLineEdit::textChanged, this, &SamplePanel::save);
    connect(operatorEdit_, &QLineEdit::textChanged, this, &SamplePanel::save);
    connect(notesEdit_, &QPlainTextEdit::textChanged, this, &SamplePanel::save);
    connect(relabelButton_, &QPushButton::clicked, this, [this] { emit relabelSession(labels()); });
}

SessionLabels SamplePanel::labels() const {
    return {sampleEdit_->text().trimmed().toStdString(), operatorEdit_->text().trimmed().toStdString(),
            notesEdit_->toPlainText().trimmed().toStdString()};
}

void SamplePanel::setLabels(const SessionLabels& labels) {
    sampleEdit_->setText(QString::fromStdString(labels.sampleId));
    operatorEdit_->setText(QString::fromStdString(labels.operatorName));
    notesEdit_->setPlainText(QString::fromStdString(labels.notes));
}

void SamplePanel::setSessionShown(bool shown) { relabelButton_->setEnabled(shown); }

void SamplePanel::save() const {
    QSettings settings;
    settings.setValue("sample/id", sampleEdit_->text());
    settings.setValue("sample/operator", operatorEdit_->text());
    settings.setValue("sample/notes", notesEdit_->toPlainText());
}

}  // namespace ringalign::ui
