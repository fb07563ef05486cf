#pragma once
// Never throw an aligned state away: before a disconnect or closing the window
// with heaters on, ask whether to keep them as they are or set them to 0 V,
// and remember the answer if asked to (QSettings "station/heatersOnDisconnect").
#include <QString>
#include <vector>

class QWidget;

namespace ringalign::ui {

enum class HeaterChoice { Keep, Zero, Cancel };

// voltagesV: the heaters now. All at 0 V: Zero without asking. A remembered
// answer is given without asking. `what` names the action ("Disconnect", "Close").
HeaterChoice askAboutHeaters(QWidget* parent, const std::vector<double>& voltagesV, const QString& what);
// Forgets a remembered answer (the next disconnect asks again).
void forgetHeaterAnswer();

}  // namespace ringalign::ui
