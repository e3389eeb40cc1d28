// One run per output folder (docs/DATASET.md, "Safety"): OUT/.graspforge/lock holds an exclusive
// flock(2) for as long as the run lives, and the PID and host of its holder. The kernel drops the
// lock when the process dies however it dies, so a stale lock of a killed run is simply taken
// over; where flock is not supported, a lock whose PID is no longer running (on this host) is
// taken over.
#pragma once

#include "core/common/Error.h"

#include <filesystem>
#include <string>

namespace gf {

/// The output folder is in use by another run (bad usage: exit code 2).
class LockedError : public Error {
public:
    using Error::Error;
};

class OutputLock {
public:
    /// Creates OUT/.graspforge/ if needed. Throws LockedError naming the holder's PID, or
    /// IoError when the lock file cannot be created.
    explicit OutputLock(const std::filesystem::path& outputDir);
    ~OutputLock();
    OutputLock(const OutputLock&) = delete;
    OutputLock& operator=(const OutputLock&) = delete;

    /// The PID recorded by a previous run that no longer holds the lock (0 if none).
    int previousPid() const { return previousPid_; }
    const std::filesystem::path& path() const { return path_; }

private:
    std::filesystem::path path_;
    int fd_ = -1;
    int previousPid_ = 0;
};

} // namespace gf
