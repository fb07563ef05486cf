#pragma once
// The demo wafer: an 8" wafer with the paper's four measured dies (Fig. 10).
// Click a die to pick it.
#include <QString>
#include <QWidget>

namespace ringalign::ui {

class WaferMap : public QWidget {
    Q_OBJECT
public:
    explicit WaferMap(QWidget* parent = nullptr);
    QString selectedDie() const { return selected_; }  // "A".."D", or "" for a random chip
    void selectDie(const QString& die);                 // no signal
    QSize sizeHint() const override { return {220, 200}; }
    QSize minimumSizeHint() const override { return {150, 140}; }
    // Centre of a die in widget coordinates (tests click there).
    QPoint dieCenter(const QString& die) const;

signals:
    void dieClicked(const QString& die);

protected:
    void paintEvent(QPaintEvent* event) override;
    void mousePressEvent(QMouseEvent* event) override;
    // Arrows choose a die, Enter or Space picks it (as a click does).
    void keyPressEvent(QKeyEvent* event) override;

private:
    QRectF waferRect() const;
    QRectF dieRect(int column, int row) const;
    QString dieAt(const QPointF& point) const;
    QString selected_ = "A";
};

}  // namespace ringalign::ui
