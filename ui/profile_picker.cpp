#include "profile_picker.hpp"

#include <QComboBox>
#include <QHBoxLayout>
#include <QPushButton>
#include <QSettings>
#include <QSignalBlocker>

#include "profile_dialog.hpp"

namespace ringalign::ui {

ProfilePicker::ProfilePicker(QWidget* parent) : QWidget(parent) {
    setObjectName("profilePicker");
    auto* row = new QHBoxLayout(this);
    row->setContentsMargins(0, 0, 0, 0);
    combo_ = new QComboBox;
    combo_->setObjectName("profileCombo");
    combo_->setToolTip("Station profile used at Connect: laser power, detector chain, spectra, heater limit, "
                       "watchdog (the same names as `ringalign align --profile NAME`)");
    saveButton_ = new QPushButton("Save profile…");
    saveButton_->setObjectName("saveProfileButton");
    saveButton_->setToolTip("Save the station's settings as a named profile");
    row->addWidget(combo_, 1);
    row->addWidget(saveButton_);
    reload();  // the window chooses the kept profile once it listens (restoreChoice)
    connect(combo_, QOverload<int>::of(&QComboBox::currentIndexChanged), this, &ProfilePicker::onIndexChanged);
    connect(saveButton_, &QPushButton::clicked, this, &ProfilePicker::saveProfileDialog);
}

void ProfilePicker::restoreChoice() { choose(QSettings().value("station/profile").toString()); }

QString ProfilePicker::directory() const { return QString::fromStdString(profilesDirectory()); }

void ProfilePicker::reload() {
    const QString chosen = profile_ ? QString::fromStdString(profile_->name) : QString();
    const QSignalBlocker block(combo_);
    combo_->clear();
    combo_->addItem("(none: built-in settings)", QString());
    for (const std::string& name : savedProfileNames(directory().toStdString()))
        combo_->addItem(QString::fromStdString(name), QString::fromStdString(name));
    combo_->setCurrentIndex(std::max(0, combo_->findData(chosen)));
}

bool ProfilePicker::choose(const QString& name) {
    std::optional<StationProfile> chosen;
    bool ok = true;
    if (!name.isEmpty()) {
        try {
            chosen = loadProfile(name.toStdString(), directory().toStdString());
        } catch (const std::exception& e) {
            emit problem(QString("profile \"%1\" not used: %2").arg(name, e.what()));
            ok = false;
        }
    }
    profile_ = chosen;
    {
        const QSignalBlocker block(combo_);
        combo_->setCurrentIndex(std::max(0, combo_->findData(chosen ? name : QString())));
    }
    QSettings().setValue("station/profile", chosen ? name : QString());
    emit profileChosen(profile_);
    return ok;
}

void ProfilePicker::onIndexChanged(int index) { choose(combo_->itemData(index).toString()); }

void ProfilePicker::saveProfileDialog() {
    StationProfile start = profile_ ? *profile_ : baseline_ ? baseline_() : StationProfile{};
    ProfileDialog dialog(start, directory(), this);
    if (dialog.exec() != QDialog::Accepted) return;
    reload();
    choose(QString::fromStdString(dialog.profile().name));
    emit saved(dialog.savedPath());
}

}  // namespace ringalign::ui
