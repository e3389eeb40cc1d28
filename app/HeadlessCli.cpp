#include "app/HeadlessCli.h"
#include "app/Report.h"

#include "app/Docs.h"
#include "app/PruneCli.h"
#include "app/ShardCommands.h"

#include "core/common/Error.h"
#include "core/dataset/Merge.h"
#include "core/dataset/OutputLock.h"
#include "core/dataset/Publish.h"
#include "core/dataset/SingleJson.h"
#include "core/options/Options.h"
#include "core/options/Presets.h"
#include "core/pipeline/BatchExporter.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <sstream>
#include <time.h>
#include <unistd.h>

namespace gf::cli {
namespace {

std::atomic<bool> gCancel{false};

extern "C" void onSignal(int) {
    if (gCancel.exchange(true))
        _exit(130); // second Ctrl-C: stop now (records already written stay valid)
}

std::string closestOption(const std::string& a) {
    std::string best;
    std::size_t bestD = 1000;
    for (const Flag& f : flagTable()) {
        const std::size_t d = editDistance(a, f.name);
        if (d < bestD) {
            bestD = d;
            best = f.name;
        }
    }
    return best;
}

const Flag* findFlag(const std::string& arg) {
    for (const Flag& f : flagTable())
        if (arg == f.name || (*f.alias && arg == f.alias))
            return &f;
    return nullptr;
}

long long parseInteger(const std::string& opt, const std::string& v, long long lo, long long hi) {
    std::size_t pos = 0;
    long long x = 0;
    try {
        x = std::stoll(v, &pos);
    } catch (const std::exception&) {
        pos = 0;
    }
    if (pos != v.size() || v.empty())
        throw ConfigError(opt + " expects an integer, got \"" + v + "\"");
    if (x < lo || x > hi)
        throw ConfigError(opt + " " + v + " is out of range [" + std::to_string(lo) + ", " +
                          std::to_string(hi) + "]");
    return x;
}

std::string fmtSeconds(double s) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.2f s", s);
    return buf;
}

/// "1h02m", "3m05s", "12s": the remaining time of a run.
std::string fmtDuration(double s) {
    char buf[32];
    const long long t = (long long)(s + 0.5);
    if (t >= 3600)
        std::snprintf(buf, sizeof buf, "%lldh%02lldm", t / 3600, (t / 60) % 60);
    else if (t >= 60)
        std::snprintf(buf, sizeof buf, "%lldm%02llds", t / 60, t % 60);
    else
        std::snprintf(buf, sizeof buf, "%llds", t);
    return buf;
}

} // namespace

const std::vector<Flag>& flagTable() {
    static const std::vector<Flag> flags = {
        {FlagId::Headless, "--headless", "", "",
         "Run the batch exporter instead of opening the desktop inspector; needs no display"},
        {FlagId::Config, "--config", "", "FILE",
         "Read the job configuration from FILE (JSON with comments; see CONFIGURATION)"},
        {FlagId::Preset, "--preset", "", "NAME",
         "Apply the preset NAME over the configuration (see --list-presets)"},
        {FlagId::Set, "--set", "", "KEY=VALUE",
         "Set one config key after --config and --preset; repeatable; VALUE is JSON or, for "
         "choices and lists, plain text"},
        {FlagId::Input, "--input", "", "PATH",
         "Mesh files, folders (searched recursively) and list files (.txt/.lst, one path per "
         "line); several may follow; default: the three demo shapes",
         true},
        {FlagId::Output, "--output", "", "DIR",
         "Write the dataset into DIR (default ./graspforge-out)"},
        {FlagId::Jobs, "--jobs", "", "N",
         "Objects processed in parallel (default: all cores); the output is the same"},
        {FlagId::Resume, "--resume", "", "",
         "Reuse every object already finished in the output with the same config and mesh"},
        {FlagId::Shard, "--shard", "", "K/N",
         "Export only shard K of N: the objects whose index in the sorted input list is K mod N "
         "(docs/CLUSTER.md; combine the shards with graspforge merge)"},
        {FlagId::OverwriteReview, "--overwrite-review", "", "",
         "Replace labels in the output that hold a review (pruned or reviewed candidates); "
         "without it such an export is refused"},
        {FlagId::Seed, "--seed", "", "S", "Use S as sampling.seed"},
        {FlagId::Quiet, "--quiet", "", "", "Print only warnings, errors and failures"},
        {FlagId::Report, "--report", "", "",
         "After the export, write OUT/report.html with pictures (as graspforge report OUT)"},
        {FlagId::ListPresets, "--list-presets", "", "",
         "Print the presets (name and title), and exit"},
        {FlagId::PrintDefaultConfig, "--print-default-config", "", "",
         "Print the full default configuration as commented JSON, and exit"},
        {FlagId::PrintSchema, "--print-schema", "", "",
         "Print the JSON schema of the configuration, and exit"},
        {FlagId::PrintConfigTable, "--print-config-table", "", "",
         "Print the configuration keys as a Markdown table, and exit"},
        {FlagId::PrintMan, "--print-man", "", "",
         "Print the manual page (man(7) source), and exit"},
        {FlagId::PrintCompletion, "--print-completion", "", "SHELL",
         "Print the completion script for SHELL (bash), and exit"},
        {FlagId::Help, "--help", "-h", "", "Print the usage, and exit"},
        {FlagId::Version, "--version", "", "", "Print the version, and exit"},
    };
    return flags;
}

const std::vector<std::string>& optionNames() {
    static const std::vector<std::string> names = [] {
        std::vector<std::string> n;
        for (const Flag& f : flagTable())
            n.push_back(f.name);
        return n;
    }();
    return names;
}

std::string usage() {
    std::string out = "Usage:\n"
                      "  graspforge [FILE|FOLDER ...]       open the desktop inspector\n"
                      "  graspforge --headless [OPTION ...]  export a dataset\n"
                      "  graspforge export-json DATASET DEST  DATASET as one JSON file,\n"
                      "                                      DEST/dataset.json\n"
                      "  graspforge merge OUT SHARD ...      combine the shards of a --shard run\n"
                      "  graspforge status PATH ...          what is done, failed or missing\n"
                      "  graspforge report DATASET           DATASET/report.html with pictures\n"
                      "  graspforge prune DATASET ...        prune the candidates a rule matches\n"
                      "\n"
                      "Options:\n";
    // Each flag with its placeholder, its help wrapped at 80 columns beside it.
    constexpr std::size_t kHelpColumn = 28, kWidth = 80;
    for (const Flag& f : flagTable()) {
        std::string line = "  " + (*f.alias ? std::string(f.alias) + ", " : std::string()) +
                           f.name + (*f.value ? std::string(" ") + f.value : std::string()) +
                           (f.repeats ? " ..." : "");
        std::istringstream words(f.help);
        std::string w;
        bool first = true;
        while (words >> w) {
            const std::size_t col = std::max(line.size() + 1, kHelpColumn);
            if (!first && col + w.size() > kWidth) {
                out += line + "\n";
                line.clear();
            }
            line += std::string(std::max(line.size() + 1, kHelpColumn) - line.size(), ' ') + w;
            first = false;
        }
        out += line + "\n";
    }
    out += "\n"
           "Without --input, the headless export runs on the three demo shapes (sphere,\n"
           "cube, cylinder). Meshes: OBJ STL PLY OFF glTF GLB DAE FBX 3DS. The config is\n"
           "built from the defaults, then --config, then --preset, then each --set in\n"
           "order. Presets are looked up in $GRASPFORGE_PRESET_DIR,\n"
           "<prefix>/share/graspforge/presets and the source tree's resources/presets.\n"
           "Exit codes: 0 all done, 1 some objects failed or the output could not be\n"
           "written, 2 bad usage or config (or the output folder is in use), 130\n"
           "interrupted.\n";
    return out;
}

namespace {

/// `graspforge report DATASET [--help]`
Arguments parseReportCommand(const std::vector<std::string>& args) {
    Arguments a;
    a.command = args.front();
    for (std::size_t i = 1; i < args.size(); ++i) {
        if (args[i] == "--help" || args[i] == "-h")
            a.help = true;
        else if (args[i].rfind("-", 0) == 0 && args[i].size() > 1)
            throw ConfigError("report: unknown option " + args[i]);
        else
            a.positional.push_back(args[i]);
    }
    if (!a.help && a.positional.size() != 1)
        throw ConfigError("report expects one dataset folder (graspforge report DATASET)");
    return a;
}

/// Why each zero-candidate object has none, under the summary's warning.
void printZeroCandidateReasons(const std::filesystem::path& dataset) {
    try {
        for (const auto& line : zeroCandidateReasons(dataset))
            std::cerr << "    " << line << "\n";
    } catch (const std::exception& e) {
        std::cerr << "    (cannot read their funnels: " << e.what() << ")\n";
    }
}

int writeReportAndSay(const std::filesystem::path& dataset) {
    try {
        const ReportStats st = writeReport(dataset);
        std::cerr << "graspforge: report of " << st.objects << " objects (" << st.zeroCandidates
                  << " with zero candidates, " << st.failures << " failed), " << st.files.size() - 1
                  << " pictures -> " << st.files.front().string() << "\n";
        return 0;
    } catch (const std::exception& e) {
        std::cerr << "graspforge: report: " << e.what() << "\n";
        return 1;
    }
}

} // namespace

int runReportCommand(const Arguments& a) {
    if (a.help) {
        std::cout << "Usage: graspforge report DATASET\n"
                     "Writes DATASET/report.html and its pictures under DATASET/report/: the "
                     "selection funnel,\nmetric histograms, contact sheets of the depth views "
                     "with the visible grasps, the objects\nwith zero candidates and why, and "
                     "the failures. Needs no display.\n";
        return 0;
    }
    return writeReportAndSay(a.positional[0]);
}

Arguments parseArguments(const std::vector<std::string>& args) {
    if (!args.empty() && args.front() == "report")
        return parseReportCommand(args);
    if (!args.empty() && args.front() == "prune")
        return parsePruneArguments(args);
    Arguments a;
    if (!args.empty() && (args.front() == "merge" || args.front() == "status")) {
        a.command = args.front();
        const bool merge = a.command == "merge";
        for (std::size_t i = 1; i < args.size(); ++i) {
            const std::string& x = args[i];
            if (x == "--help" || x == "-h")
                a.help = true;
            else if (merge && x == "--dry-run")
                a.dryRun = true;
            else if (merge && (x == "--single-json" || x.rfind("--single-json=", 0) == 0)) {
                if (x.size() > 13)
                    a.singleJson = x.substr(14);
                else if (i + 1 < args.size())
                    a.singleJson = args[++i];
                if (a.singleJson.empty())
                    throw ConfigError("merge: --single-json expects a folder");
            } else if (x.rfind("-", 0) == 0 && x.size() > 1)
                throw ConfigError(a.command + ": unknown option " + x);
            else
                a.positional.push_back(x);
        }
        if (!a.help && merge && a.positional.size() < 2)
            throw ConfigError("merge expects the output folder and at least one shard folder "
                              "(graspforge merge OUT SHARD...)");
        if (!a.help && !merge && a.positional.empty())
            throw ConfigError("status expects at least one dataset, shard or cluster output "
                              "folder (graspforge status PATH...)");
        return a;
    }
    if (!args.empty() && args.front() == "export-json") {
        a.command = args.front();
        for (std::size_t i = 1; i < args.size(); ++i) {
            if (args[i] == "--help" || args[i] == "-h")
                a.help = true;
            else if (args[i].rfind("-", 0) == 0 && args[i].size() > 1)
                throw ConfigError("export-json: unknown option " + args[i]);
            else
                a.positional.push_back(args[i]);
        }
        if (!a.help && a.positional.size() != 2)
            throw ConfigError("export-json expects a dataset folder and a destination folder "
                              "(graspforge export-json DATASET DEST)");
        return a;
    }
    auto value = [&](std::size_t& i, const std::string& opt) -> std::string {
        if (i + 1 >= args.size() || (args[i + 1].rfind("--", 0) == 0 && args[i + 1].size() > 2))
            throw ConfigError(opt + " expects a value");
        return args[++i];
    };
    for (std::size_t i = 0; i < args.size(); ++i) {
        std::string arg = args[i];
        std::string inlineValue;
        bool hasInline = false;
        if (arg.rfind("--", 0) == 0) {
            const auto eq = arg.find('=');
            if (eq != std::string::npos) {
                inlineValue = arg.substr(eq + 1);
                arg = arg.substr(0, eq);
                hasInline = true;
            }
        }
        auto val = [&](const std::string& opt) { return hasInline ? inlineValue : value(i, opt); };
        const Flag* flag = findFlag(arg);
        if (!flag) {
            if (arg.rfind("-", 0) == 0 && arg.size() > 1)
                throw ConfigError("unknown option " + arg + "; did you mean " + closestOption(arg) +
                                  "?");
            a.positional.push_back(arg);
            continue;
        }
        if (hasInline && !*flag->value)
            throw ConfigError(arg + " takes no value");
        switch (flag->id) {
        case FlagId::Headless:
            a.headless = true;
            break;
        case FlagId::Config:
            a.config = val(arg);
            break;
        case FlagId::Preset:
            a.preset = val(arg);
            break;
        case FlagId::Set:
            a.sets.push_back(val(arg));
            break;
        case FlagId::Input:
            if (hasInline)
                a.inputs.push_back(inlineValue);
            else {
                const std::size_t before = a.inputs.size();
                while (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0)
                    a.inputs.push_back(args[++i]);
                if (a.inputs.size() == before)
                    throw ConfigError("--input expects at least one file or folder");
            }
            break;
        case FlagId::Output:
            a.output = val(arg);
            break;
        case FlagId::Jobs:
            a.jobs = int(parseInteger(arg, val(arg), 1, 4096));
            break;
        case FlagId::Resume:
            a.resume = true;
            break;
        case FlagId::Shard: {
            const std::string v = val(arg);
            const auto slash = v.find('/');
            if (slash == std::string::npos)
                throw ConfigError("--shard expects K/N (shard K of N, 0 <= K < N), got \"" + v +
                                  "\"");
            a.shardCount =
                int(parseInteger("--shard " + v + ": N", v.substr(slash + 1), 1, 1000000));
            a.shardIndex = int(parseInteger("--shard " + v + ": K", v.substr(0, slash), 0, 999999));
            if (a.shardIndex >= a.shardCount)
                throw ConfigError("--shard " + v + ": K must be in 0 .. " +
                                  std::to_string(a.shardCount - 1) +
                                  " (shards are numbered from 0)");
            a.haveShard = true;
            break;
        }
        case FlagId::OverwriteReview:
            a.overwriteReview = true;
            break;
        case FlagId::Seed:
            a.seed = parseInteger(arg, val(arg), 0, 9007199254740991LL);
            a.haveSeed = true;
            break;
        case FlagId::Quiet:
            a.quiet = true;
            break;
        case FlagId::Report:
            a.report = true;
            break;
        case FlagId::ListPresets:
            a.listPresets = true;
            break;
        case FlagId::PrintDefaultConfig:
            a.printDefaultConfig = true;
            break;
        case FlagId::PrintSchema:
            a.printSchema = true;
            break;
        case FlagId::PrintConfigTable:
            a.printConfigTable = true;
            break;
        case FlagId::PrintMan:
            a.printMan = true;
            break;
        case FlagId::PrintCompletion:
            a.printCompletion = val(arg);
            if (a.printCompletion != "bash")
                throw ConfigError("--print-completion supports bash, got \"" + a.printCompletion +
                                  "\"");
            break;
        case FlagId::Version:
            a.version = true;
            break;
        case FlagId::Help:
            a.help = true;
            break;
        }
    }
    if (a.headless && !a.positional.empty())
        throw ConfigError("unexpected argument \"" + a.positional.front() +
                          "\" (pass meshes with --input)");
    return a;
}

std::vector<std::string> presetFolders() {
    std::vector<std::string> dirs;
    if (const char* env = std::getenv("GRASPFORGE_PRESET_DIR"); env && *env) {
        std::string cur;
        for (const char* p = env;; ++p) {
            if (*p == ':' || *p == '\0') {
                if (!cur.empty())
                    dirs.push_back(cur);
                cur.clear();
                if (!*p)
                    break;
            } else {
                cur += *p;
            }
        }
    }
    std::error_code ec;
    const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec)
        dirs.push_back(
            (exe.parent_path().parent_path() / "share" / "graspforge" / "presets").string());
#ifdef GRASPFORGE_SOURCE_PRESET_DIR
    dirs.push_back(GRASPFORGE_SOURCE_PRESET_DIR);
#endif
    return dirs;
}

namespace {

std::vector<std::filesystem::path> presetPaths() {
    std::vector<std::filesystem::path> out;
    for (const auto& d : presetFolders())
        out.emplace_back(d);
    return out;
}

/// The arguments that rerun a shard (recorded in its manifest for `graspforge status`): the
/// binary, the config layers and inputs as absolute paths, the output, --shard and --resume;
/// not --jobs (the shard's bytes do not depend on it).
std::vector<std::string> rerunCommand(const Arguments& a, const std::filesystem::path& output) {
    namespace fs = std::filesystem;
    auto abs = [](const std::string& p) {
        std::error_code ec;
        const fs::path x = fs::absolute(p, ec);
        return ec ? p : x.lexically_normal().string();
    };
    std::error_code ec;
    const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
    std::vector<std::string> c = {ec ? std::string("graspforge") : exe.string(), "--headless"};
    if (!a.config.empty())
        c.insert(c.end(), {"--config", abs(a.config)});
    if (!a.preset.empty())
        c.insert(c.end(), {"--preset", a.preset});
    for (const auto& x : a.sets)
        c.insert(c.end(), {"--set", x});
    if (a.haveSeed)
        c.insert(c.end(), {"--seed", std::to_string(a.seed)});
    if (!a.inputs.empty()) {
        c.push_back("--input");
        for (const auto& in : a.inputs)
            c.push_back(abs(in));
    }
    c.insert(c.end(),
             {"--output", abs(output.string()), "--shard",
              std::to_string(a.shardIndex) + "/" + std::to_string(a.shardCount), "--resume"});
    return c;
}

} // namespace

int runInfoCommands(const Arguments& a) {
    if (a.help && a.command.empty()) { // a subcommand's --help is its own (runCommand)
        std::cout << usage();
        return 0;
    }
    if (a.version) {
        std::cout << "graspforge " << GRASPFORGE_VERSION << "\n";
        return 0;
    }
    if (a.printDefaultConfig) {
        std::cout << documentedConfig();
        return 0;
    }
    if (a.printSchema) {
        std::cout << configSchema().dump(2) << "\n";
        return 0;
    }
    if (a.printConfigTable) {
        std::cout << configMarkdownTable();
        return 0;
    }
    if (a.printMan) {
        std::cout << manPage();
        return 0;
    }
    if (!a.printCompletion.empty()) {
        std::cout << bashCompletion();
        return 0;
    }
    if (a.listPresets) {
        const auto presets = listPresets(presetPaths());
        if (presets.empty()) {
            std::cerr << "graspforge: no presets found in";
            for (const auto& d : presetFolders())
                std::cerr << " " << d;
            std::cerr << "\n";
            return 2;
        }
        std::size_t width = 0;
        for (const auto& p : presets)
            width = std::max(width, p.name.size());
        for (const auto& p : presets)
            std::cout << p.name << std::string(width + 2 - p.name.size(), ' ') << p.title << "\n";
        return 0;
    }
    return -1;
}

namespace {

/// Seconds since this process started (the kernel's start time, in clock ticks after boot, from
/// /proc/self/stat), so the start-up before main() (loading ~130 shared libraries) is counted
/// too; negative when unknown.
double processAgeSeconds() {
    std::ifstream in("/proc/self/stat");
    std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    const auto close = stat.rfind(')'); // the command name may hold spaces and parentheses
    if (close == std::string::npos)
        return -1;
    std::istringstream fields(stat.substr(close + 1));
    std::string f;
    // After the name: state (field 3) ... starttime (field 22).
    for (int i = 3; i <= 22 && fields >> f; ++i)
        if (i == 22) {
            timespec now{};
            const long hz = ::sysconf(_SC_CLK_TCK);
            if (hz <= 0 || ::clock_gettime(CLOCK_BOOTTIME, &now) != 0)
                return -1;
            const double started = std::strtod(f.c_str(), nullptr) / double(hz);
            return std::max(0.0, double(now.tv_sec) + 1e-9 * double(now.tv_nsec) - started);
        }
    return -1;
}

} // namespace

int runHeadless(const Arguments& a) {
    Config cfg;
    std::vector<ObjectSource> objects;
    try {
        // Layers in order: defaults, --config, --preset, each --set; every problem of every
        // layer is reported at once.
        ConfigLoader loader;
        if (!a.config.empty())
            loader.addFile(a.config);
        if (!a.preset.empty())
            loader.addFile(findPreset(a.preset, presetPaths()).file);
        for (const auto& s : a.sets)
            loader.addAssignment(s, "--set " + (s.size() > 100 ? s.substr(0, 100) + "..." : s));
        cfg = loader.finish();
        if (a.haveSeed)
            cfg.sampling.seed = a.seed;
        objects = a.inputs.empty() ? demoObjects() : collectInputs(a.inputs);
    } catch (const Error& e) {
        std::cerr << "graspforge: " << e.what() << "\n";
        return 2;
    }
    if (objects.empty()) {
        std::cerr << "graspforge: no mesh files found in the given --input (looked for";
        for (const auto& e : meshExtensions())
            std::cerr << " " << e;
        std::cerr << ")\n";
        return 2;
    }
    ExportOptions opts;
    opts.output = a.output.empty() ? "graspforge-out" : a.output;
    ShardRecord shard;
    if (a.haveShard) {
        try {
            objects = selectShard(objects, a.shardIndex, a.shardCount, shard);
        } catch (const Error& e) {
            std::cerr << "graspforge: " << e.what() << "\n";
            return 2;
        }
        shard.command = rerunCommand(a, opts.output);
        opts.shard = &shard;
        if (objects.empty() && !a.quiet)
            std::cerr << "graspforge: shard " << a.shardIndex << "/" << a.shardCount
                      << " holds no object (" << shard.inputs
                      << " inputs); writing an empty shard\n";
    }
    opts.jobs = a.jobs;
    opts.resume = a.resume;
    opts.overwriteReview = a.overwriteReview;
    opts.cancel = &gCancel;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    // A write past RLIMIT_FSIZE then fails with EFBIG (reported as a write failure) instead of
    // killing the process.
    std::signal(SIGXFSZ, SIG_IGN);
    const bool tty = ::isatty(2);
    std::mutex mu;
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    };
    // ETA from the objects computed in this run (resumed ones cost nothing): the time so far
    // over the work done, counting the running objects' rendered fraction.
    int computed = 0, resumed = 0, total = int(objects.size());
    std::map<int, double> running; ///< object index -> fraction of its views rendered
    std::map<int, std::string> runningStage;
    double lastLine = -1e9;
    auto eta = [&]() -> std::string {
        double partial = 0;
        for (const auto& [i, f] : running)
            partial += f;
        const double work = computed + partial;
        const int left = total - computed - resumed;
        if (work <= 0.05 || left <= 0)
            return "";
        return "ETA " + fmtDuration(elapsed() / work * (double(left) - partial));
    };
    auto bar = [&](int done) {
        const int width = 30;
        const int filled = total ? done * width / total : width;
        return "[" + std::string(std::size_t(filled), '#') +
               std::string(std::size_t(width - filled), '.') + "] " + std::to_string(done) + "/" +
               std::to_string(total);
    };
    int doneCount = 0;
    opts.onEvent = [&](const ExportEvent& ev) {
        std::lock_guard<std::mutex> lock(mu);
        if (ev.kind == ExportEvent::Started) {
            running[ev.index] = 0;
            runningStage[ev.index] = "load";
            return;
        }
        if (ev.kind == ExportEvent::Progress) {
            runningStage[ev.index] = ev.stage;
            if (ev.stage == "render" && ev.fraction >= 0)
                running[ev.index] = ev.fraction;
            if (a.quiet)
                return;
            // The stage of a long object: redrawn on a terminal, a line every 10 s otherwise.
            const double now = elapsed();
            if (now - lastLine < (tty ? 0.2 : 10.0))
                return;
            lastLine = now;
            std::string line = bar(doneCount) + "  " + ev.name + ": " + ev.stage;
            if (ev.fraction >= 0) {
                char pct[16];
                std::snprintf(pct, sizeof pct, " %.0f%%", 100.0 * ev.fraction);
                line += pct;
            }
            const std::string e = eta();
            if (!e.empty())
                line += "  " + e;
            if (tty)
                std::cerr << "\r\033[K" << line << std::flush;
            else
                std::cerr << line << " (" << fmtSeconds(now) << " elapsed)\n";
            return;
        }
        running.erase(ev.index);
        runningStage.erase(ev.index);
        doneCount = ev.done;
        if (ev.kind == ExportEvent::Skipped)
            ++resumed;
        else
            ++computed;
        for (const auto& w : ev.warnings)
            std::cerr << (tty ? "\r\033[K" : "") << "warning: " << ev.name << ": " << w << "\n";
        if (ev.kind == ExportEvent::Failed) {
            std::cerr << (tty ? "\r\033[K" : "") << "error: " << ev.name << ": " << ev.message
                      << "\n";
        } else if (!a.quiet) {
            if (ev.kind == ExportEvent::Finished && ev.candidates == 0)
                std::cerr << (tty ? "\r\033[K" : "") << "warning: " << ev.name
                          << ": no grasp candidate passed the filters (see its funnel)\n";
            const std::string e = eta();
            const std::string line = bar(ev.done) + "  " + ev.name + ": " + ev.message +
                                     (ev.kind == ExportEvent::Skipped ? " (resumed)" : "") +
                                     (e.empty() ? "" : "  " + e);
            if (tty)
                std::cerr << "\r\033[K" << line << std::flush;
            else
                std::cerr << line << " (" << fmtSeconds(elapsed()) << " elapsed)\n";
            lastLine = elapsed();
        }
    };
    ExportSummary sum;
    try {
        opts.startupSeconds = processAgeSeconds();
        sum = runExport(cfg, objects, opts);
    } catch (const LockedError& e) {
        std::cerr << "graspforge: " << e.what() << "\n";
        return 2;
    } catch (const ConfigError& e) {
        std::cerr << "graspforge: " << e.what() << "\n";
        return 2;
    } catch (const IoError& e) {
        std::cerr << (tty ? "\n" : "") << "graspforge: " << e.what() << "\n"
                  << "graspforge: 0 of " << objects.size()
                  << " objects exported; nothing was written\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << (tty ? "\n" : "") << "graspforge: " << e.what() << "\n";
        return 1;
    }
    if (tty && !a.quiet)
        std::cerr << "\r\033[K";
    if (sum.lockTakenFrom && !a.quiet)
        std::cerr << "graspforge: took over the lock of an earlier run (PID " << sum.lockTakenFrom
                  << ") that is no longer running\n";
    if (sum.staleTemporaries && !a.quiet)
        std::cerr << "graspforge: removed " << sum.staleTemporaries
                  << " temporary files of an interrupted run\n";
    const bool trouble = sum.failed > 0 || sum.cancelled || !sum.writeError.empty();
    if (!a.quiet || trouble || !sum.noCandidates.empty()) {
        std::cerr << "graspforge: " << sum.done << " of " << sum.objects << " objects exported";
        if (sum.resumed)
            std::cerr << " (" << sum.resumed << " resumed)";
        if (sum.failed)
            std::cerr << ", " << sum.failed << " failed";
        std::cerr << "; " << sum.candidates << " candidates, " << sum.images << " images, "
                  << sum.grasps << " labeled grasps -> " << sum.dataset.string() << " in "
                  << fmtSeconds(sum.wallSeconds) << "\n";
        if (!a.quiet) {
            const StageSeconds& s = sum.seconds;
            std::cerr << "  time per stage (summed over objects): load " << fmtSeconds(s.load)
                      << ", prepare " << fmtSeconds(s.prepare) << ", sample "
                      << fmtSeconds(s.sample) << ", select " << fmtSeconds(s.select)
                      << (s.collision > 0 ? ", collision model " + fmtSeconds(s.collision) : "")
                      << ", evaluate " << fmtSeconds(s.evaluate) << ", render "
                      << fmtSeconds(s.render) << ", label " << fmtSeconds(s.label) << ", write "
                      << fmtSeconds(s.write) << "\n";
            // Where the wall time went (the stage sums overlap when several jobs run).
            std::cerr << "  wall time: start-up "
                      << (opts.startupSeconds >= 0 ? fmtSeconds(opts.startupSeconds) : "?")
                      << ", setup " << fmtSeconds(sum.setupSeconds) << ", objects "
                      << fmtSeconds(sum.objectsSeconds) << " (" << sum.jobs << " in parallel)"
                      << ", manifest and report " << fmtSeconds(sum.finishSeconds) << "\n";
        }
        for (const auto& [name, err] : sum.failures)
            std::cerr << "  failed: " << name << ": " << err << "\n";
        if (!sum.noCandidates.empty()) {
            std::cerr << "  warning: " << sum.noCandidates.size()
                      << " object(s) exported with zero grasp candidates (their funnels say which "
                         "filter removed them):";
            for (std::size_t i = 0; i < sum.noCandidates.size() && i < 20; ++i)
                std::cerr << " " << sum.noCandidates[i];
            if (sum.noCandidates.size() > 20)
                std::cerr << " ...";
            std::cerr << "\n";
            if (sum.noCandidates.size() <= 20)
                printZeroCandidateReasons(sum.dataset.parent_path());
        }
    }
    if (!sum.writeError.empty()) {
        std::cerr << "graspforge: writing the output failed: " << sum.writeError << "\n"
                  << "graspforge: the run stopped; "
                  << (sum.manifestWritten ? "dataset.json lists the " + std::to_string(sum.done) +
                                                " finished objects (complete: false)"
                                          : std::string("dataset.json could not be written"))
                  << "; partial files were removed. Free space (or make the output writable) "
                     "and run again with --resume.\n";
        return 1;
    }
    if (sum.cancelled) {
        std::cerr << "graspforge: interrupted; dataset.json lists the finished objects. Run again "
                     "with --resume to continue.\n";
        return 130;
    }
    if (a.report && writeReportAndSay(sum.dataset.parent_path()) != 0)
        return 1;
    return sum.failed > 0 ? 1 : 0;
}

int runCommand(const Arguments& a) {
    if (a.command == "merge")
        return runMerge(a);
    if (a.command == "status")
        return runStatus(a);
    if (a.command == "report")
        return runReportCommand(a);
    if (a.command == "prune")
        return runPrune(a);
    if (a.help) {
        std::cout << "Usage: graspforge export-json DATASET DEST\n"
                     "Writes DEST/dataset.json: the dataset in DATASET (its manifest and label "
                     "files) as one JSON file\nin the single-file layout, image paths relative to "
                     "DEST (docs/DATASET.md).\n";
        return 0;
    }
    try {
        const SingleJsonStats st = writeSingleJson(a.positional[0], a.positional[1]);
        std::cerr << "graspforge: " << st.objects << " objects, " << st.images << " images, "
                  << st.grasps << " grasps -> "
                  << (std::filesystem::path(a.positional[1]) / "dataset.json").string() << "\n";
        return 0;
    } catch (const Error& e) {
        std::cerr << "graspforge: export-json: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "graspforge: export-json: " << e.what() << "\n";
        return 1;
    }
}

} // namespace gf::cli
