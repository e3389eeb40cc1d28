#include "app/HeadlessCli.h"

#include "app/Docs.h"

#include "core/common/Error.h"
#include "core/options/Options.h"
#include "core/pipeline/BatchExporter.h"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <unistd.h>

namespace gf::cli {
namespace {

std::atomic<bool> gCancel{false};

extern "C" void onSignal(int) {
    if (gCancel.exchange(true))
        _exit(130); // second Ctrl-C: stop now (records already written stay valid)
}

const std::vector<std::string> kOptions = {"--headless",
                                           "--config",
                                           "--input",
                                           "--output",
                                           "--jobs",
                                           "--resume",
                                           "--seed",
                                           "--quiet",
                                           "--print-default-config",
                                           "--print-schema",
                                           "--print-config-table",
                                           "--print-man",
                                           "--print-completion",
                                           "--help",
                                           "--version"};

std::string closestOption(const std::string& a) {
    std::string best;
    std::size_t bestD = 1000;
    for (const auto& o : kOptions) {
        const std::size_t d = editDistance(a, o);
        if (d < bestD) {
            bestD = d;
            best = o;
        }
    }
    return best;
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

} // namespace

const std::vector<std::string>& optionNames() {
    return kOptions;
}

std::string usage() {
    return "Usage:\n"
           "  graspforge [FILE|FOLDER ...]                 open the desktop inspector\n"
           "  graspforge --headless [--config job.json] [--input PATH ...] [--output DIR]\n"
           "             [--jobs N] [--resume] [--seed S] [--quiet]\n"
           "  graspforge --print-default-config           the full documented config\n"
           "  graspforge --print-schema                   JSON schema of the config\n"
           "  graspforge --print-man | --print-completion bash   manual page, shell completion\n"
           "\n"
           "Headless export: without --input, the three demo shapes (sphere, cube, cylinder).\n"
           "--input takes mesh files (OBJ STL PLY OFF glTF GLB DAE FBX 3DS), folders (searched\n"
           "recursively) and list files (.txt/.lst, one path per line). --output defaults to\n"
           "./graspforge-out. --jobs defaults to all cores. --resume keeps finished objects.\n"
           "Exit codes: 0 all done, 1 some objects failed, 2 bad usage or config, 130 "
           "interrupted.\n";
}

Arguments parseArguments(const std::vector<std::string>& args) {
    Arguments a;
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
        if (arg == "--headless")
            a.headless = true;
        else if (arg == "--config")
            a.config = val(arg);
        else if (arg == "--input") {
            if (hasInline)
                a.inputs.push_back(inlineValue);
            else {
                const std::size_t before = a.inputs.size();
                while (i + 1 < args.size() && args[i + 1].rfind("--", 0) != 0)
                    a.inputs.push_back(args[++i]);
                if (a.inputs.size() == before)
                    throw ConfigError("--input expects at least one file or folder");
            }
        } else if (arg == "--output")
            a.output = val(arg);
        else if (arg == "--jobs")
            a.jobs = int(parseInteger(arg, val(arg), 1, 4096));
        else if (arg == "--resume")
            a.resume = true;
        else if (arg == "--seed") {
            a.seed = parseInteger(arg, val(arg), 0, 9007199254740991LL);
            a.haveSeed = true;
        } else if (arg == "--quiet")
            a.quiet = true;
        else if (arg == "--print-default-config")
            a.printDefaultConfig = true;
        else if (arg == "--print-schema")
            a.printSchema = true;
        else if (arg == "--print-config-table")
            a.printConfigTable = true;
        else if (arg == "--print-man")
            a.printMan = true;
        else if (arg == "--print-completion") {
            a.printCompletion = val(arg);
            if (a.printCompletion != "bash")
                throw ConfigError("--print-completion supports bash, got \"" + a.printCompletion +
                                  "\"");
        } else if (arg == "--help" || arg == "-h")
            a.help = true;
        else if (arg == "--version")
            a.version = true;
        else if (arg.rfind("-", 0) == 0 && arg.size() > 1)
            throw ConfigError("unknown option " + arg + "; did you mean " + closestOption(arg) +
                              "?");
        else
            a.positional.push_back(arg);
    }
    if (a.headless && !a.positional.empty())
        throw ConfigError("unexpected argument \"" + a.positional.front() +
                          "\" (pass meshes with --input)");
    return a;
}

int runInfoCommands(const Arguments& a) {
    if (a.help) {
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
    return -1;
}

int runHeadless(const Arguments& a) {
    Config cfg;
    std::vector<ObjectSource> objects;
    try {
        if (!a.config.empty())
            cfg = loadConfigFile(a.config);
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
    opts.jobs = a.jobs;
    opts.resume = a.resume;
    opts.cancel = &gCancel;
    std::signal(SIGINT, onSignal);
    std::signal(SIGTERM, onSignal);
    const bool tty = ::isatty(2);
    std::mutex mu;
    const auto t0 = std::chrono::steady_clock::now();
    opts.onEvent = [&](const ExportEvent& ev) {
        if (ev.kind == ExportEvent::Started)
            return;
        std::lock_guard<std::mutex> lock(mu);
        for (const auto& w : ev.warnings)
            std::cerr << (tty ? "\r\033[K" : "") << "warning: " << w << "\n";
        if (ev.kind == ExportEvent::Failed) {
            std::cerr << (tty ? "\r\033[K" : "") << "error: " << ev.name << ": " << ev.message
                      << "\n";
        } else if (!a.quiet) {
            const double el =
                std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (tty) {
                const int width = 30;
                const int filled = ev.total ? ev.done * width / ev.total : width;
                std::cerr << "\r\033[K[" << std::string(std::size_t(filled), '#')
                          << std::string(std::size_t(width - filled), '.') << "] " << ev.done << "/"
                          << ev.total << "  " << ev.name << ": " << ev.message
                          << (ev.kind == ExportEvent::Skipped ? " (resumed)" : "") << std::flush;
            } else {
                std::cerr << "[" << ev.done << "/" << ev.total << "] " << ev.name << ": "
                          << ev.message << (ev.kind == ExportEvent::Skipped ? " (resumed)" : "")
                          << " (" << fmtSeconds(el) << " elapsed)\n";
            }
        }
    };
    ExportSummary sum;
    try {
        sum = runExport(cfg, objects, opts);
    } catch (const IoError& e) {
        std::cerr << (tty ? "\n" : "") << "graspforge: " << e.what() << "\n";
        return 2;
    } catch (const std::exception& e) {
        std::cerr << (tty ? "\n" : "") << "graspforge: " << e.what() << "\n";
        return 1;
    }
    if (tty && !a.quiet)
        std::cerr << "\n";
    if (!a.quiet || sum.failed > 0 || sum.cancelled) {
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
        }
        for (const auto& [name, err] : sum.failures)
            std::cerr << "  failed: " << name << ": " << err << "\n";
    }
    if (sum.cancelled) {
        std::cerr << "graspforge: interrupted; dataset.json lists the finished objects. Run again "
                     "with --resume to continue.\n";
        return 130;
    }
    return sum.failed > 0 ? 1 : 0;
}

} // namespace gf::cli
