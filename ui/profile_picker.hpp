#pragma once
// The station panel's profile row: a combo box of the saved station profiles
// (the profiles directory, shared with `--profile NAME`) and Save profile….
// The choice is kept between launches; a profile that cannot be read is said
// once (problem()) and the choice goes back to none.
#include <QWidget>
#include <functional>
#include <optional>

#include "station_profile.hpp"

class QComboBox;
class QPushButton;

namespace ringalign::ui {

class ProfilePicker : public QWidget {
    Q_OBJECT
public:
    explicit ProfilePicker(QWidget* parent = nullptr);

    // The profile chosen (read from its file when chosen); none: the built-in settings.
    const std::optional<StationProfile>& profile() const { return profile_; }
    // Chooses a saved profile by name ("" none); false (and problem()) if it cannot be read.
    bool choose(const QString& name);
    // Chooses the profile chosen at the last launch.
    void restoreChoice();
    // Lists the saved profiles again, keeping the choice if it is still there.
    void reload();
    // What Save profile… starts from when no profile is chosen (the window's heater limit, watchdog).
    void setBaseline(std::function<StationProfile()> baseline) { baseline_ = std::move(baseline); }
    QString directory() const;
    // Opens Save profile… (modal); the saved profile becomes the choice.
    void saveProfileDialog();

signals:
    void profileChosen(const std::optional<ringalign::StationProfile>& profile);
    void problem(const QString& what);
    void saved(const QString& path);

private:
    void onIndexChanged(int index);

    QComboBox* combo_;
    QPushButton* saveButton_;
    std::optional<StationProfile> profile_;
    std::function<StationProfile()> baseline_;
};

}  // namespace ringalign::ui
