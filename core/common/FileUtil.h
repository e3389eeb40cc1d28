// Atomic file writes: write to a temporary file beside the target, flush, then rename over it. A
// reader (or a crash) sees the old file or the new one, never a truncated one.
#pragma once

#include <filesystem>
#include <string_view>

namespace gf {

/// Throws IoError naming the file on failure; the target is untouched then. The rename alone
/// protects against a killed process; `durable` also fsyncs the data first, which protects
/// against power loss at a cost of milliseconds per file (used for dataset.json).
void writeFileAtomic(const std::filesystem::path& file, std::string_view bytes,
                     bool durable = false);
std::string readFile(const std::filesystem::path& file);

} // namespace gf
