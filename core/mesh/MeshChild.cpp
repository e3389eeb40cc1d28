// The isolated loader process (docs/ARCHITECTURE.md, "Loading"). assimp is not safe on hostile
// files: deep node graphs overflow its stack, cyclic or exponential scene graphs and bad number
// tokens make it allocate without bound, truncated headers make it spin. Every file assimp reads
// is therefore parsed by a separate small executable (graspforge-mesh-loader, started with
// posix_spawn: no fork of the multi-threaded parent, nothing inherited but the three standard
// streams and the result pipe) under an address-space limit (RLIMIT_AS = mesh.load_memory) and a
// stack limit, while the parent waits with a deadline (mesh.load_timeout) and polls the
// cancellation flag. The child sends the merged triangle soup back in a compact binary message;
// any way it dies becomes the object's MeshError.
#include "core/common/Error.h"
#include "core/mesh/MeshLoaderChild.h"
#include "internal/MeshLoad.h"

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>
#include <vector>

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

extern char** environ;

namespace gf {
namespace detail {
namespace {

constexpr char kMagic[8] = {'G', 'F', 'M', 'E', 'S', 'H', '0', '1'};
constexpr char kMesh = 'M';     ///< a mesh follows
constexpr char kError = 'E';    ///< a MeshError message follows (it names the file)
constexpr char kOom = 'O';      ///< the child's allocation failed under its memory limit
constexpr char kOverflow = 'S'; ///< the child's stack overflowed (written by its signal handler)
/// The loader's stack: deep enough for any sane scene graph, small enough that runaway recursion
/// fails in milliseconds rather than after eating memory.
constexpr std::uint64_t kStackBytes = 8ull << 20;
/// How often the parent looks at the cancellation flag while the child works.
constexpr int kPollMs = 20;

void appendRaw(std::string& s, const void* p, std::size_t n) {
    s.append(static_cast<const char*>(p), n);
}

std::string fmtGiB(double bytes) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g GiB", bytes / (1024.0 * 1024.0 * 1024.0));
    return buf;
}

std::string fmtSeconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%g s", s);
    return buf;
}

std::string signalName(int sig) {
    switch (sig) {
    case SIGSEGV:
        return "SIGSEGV";
    case SIGBUS:
        return "SIGBUS";
    case SIGABRT:
        return "SIGABRT";
    case SIGFPE:
        return "SIGFPE";
    case SIGILL:
        return "SIGILL";
    case SIGKILL:
        return "SIGKILL";
    default:
        return "signal " + std::to_string(sig);
    }
}

/// The last non-empty line of what the child printed on stderr (e.g. an assertion), quoted.
std::string stderrHint(const std::string& tail) {
    std::size_t end = tail.find_last_not_of(" \r\n\t");
    if (end == std::string::npos)
        return {};
    const std::size_t start = tail.rfind('\n', end);
    std::string line = tail.substr(start == std::string::npos ? 0 : start + 1,
                                   end + 1 - (start == std::string::npos ? 0 : start + 1));
    if (line.size() > 160)
        line = line.substr(0, 157) + "...";
    return ": \"" + line + "\"";
}

class Fd {
public:
    Fd() = default;
    explicit Fd(int fd) : fd_(fd) {}
    Fd(const Fd&) = delete;
    Fd& operator=(const Fd&) = delete;
    ~Fd() { reset(); }
    int get() const { return fd_; }
    void reset() {
        if (fd_ >= 0)
            ::close(fd_);
        fd_ = -1;
    }

private:
    int fd_ = -1;
};

/// Kills and reaps the child on every exit path of the parent's wait.
class Child {
public:
    explicit Child(pid_t pid) : pid_(pid) {}
    Child(const Child&) = delete;
    Child& operator=(const Child&) = delete;
    ~Child() {
        if (pid_ > 0) {
            ::kill(pid_, SIGKILL);
            int st = 0;
            while (::waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
            }
        }
    }
    /// Waits for the exit; returns the wait status, or -1 when the child was reaped elsewhere.
    int wait() {
        int st = 0;
        pid_t r;
        while ((r = ::waitpid(pid_, &st, 0)) < 0 && errno == EINTR) {
        }
        pid_ = -1;
        return r < 0 ? -1 : st;
    }
    void kill() {
        if (pid_ > 0)
            ::kill(pid_, SIGKILL);
    }

private:
    pid_t pid_;
};

struct Message {
    char kind = 0;
    std::string text;
    bool complete = false; ///< a whole, well-formed message was received
};

/// Decodes the child's message. `mesh` receives a mesh message, whose counts are checked against
/// the bytes actually received (the child is ours, but it parsed hostile data).
Message decode(const std::string& buf, TriMesh& mesh) {
    Message m;
    if (buf.size() < sizeof kMagic + 1 || std::memcmp(buf.data(), kMagic, sizeof kMagic) != 0)
        return m;
    m.kind = buf[sizeof kMagic];
    std::size_t pos = sizeof kMagic + 1;
    if (m.kind == kMesh) {
        std::uint64_t nv = 0, nf = 0;
        if (buf.size() < pos + 16)
            return m;
        std::memcpy(&nv, buf.data() + pos, 8);
        std::memcpy(&nf, buf.data() + pos + 8, 8);
        pos += 16;
        const std::uint64_t rest = buf.size() - pos;
        if (nv > rest / 24 || nf > rest / 12 || nv * 24 + nf * 12 != rest)
            return m;
        mesh.vertices.resize(nv);
        mesh.faces.resize(nf);
        for (std::uint64_t i = 0; i < nv; ++i) {
            double xyz[3];
            std::memcpy(xyz, buf.data() + pos + i * 24, 24);
            mesh.vertices[i] = Vec3(xyz[0], xyz[1], xyz[2]);
        }
        pos += nv * 24;
        for (std::uint64_t i = 0; i < nf; ++i) {
            std::int32_t f[3];
            std::memcpy(f, buf.data() + pos + i * 12, 12);
            mesh.faces[i] = Face{f[0], f[1], f[2]};
        }
        m.complete = true;
        return m;
    }
    std::uint32_t len = 0;
    if (buf.size() < pos + 4)
        return m;
    std::memcpy(&len, buf.data() + pos, 4);
    pos += 4;
    if (buf.size() - pos != len)
        return m;
    m.text = buf.substr(pos);
    m.complete = true;
    return m;
}

// ---- the child side --------------------------------------------------------------------------

char gOverflowMsg[64];
std::size_t gOverflowLen = 0;
char gOomMsg[64];
std::size_t gOomLen = 0;
std::uintptr_t gStackTop = 0;
std::uint64_t gStackLimit = kStackBytes;

void writeAll(int fd, const char* p, std::size_t n) {
    while (n > 0) {
        const ssize_t w = ::write(fd, p, n);
        if (w < 0 && errno == EINTR)
            continue;
        if (w <= 0)
            return;
        p += w;
        n -= std::size_t(w);
    }
}

/// SIGSEGV/SIGBUS on the alternate stack: tells the parent whether the fault lies in the stack's
/// range (an overflow), then dies of the signal. Only async-signal-safe calls.
extern "C" void onFault(int sig, siginfo_t* info, void*) {
    const auto addr = reinterpret_cast<std::uintptr_t>(info->si_addr);
    const std::uint64_t slack = 1u << 20;
    if (gStackTop != 0 && addr < gStackTop + slack && addr + gStackLimit + slack > gStackTop)
        writeAll(3, gOverflowMsg, gOverflowLen);
    ::signal(sig, SIG_DFL);
    ::raise(sig);
}

/// operator new failed under RLIMIT_AS: report it rather than let assimp turn the bad_alloc into
/// a vague read error.
void onOutOfMemory() {
    writeAll(3, gOomMsg, gOomLen);
    ::_exit(4);
}

void prepareFixedMessage(char kind, const char* text, char* out, std::size_t& len) {
    const std::string m = encodeErrorMessage(kind, text);
    std::memcpy(out, m.data(), m.size());
    len = m.size();
}

} // namespace

std::string encodeMeshMessage(const TriMesh& mesh) {
    std::string s;
    s.reserve(sizeof kMagic + 17 + mesh.vertices.size() * 24 + mesh.faces.size() * 12);
    appendRaw(s, kMagic, sizeof kMagic);
    s.push_back(kMesh);
    const std::uint64_t nv = mesh.vertices.size(), nf = mesh.faces.size();
    appendRaw(s, &nv, 8);
    appendRaw(s, &nf, 8);
    for (const Vec3& v : mesh.vertices) {
        const double xyz[3] = {v.x(), v.y(), v.z()};
        appendRaw(s, xyz, 24);
    }
    for (const Face& f : mesh.faces) {
        const std::int32_t idx[3] = {f[0], f[1], f[2]};
        appendRaw(s, idx, 12);
    }
    return s;
}

std::string encodeErrorMessage(char kind, const std::string& text) {
    std::string s;
    appendRaw(s, kMagic, sizeof kMagic);
    s.push_back(kind);
    const auto len = static_cast<std::uint32_t>(text.size());
    appendRaw(s, &len, 4);
    s += text;
    return s;
}

std::filesystem::path meshLoaderExecutable() {
    if (const char* env = std::getenv("GRASPFORGE_MESH_LOADER"); env != nullptr && *env != '\0')
        return env;
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (ec)
        return "graspforge-mesh-loader";
    const std::filesystem::path dir = self.parent_path();
    // Installed: /usr/bin/graspforge -> /usr/libexec/graspforge/; the build tree mirrors it
    // (build/app, build/tests, build/bench -> build/libexec/graspforge/).
    const std::filesystem::path libexec =
        (dir / ".." / "libexec" / "graspforge" / "graspforge-mesh-loader").lexically_normal();
    if (std::filesystem::exists(libexec, ec))
        return libexec;
    return dir / "graspforge-mesh-loader";
}

TriMesh loadInChild(const std::filesystem::path& file, const LoadOptions& opts,
                    const TaskContext& task, bool nativeInChild) {
    const std::string name = file.string();
    const std::filesystem::path exe = meshLoaderExecutable();
    if (::access(exe.c_str(), X_OK) != 0)
        throw MeshError(name + ": cannot read this format: the mesh loader " + exe.string() +
                        " is missing or not executable (broken installation?)");
    int outPipe[2], errPipe[2];
    if (::pipe2(outPipe, O_CLOEXEC) != 0)
        throw MeshError(name + ": cannot start the mesh loader: " + std::strerror(errno));
    Fd outRead(outPipe[0]), outWrite(outPipe[1]);
    if (::pipe2(errPipe, O_CLOEXEC) != 0)
        throw MeshError(name + ": cannot start the mesh loader: " + std::strerror(errno));
    Fd errRead(errPipe[0]), errWrite(errPipe[1]);

    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_addopen(&fa, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_adddup2(&fa, errWrite.get(), 2);
    posix_spawn_file_actions_adddup2(&fa, outWrite.get(), 3);
    // Nothing else crosses over (our pipes are O_CLOEXEC, but descriptors opened by other code
    // without it would leak into the child otherwise).
    posix_spawn_file_actions_addclosefrom_np(&fa, 4);
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none, all;
    sigemptyset(&none);
    sigfillset(&all);
    posix_spawnattr_setsigmask(&attr, &none);
    posix_spawnattr_setsigdefault(&attr, &all);
    // Its own process group: a terminal's Ctrl-C reaches only the parent, which kills the child
    // itself (so an interrupted load is reported as cancelled, never as a crash).
    posix_spawnattr_setpgroup(&attr, 0);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF |
                                        POSIX_SPAWN_SETPGROUP);

    const auto memory = static_cast<unsigned long long>(opts.memoryBytes);
    std::vector<std::string> args = {
        exe.string(),           "--parent", std::to_string(::getpid()), "--memory",
        std::to_string(memory), "--stack",  std::to_string(kStackBytes)};
    if (nativeInChild)
        args.push_back("--native");
    args.push_back("--");
    args.push_back(name);
    std::vector<char*> argv;
    for (auto& a : args)
        argv.push_back(a.data());
    argv.push_back(nullptr);

    const auto t0 = std::chrono::steady_clock::now();
    pid_t pid = -1;
    const int rc = posix_spawn(&pid, exe.c_str(), &fa, &attr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    if (rc != 0)
        throw MeshError(name + ": cannot start the mesh loader " + exe.string() + ": " +
                        std::strerror(rc));
    Child child(pid);
    outWrite.reset();
    errWrite.reset();

    // The mesh message can be large (48 MB for 2M triangles); anything beyond what the child's
    // own memory limit allows is garbage.
    const double maxMessage = opts.memoryBytes + (1 << 20);
    std::string out, errTail;
    bool outOpen = true, errOpen = true;
    std::vector<char> chunk(1 << 16);
    while (outOpen || errOpen) {
        if (task.cancelled()) {
            child.kill();
            child.wait();
            throw Cancelled();
        }
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        if (elapsed >= opts.timeoutSeconds) {
            child.kill();
            child.wait();
            throw MeshError(name + ": the mesh loader was killed after " +
                            fmtSeconds(opts.timeoutSeconds) + " (mesh.load_timeout)");
        }
        const double left = opts.timeoutSeconds - elapsed;
        const int waitMs = left * 1000 < kPollMs ? int(left * 1000) + 1 : kPollMs;
        pollfd fds[2];
        nfds_t n = 0;
        if (outOpen)
            fds[n++] = {outRead.get(), POLLIN, 0};
        if (errOpen)
            fds[n++] = {errRead.get(), POLLIN, 0};
        const int ready = ::poll(fds, n, waitMs);
        if (ready < 0 && errno != EINTR)
            throw MeshError(name + ": waiting for the mesh loader failed: " + std::strerror(errno));
        if (ready <= 0)
            continue;
        for (nfds_t i = 0; i < n; ++i) {
            if ((fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0)
                continue;
            const bool isOut = fds[i].fd == outRead.get();
            const ssize_t r = ::read(fds[i].fd, chunk.data(), chunk.size());
            if (r < 0 && (errno == EINTR || errno == EAGAIN))
                continue;
            if (r <= 0) {
                (isOut ? outOpen : errOpen) = false;
                continue;
            }
            if (isOut) {
                out.append(chunk.data(), std::size_t(r));
                if (double(out.size()) > maxMessage) {
                    child.kill();
                    child.wait();
                    throw MeshError(name + ": the mesh loader sent more data than its " +
                                    fmtGiB(opts.memoryBytes) + " memory limit (mesh.load_memory)");
                }
            } else {
                errTail.append(chunk.data(), std::size_t(r));
                if (errTail.size() > 8192)
                    errTail.erase(0, errTail.size() - 4096);
            }
        }
    }
    const int status = child.wait();

    TriMesh mesh;
    const Message msg = decode(out, mesh);
    if (msg.complete && msg.kind == kOom)
        throw MeshError(name + ": the mesh loader ran out of its " + fmtGiB(opts.memoryBytes) +
                        " memory limit (mesh.load_memory)");
    if (status != -1 && WIFSIGNALED(status)) {
        const int sig = WTERMSIG(status);
        if (msg.complete && msg.kind == kOverflow)
            throw MeshError(name + ": the mesh loader crashed (stack overflow, " + signalName(sig) +
                            ") while parsing (nesting too deep?)");
        if (sig == SIGKILL)
            throw MeshError(name + ": the mesh loader was killed (SIGKILL) while parsing (by the "
                                   "system, out of memory?)");
        throw MeshError(name + ": the mesh loader crashed (" + signalName(sig) + ") while parsing" +
                        stderrHint(errTail));
    }
    if (msg.complete && msg.kind == kError)
        throw MeshError(msg.text);
    const int code = status == -1 ? 0 : WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    if (!msg.complete || msg.kind != kMesh || code != 0)
        throw MeshError(name + ": the mesh loader failed (exit status " + std::to_string(code) +
                        ", " + std::to_string(out.size()) + " bytes of output)" +
                        stderrHint(errTail));
    return mesh;
}

} // namespace detail

int meshLoaderChildMain(int argc, char** argv) {
    using namespace detail;
    long long parent = -1;
    unsigned long long memory = 0, stack = kStackBytes;
    bool native = false;
    const char* file = nullptr;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--parent" && i + 1 < argc)
            parent = std::atoll(argv[++i]);
        else if (a == "--memory" && i + 1 < argc)
            memory = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--stack" && i + 1 < argc)
            stack = std::strtoull(argv[++i], nullptr, 10);
        else if (a == "--native")
            native = true;
        else if (a == "--" && i + 1 < argc) {
            file = argv[++i];
            break;
        }
    }
    if (file == nullptr || parent <= 0) {
        std::fprintf(stderr, "graspforge-mesh-loader: internal helper of graspforge (reads one "
                             "mesh file and sends it to its parent on fd 3); not for direct use\n");
        return 2;
    }
    // Die with the parent (a SIGKILLed graspforge must not leave a loader spinning), and give up
    // when the parent is already gone.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != pid_t(parent))
        return 3;
    const rlimit noCore{0, 0};
    ::setrlimit(RLIMIT_CORE, &noCore);
    if (memory > 0) {
        const rlimit as{rlim_t(memory), rlim_t(memory)};
        ::setrlimit(RLIMIT_AS, &as);
    }
    const rlimit st{rlim_t(stack), rlim_t(stack)};
    ::setrlimit(RLIMIT_STACK, &st);
    gStackLimit = stack;
    gStackTop = reinterpret_cast<std::uintptr_t>(__builtin_frame_address(0));
    prepareFixedMessage(kOverflow, "stack overflow", gOverflowMsg, gOverflowLen);
    prepareFixedMessage(kOom, "out of memory", gOomMsg, gOomLen);
    static char altStack[64 * 1024];
    stack_t ss{};
    ss.ss_sp = altStack;
    ss.ss_size = sizeof altStack;
    ::sigaltstack(&ss, nullptr);
    struct sigaction sa {};
    sa.sa_sigaction = onFault;
    sa.sa_flags = SA_SIGINFO | SA_ONSTACK;
    sigemptyset(&sa.sa_mask);
    ::sigaction(SIGSEGV, &sa, nullptr);
    ::sigaction(SIGBUS, &sa, nullptr);
    std::set_new_handler(onOutOfMemory);

    std::string message;
    int code = 0;
    try {
        TriMesh mesh;
        if (native) {
            const FileBytes bytes = readMeshFile(file);
            std::string why;
            auto parsed = parseNative(file, bytes, noTask(), &why);
            mesh = parsed ? std::move(*parsed) : readWithAssimp(file);
        } else {
            mesh = readWithAssimp(file);
        }
        message = encodeMeshMessage(mesh);
    } catch (const MeshError& e) {
        message = encodeErrorMessage(kError, e.what());
    } catch (const std::bad_alloc&) {
        message = encodeErrorMessage(kOom, "out of memory");
        code = 4;
    } catch (const std::exception& e) {
        message = encodeErrorMessage(kError, std::string(file) + ": assimp failed: " + e.what());
    }
    writeAll(3, message.data(), message.size());
    return code;
}

} // namespace gf
