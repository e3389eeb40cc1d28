// Progress reporting and cancellation for long-running stages. A stage calls progress() now and
// then and checkCancel() at safe points; the GUI and the batch exporter provide the callbacks.
#pragma once

#include "core/common/Error.h"

#include <atomic>
#include <functional>

namespace gf {

struct TaskContext {
    /// Called with a fraction in [0, 1] of the current stage. May be called from worker threads.
    std::function<void(double)> onProgress;
    /// Set to true by another thread to request cancellation.
    const std::atomic<bool>* cancelFlag = nullptr;

    void progress(double fraction) const {
        if (onProgress)
            onProgress(fraction);
    }
    bool cancelled() const { return cancelFlag && cancelFlag->load(std::memory_order_relaxed); }
    void checkCancel() const {
        if (cancelled())
            throw Cancelled();
    }
};

/// A context that reports nothing and is never cancelled.
inline const TaskContext& noTask() {
    static const TaskContext ctx;
    return ctx;
}

} // namespace gf
