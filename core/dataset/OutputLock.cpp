#include "core/dataset/OutputLock.h"

#include <cerrno>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <string>
#include <sys/file.h>
#include <unistd.h>

namespace gf {

namespace fs = std::filesystem;

namespace {

std::string hostName() {
    char buf[256] = {};
    if (::gethostname(buf, sizeof buf - 1) != 0)
        return "?";
    return buf;
}

/// "pid host" from the lock file.
void readHolder(int fd, int& pid, std::string& host) {
    char buf[512] = {};
    const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
    pid = 0;
    host.clear();
    if (n <= 0)
        return;
    const std::string s(buf, std::size_t(n));
    const auto sp = s.find(' ');
    try {
        pid = std::stoi(s.substr(0, sp));
    } catch (const std::exception&) {
        pid = 0;
    }
    if (sp != std::string::npos) {
        host = s.substr(sp + 1);
        while (!host.empty() && (host.back() == '\n' || host.back() == '\r'))
            host.pop_back();
    }
}

bool processAlive(int pid) {
    return pid > 0 && (::kill(pid, 0) == 0 || errno == EPERM);
}

} // namespace

OutputLock::OutputLock(const fs::path& outputDir) {
    std::error_code ec;
    fs::create_directories(outputDir / ".graspforge", ec);
    path_ = outputDir / ".graspforge" / "lock";
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0)
        throw IoError(path_.string() + ": cannot create the lock file (" + std::strerror(errno) +
                      ")");
    int pid = 0;
    std::string host;
    readHolder(fd_, pid, host);
    const std::string here = hostName();
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
        const int err = errno;
        if (err == EWOULDBLOCK) {
            ::close(fd_);
            fd_ = -1;
            throw LockedError("output folder " + outputDir.string() +
                              " is in use by another graspforge run (PID " + std::to_string(pid) +
                              (host.empty() ? "" : " on " + host) +
                              "); wait for it to finish, stop it, or choose another --output");
        }
        // No flock on this file system: fall back to the recorded PID.
        if (processAlive(pid) && pid != ::getpid() && (host.empty() || host == here)) {
            ::close(fd_);
            fd_ = -1;
            throw LockedError("output folder " + outputDir.string() +
                              " is in use by another graspforge run (PID " + std::to_string(pid) +
                              " on " + here +
                              "; file locks unsupported here: " + std::strerror(err) + ")");
        }
    }
    if (pid > 0 && pid != ::getpid())
        previousPid_ = pid;
    const std::string me = std::to_string(::getpid()) + " " + here + "\n";
    if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) != ssize_t(me.size())) {
        // The lock itself holds; only the holder's name could not be recorded (disk full).
    }
}

OutputLock::~OutputLock() {
    if (fd_ >= 0) {
        // Leave the file: unlinking it would race with a run that has just opened it. An
        // empty file names no holder.
        if (::ftruncate(fd_, 0) != 0) {
        }
        ::flock(fd_, LOCK_UN);
        ::close(fd_);
    }
}

} // namespace gf
