#include "core/common/FileUtil.h"
#include "core/common/Error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <fstream>
#include <sstream>
#include <sys/stat.h>
#include <unistd.h>

namespace gf {

void writeFileAtomic(const std::filesystem::path& file, std::string_view bytes, bool durable) {
    // The temporary name carries the process id, so two processes writing beside each other (or
    // a stale file from a killed run) never collide.
    std::filesystem::path tmp = file;
    tmp += ".tmp." + std::to_string(::getpid());
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f)
        throw IoError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                    std::fflush(f) == 0 && (!durable || ::fsync(fileno(f)) == 0);
    const int err = errno;
    if (std::fclose(f) != 0 || !ok) {
        std::remove(tmp.c_str());
        throw IoError(file.string() + ": write failed (" + std::strerror(err) + ")");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, file, ec);
    if (ec) {
        std::remove(tmp.c_str());
        throw IoError(file.string() + ": cannot replace (" + ec.message() + ")");
    }
}

std::string readFile(const std::filesystem::path& file) {
    // Sized from the file and read directly into the string: no growing buffer and no copy
    // (label files are megabytes and a review reads a hundred of them).
    const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0)
        throw IoError(file.string() + ": cannot be opened for reading (" + std::strerror(errno) +
                      ")");
    struct stat st {};
    std::string out;
    if (::fstat(fd, &st) == 0 && st.st_size > 0)
        out.resize(std::size_t(st.st_size));
    std::size_t got = 0;
    char probe[4096];
    for (;;) {
        // Once the expected size is in, a small read tells the end from a file that grew (or
        // is not a plain file).
        const bool full = got == out.size();
        const ssize_t n =
            full ? ::read(fd, probe, sizeof probe) : ::read(fd, out.data() + got, out.size() - got);
        if (n < 0 && errno == EINTR)
            continue;
        if (n < 0) {
            const int err = errno;
            ::close(fd);
            throw IoError(file.string() + ": cannot be read (" + std::strerror(err) + ")");
        }
        if (n == 0)
            break;
        if (full)
            out.append(probe, std::size_t(n));
        got += std::size_t(n);
    }
    ::close(fd);
    out.resize(got);
    return out;
}

} // namespace gf
