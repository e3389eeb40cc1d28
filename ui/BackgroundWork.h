// The inspector's computations (pipeline, physics trials) run at a lower CPU priority than the
// GUI thread. On a machine with few cores the worker and its TBB threads otherwise take the
// cores from the GUI thread and from the OpenGL rasterizer (Mesa's llvmpipe draws with CPU
// threads of its own): the window froze for seconds while a preset recomputed five objects.
// With the workers at nice 10 the scheduler gives the GUI side about ten times their share when
// both want the CPU; alone, the workers still get every core.
#pragma once

namespace gf::ui {

/// Lower the calling thread's priority, and that of every TBB worker thread that joins the work
/// it starts (its task arena), for as long as the thread lives. Call at the start of a worker.
void runAsBackground();

} // namespace gf::ui
