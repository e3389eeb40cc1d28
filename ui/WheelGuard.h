// Wheel events change a value only in a focused field. Spin boxes and combo boxes take the wheel
// even without focus; in a scrolled form (the parameter panel) that turns a scroll of the form
// into edits and recomputes. A guarded field ignores the wheel while it has no focus, so the
// event goes on to the scroll area around it, and it never takes focus from the wheel.
#pragma once

class QWidget;

namespace gf::ui {

void guardWheel(QWidget* field);

} // namespace gf::ui
