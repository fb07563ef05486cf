#include "wafer_map.hpp"

#include <QKeyEvent>
#include <QMouseEvent>
#include <QPainter>
#include <QPainterPath>
#include <array>
#include <cmath>

namespace ringalign::ui {
namespace {

constexpr int kGrid = 9;  // dies per row and column across the wafer
struct NamedDie {
    const char* name;
    int column, row;
};
// Spread over the wafer as in the paper's wafer map: one near the centre, three towards the edge.
constexpr std::array<NamedDie, 4> kDies{{{"A", 2, 2}, {"B", 6, 3}, {"C", 4, 5}, {"D", 2, 6}}};

}  // namespace

WaferMap::WaferMap(QWidget* parent) : QWidget(parent) {
    setObjectName("waferMap");
    setToolTip("Demo wafer: click die A, B, C or D (or Tab here, arrows to choose, Enter to connect)");
    setCursor(Qt::PointingHandCursor);
    setFocusPolicy(Qt::StrongFocus);
}

void WaferMap::selectDie(const QString& die) {
    selected_ = die;
    update();
}

QRectF WaferMap::waferRect() const {
    const double side = std::min(width(), height()) - 8.0;
    return QRectF((width() - side) / 2, (height() - side) / 2, side, side);
}

QRectF WaferMap::dieRect(int column, int row) const {
    const QRectF wafer = waferRect();
    const double pitch = wafer.width() / (kGrid + 0.6);
    const double origin = wafer.left() + (wafer.width() - pitch * kGrid) / 2;
    const double top = wafer.top() + (wafer.height() - pitch * kGrid) / 2;
    return QRectF(origin + column * pitch + 1, top + row * pitch + 1, pitch - 2, pitch - 2);
}

QPoint WaferMap::dieCenter(const QString& die) const {
    for (const auto& d : kDies)
        if (die == d.name) return dieRect(d.column, d.row).center().toPoint();
    return {};
}

QString WaferMap::dieAt(const QPointF& point) const {
    for (const auto& d : kDies)
        if (dieRect(d.column, d.row).contains(point)) return d.name;
    return {};
}

void WaferMap::paintEvent(QPaintEvent*) {
    QPainter painter(this);
    painter.setRenderHint(QPainter::Antialiasing);
    const QRectF wafer = waferRect();
    // Wafer with its notch at the bottom.
    QPainterPath outline;
    outline.addEllipse(wafer);
    QPainterPath notch;
    notch.addEllipse(QPointF(wafer.center().x(), wafer.bottom()), wafer.width() * 0.025, wafer.width() * 0.025);
    painter.setPen(QPen(QColor(90, 100, 120), 1.2));
    painter.setBrush(QColor(200, 210, 225));
    painter.drawPath(outline.subtracted(notch));

    const double radius = wafer.width() / 2;
    for (int row = 0; row < kGrid; ++row)
        for (int column = 0; column < kGrid; ++column) {
            const QRectF r = dieRect(column, row);
            // Only whole dies on the wafer: all four corners inside the circle.
            bool inside = true;
            for (const QPointF& corner : {r.topLeft(), r.topRight(), r.bottomLeft(), r.bottomRight()}) {
                const QPointF d = corner - wafer.center();
                inside = inside && std::hypot(d.x(), d.y()) < radius - 2;
            }
            if (!inside) continue;
            painter.setPen(QPen(QColor(150, 160, 180), 0.8));
            painter.setBrush(QColor(228, 233, 242));
            painter.drawRect(r);
        }
    QFont font = painter.font();
    font.setBold(true);
    painter.setFont(font);
    for (const auto& d : kDies) {
        const QRectF r = dieRect(d.column, d.row).adjusted(-2, -2, 2, 2);
        const bool selected = selected_ == d.name;
        painter.setPen(QPen(selected ? QColor(10, 60, 140) : QColor(60, 70, 90), selected ? 2.2 : 1.0));
        painter.setBrush(selected ? QColor(31, 119, 180) : QColor(255, 255, 255));
        painter.drawRect(r);
        painter.setPen(selected ? Qt::white : QColor(20, 30, 50));
        painter.drawText(r, Qt::AlignCenter, d.name);
    }
    if (hasFocus()) {  // where the keyboard is: a dotted frame around the wafer
        painter.setPen(QPen(palette().color(QPalette::Highlight), 1, Qt::DotLine));
        painter.setBrush(Qt::NoBrush);
        painter.drawRect(QRectF(rect()).adjusted(1, 1, -1, -1));
    }
    if (!isEnabled()) painter.fillRect(rect(), QColor(255, 255, 255, 120));
}

void WaferMap::keyPressEvent(QKeyEvent* event) {
    int index = 0;
    for (size_t i = 0; i < kDies.size(); ++i)
        if (selected_ == kDies[i].name) index = static_cast<int>(i);
    const int count = static_cast<int>(kDies.size());
    switch (event->key()) {
    case Qt::Key_Left:
    case Qt::Key_Up:
        selectDie(kDies[(index + count - 1) % count].name);
        return;
    case Qt::Key_Right:
    case Qt::Key_Down:
        selectDie(kDies[(index + 1) % count].name);
        return;
    case Qt::Key_Return:
    case Qt::Key_Enter:
    case Qt::Key_Space:
        emit dieClicked(selected_);
        return;
    default:
        QWidget::keyPressEvent(event);
    }
}

void WaferMap::mousePressEvent(QMouseEvent* event) {
    const QString die = dieAt(event->pos());
    if (die.isEmpty()) return;
    selectDie(die);
    emit dieClicked(die);
}

}  // namespace ringalign::ui
