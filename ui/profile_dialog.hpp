#pragma once
// Save profile…: every setting of a station profile in one form, prefilled
// from the profile in use (or the defaults); OK saves it under its name in
// the profiles directory. A bad value or a failed write is said in the dialog,
// which stays open with what was typed.
#include <QDialog>

#include "station_profile.hpp"

class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QSpinBox;

namespace ringalign::ui {

class ProfileDialog : public QDialog {
    Q_OBJECT
public:
    ProfileDialog(const StationProfile& start, const QString& directory, QWidget* parent = nullptr);

    StationProfile profile() const;  // as the fields say now
    QString savedPath() const { return savedPath_; }

    void accept() override;  // saves, asking before it replaces another profile of that name

private:
    QString directory_;
    QString savedPath_;
    QLineEdit* nameEdit_;
    QDoubleSpinBox *laserPower_, *tap_, *couplerLoss_, *responsivity_, *dropGain_, *thruGain_, *adcFullScale_;
    QSpinBox *adcBits_, *samples_;
    QDoubleSpinBox *halfWidth_, *speed_, *heaterLimit_;
    QSpinBox *points_, *watchdog_;
    QLabel* problem_;
};

}  // namespace ringalign::ui
