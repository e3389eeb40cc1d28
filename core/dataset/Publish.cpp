#include "core/dataset/Publish.h"

#include "core/common/Sha256.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <unistd.h>

namespace gf {

namespace fs = std::filesystem;

std::string temporarySuffix() {
    return ".tmp." + std::to_string(::getpid());
}

bool isTemporaryName(const std::string& name) {
    const auto p = name.rfind(".tmp.");
    if (p == std::string::npos || p + 5 >= name.size())
        return false;
    for (std::size_t i = p + 5; i < name.size(); ++i)
        if (name[i] < '0' || name[i] > '9')
            return false;
    return true;
}

void writeBytes(const fs::path& file, std::string_view bytes, bool durable) {
    std::FILE* f = std::fopen(file.c_str(), "wb");
    if (!f)
        throw WriteError(file.string() + ": cannot write (" + std::strerror(errno) + ")");
    bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    int err = ok ? 0 : errno;
    if (ok && std::fflush(f) != 0) {
        ok = false;
        err = errno;
    }
    if (ok && durable && ::fsync(fileno(f)) != 0) {
        ok = false;
        err = errno;
    }
    if (std::fclose(f) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) {
        std::remove(file.c_str());
        throw WriteError(file.string() + ": write failed (" + std::strerror(err ? err : EIO) + ")");
    }
}

void renameFile(const fs::path& from, const fs::path& to) {
    std::error_code ec;
    fs::rename(from, to, ec);
    if (ec)
        throw WriteError(to.string() + ": cannot be put in place (" + ec.message() + ")");
}

bool fileDigest(const fs::path& file, long long& size, std::string& sha256) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
        return false;
    const auto n = fs::file_size(file, ec);
    if (ec)
        return false;
    try {
        sha256 = sha256File(file);
    } catch (const std::exception&) {
        return false;
    }
    size = (long long)n;
    return true;
}

bool fileMatches(const fs::path& root, const FileRecord& rec) {
    std::error_code ec;
    const fs::path p = root / rec.path;
    if (!fs::is_regular_file(p, ec) || (long long)fs::file_size(p, ec) != rec.size || ec)
        return false;
    try {
        return sha256File(p) == rec.sha256;
    } catch (const std::exception&) {
        return false;
    }
}

ObjectPublisher::ObjectPublisher(fs::path root)
    : root_(std::move(root)), suffix_(temporarySuffix()) {}

ObjectPublisher::~ObjectPublisher() {
    discard();
}

fs::path ObjectPublisher::temporary(const std::string& rel) const {
    fs::path p = root_ / rel;
    p += suffix_;
    return p;
}

FileRecord ObjectPublisher::stage(const std::string& rel, std::string_view bytes) {
    const fs::path tmp = temporary(rel);
    std::error_code ec;
    fs::create_directories(tmp.parent_path(), ec);
    if (ec)
        throw WriteError(tmp.parent_path().string() + ": cannot create folder (" + ec.message() +
                         ")");
    pending_.push_back(tmp);
    writeBytes(tmp, bytes);
    FileRecord r{rel, (long long)bytes.size(), sha256Hex(bytes)};
    files_.push_back(r);
    return r;
}

FileRecord ObjectPublisher::stageWith(const std::string& rel,
                                      const std::function<void(const fs::path&)>& write) {
    const fs::path tmp = temporary(rel);
    std::error_code ec;
    fs::create_directories(tmp.parent_path(), ec);
    if (ec)
        throw WriteError(tmp.parent_path().string() + ": cannot create folder (" + ec.message() +
                         ")");
    pending_.push_back(tmp);
    try {
        write(tmp);
    } catch (const WriteError&) {
        throw;
    } catch (const std::exception& e) {
        throw WriteError(e.what());
    }
    FileRecord r;
    r.path = rel;
    if (!fileDigest(tmp, r.size, r.sha256))
        throw WriteError(tmp.string() + ": written file cannot be read back");
    files_.push_back(r);
    return r;
}

void ObjectPublisher::publishFiles() {
    for (const FileRecord& f : files_) {
        renameFile(temporary(f.path), root_ / f.path);
        for (auto it = pending_.begin(); it != pending_.end(); ++it)
            if (*it == temporary(f.path)) {
                pending_.erase(it);
                break;
            }
    }
}

fs::path ObjectPublisher::recordTemporary(const std::string& rel) {
    const fs::path tmp = temporary(rel);
    std::error_code ec;
    fs::create_directories(tmp.parent_path(), ec);
    if (ec)
        throw WriteError(tmp.parent_path().string() + ": cannot create folder (" + ec.message() +
                         ")");
    pending_.push_back(tmp);
    return tmp;
}

void ObjectPublisher::publishRecord(const std::string& rel) {
    const fs::path tmp = temporary(rel);
    renameFile(tmp, root_ / rel);
    for (auto it = pending_.begin(); it != pending_.end(); ++it)
        if (*it == tmp) {
            pending_.erase(it);
            break;
        }
}

void ObjectPublisher::discard() noexcept {
    for (const auto& p : pending_) {
        std::error_code ec;
        fs::remove(p, ec);
    }
    pending_.clear();
}

int removeStaleTemporaries(const fs::path& out) {
    int n = 0;
    std::error_code ec;
    for (const char* sub : {"depth", "points", "labels", "gripper", ".graspforge"}) {
        const fs::path dir = out / sub;
        if (!fs::is_directory(dir, ec))
            continue;
        for (auto it = fs::recursive_directory_iterator(dir, ec);
             !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
            std::error_code e2;
            if (it->is_regular_file(e2) && isTemporaryName(it->path().filename().string())) {
                fs::remove(it->path(), e2);
                ++n;
            }
        }
    }
    for (auto it = fs::directory_iterator(out, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
        std::error_code e2;
        if (it->is_regular_file(e2) && isTemporaryName(it->path().filename().string())) {
            fs::remove(it->path(), e2);
            ++n;
        }
    }
    return n;
}

} // namespace gf
