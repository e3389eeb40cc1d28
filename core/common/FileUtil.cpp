#include "core/common/FileUtil.h"
#include "core/common/Error.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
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
    std::ifstream in(file, std::ios::binary);
    if (!in)
        throw IoError(file.string() + ": cannot be opened for reading");
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

} // namespace gf
