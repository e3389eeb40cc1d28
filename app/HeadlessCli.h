// The command line of graspforge (docs/DESIGN.md 4.1): parsing, --print-default-config, and the
// headless batch export with progress on stderr. No Qt, no display, no GL.
#pragma once

#include <string>
#include <vector>

namespace gf::cli {

struct Arguments {
    bool headless = false;
    bool printDefaultConfig = false;
    bool printSchema = false;
    bool printConfigTable = false;
    bool printMan = false;
    std::string printCompletion; ///< shell name; empty: not asked
    bool help = false;
    bool version = false;
    std::string config;
    std::vector<std::string> inputs;
    std::string output;
    int jobs = 0;
    bool resume = false;
    bool quiet = false;
    bool haveSeed = false;
    long long seed = 0;
    std::vector<std::string> positional; ///< GUI: files or folders to open
};

/// Throws gf::ConfigError for bad usage (exit code 2).
Arguments parseArguments(const std::vector<std::string>& args);
std::string usage();
/// Every flag the parser accepts, in the order --help documents them (man page and completion).
const std::vector<std::string>& optionNames();

/// Exit codes: 0 all done, 1 some objects failed, 2 bad usage or config, 130 interrupted.
int runHeadless(const Arguments& args);
/// Handles --help, --version, --print-*; returns -1 when none applies.
int runInfoCommands(const Arguments& args);

} // namespace gf::cli
