#pragma once
// A push button with an object name: the name tests and the menus find it by.
#include <QPushButton>

namespace ringalign::ui {

inline QPushButton* namedButton(const QString& text, const QString& name, QWidget* parent) {
    auto* button = new QPushButton(text, parent);
    button->setObjectName(name);
    return button;
}

}  // namespace ringalign::ui
