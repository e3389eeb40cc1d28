#include "ui/WheelGuard.h"

#include <QCoreApplication>
#include <QEvent>
#include <QObject>
#include <QWidget>

namespace gf::ui {

namespace {

class WheelGuardFilter : public QObject {
public:
    using QObject::QObject;
    bool eventFilter(QObject* o, QEvent* e) override {
        if (e->type() != QEvent::Wheel)
            return false;
        auto* w = qobject_cast<QWidget*>(o);
        if (!w || w->hasFocus())
            return false;
        // Ignored and consumed: QApplication hands an ignored wheel event on to the parent
        // widgets (here the scroll area), while the field never sees it.
        e->ignore();
        return true;
    }
};

} // namespace

void guardWheel(QWidget* field) {
    static WheelGuardFilter* filter = new WheelGuardFilter(QCoreApplication::instance());
    if (field->focusPolicy() == Qt::WheelFocus)
        field->setFocusPolicy(Qt::StrongFocus);
    field->installEventFilter(filter);
}

} // namespace gf::ui
