// Atomic file writes: write to a temporary file beside the target, flush, then rename over it. A
// reader (or a crash) sees the old file or the new one, never a truncated one.
#pragma once

#include <filesystem>
#include <string_view>

namespace gf {

/// Throws IoError naming the file on failure; the target is untouched then.
void writeFileAtomic(const std::filesystem::path& file, std::string_view bytes);
std::string readFile(const std::filesystem::path& file);

} // namespace gf
