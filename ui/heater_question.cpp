#include "heater_question.hpp"

#include <QCheckBox>
#include <QMessageBox>
#include <QPushButton>
#include <QSettings>
#include <algorithm>

namespace ringalign::ui {

namespace {
const char* const kKey = "station/heatersOnDisconnect";
}

HeaterChoice askAboutHeaters(QWidget* parent, const std::vector<double>& voltagesV, const QString& what) {
    const bool on = std::any_of(voltagesV.begin(), voltagesV.end(), [](double v) { return v > 0; });
    if (!on) return HeaterChoice::Zero;
    const QString remembered = QSettings().value(kKey).toString();
    if (remembered == "keep") return HeaterChoice::Keep;
    if (remembered == "zero") return HeaterChoice::Zero;

    QStringList volts;
    for (double v : voltagesV) volts << QString::number(v, 'f', 3);
    QMessageBox box(QMessageBox::Question, what,
                    QString("The heaters are on (%1 V). Keep them as they are, so the filter stays aligned "
                            "(the board holds them, its watchdog off), or set them to 0 V?")
                        .arg(volts.join(", ")),
                    QMessageBox::NoButton, parent);
    box.setObjectName("heaterQuestion");
    QPushButton* keep = box.addButton("Keep heaters as they are", QMessageBox::AcceptRole);
    keep->setObjectName("keepHeatersButton");
    QPushButton* zero = box.addButton("Set heaters to 0 V", QMessageBox::DestructiveRole);
    zero->setObjectName("zeroHeatersButton");
    QPushButton* cancel = box.addButton(QMessageBox::Cancel);
    cancel->setObjectName("cancelHeatersButton");
    box.setDefaultButton(keep);
    auto* remember = new QCheckBox("Remember my answer");
    remember->setObjectName("rememberHeaterAnswer");
    box.setCheckBox(remember);
    box.exec();
    HeaterChoice choice = HeaterChoice::Cancel;
    if (box.clickedButton() == keep) choice = HeaterChoice::Keep;
    if (box.clickedButton() == zero) choice = HeaterChoice::Zero;
    if (choice != HeaterChoice::Cancel && remember->isChecked())
        QSettings().setValue(kKey, choice == HeaterChoice::Keep ? "keep" : "zero");
    return choice;
}

void forgetHeaterAnswer() { QSettings().remove(kKey); }

}  // namespace ringalign::ui
