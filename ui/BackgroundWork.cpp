#include "ui/BackgroundWork.h"

#include <tbb/task_scheduler_observer.h>

#ifdef __linux__
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>
#endif

namespace gf::ui {

namespace {

constexpr int kBackgroundNice = 10;

void lowerCurrentThread() {
#ifdef __linux__
    // On Linux the nice value is per thread (setpriority with a thread id). Raising it needs no
    // privilege; it is never lowered back.
    const auto tid = static_cast<id_t>(::syscall(SYS_gettid));
    ::setpriority(PRIO_PROCESS, tid, kBackgroundNice);
#endif
}

/// Lowers every thread that enters the task arena of the thread that created it.
class LowerArenaThreads : public tbb::task_scheduler_observer {
public:
    LowerArenaThreads() { observe(true); }
    ~LowerArenaThreads() override { observe(false); }
    void on_scheduler_entry(bool) override { lowerCurrentThread(); }
};

} // namespace

void runAsBackground() {
    lowerCurrentThread();
    thread_local LowerArenaThreads observer; // this thread's arena, while the thread lives
    (void)observer;
}

} // namespace gf::ui
