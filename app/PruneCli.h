// `graspforge prune DATASET --where RULE [--object ID ...] [--dry-run]`: the review's "prune
// where" from scripts, through the same core code as the inspector (core/dataset/Review.h).
#pragma once

#include "app/HeadlessCli.h"

#include <string>
#include <vector>

namespace gf::cli {

/// `args` starts with "prune". Throws gf::ConfigError for bad usage (exit code 2).
Arguments parsePruneArguments(const std::vector<std::string>& args);
/// Prints, per object, what the rule pruned (or would prune with --dry-run), then saves.
/// Exit codes: 0 done, 1 the dataset cannot be read or written, 2 bad usage, a rule that does
/// not parse, an unknown object, or the dataset is in use by an export.
int runPrune(const Arguments& args);

} // namespace gf::cli
