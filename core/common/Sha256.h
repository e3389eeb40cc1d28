// SHA-256 (FIPS 180-4) of files and buffers: object content hashes in the dataset and the seed of
// each object derive from it, so a sharded run equals a single run.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace gf {

std::string sha256Hex(std::string_view bytes);
/// Throws IoError naming the file when it cannot be read.
std::string sha256File(const std::filesystem::path& file);
/// The first 8 bytes of a hex digest as an integer (for seeding).
std::uint64_t digestPrefix(const std::string& hex);

namespace detail {
/// Whether the CPU's SHA instructions are used (x86 SHA extensions), and the portable code alone
/// (the tests compare the two).
bool sha256UsesCpu();
std::string sha256HexPortable(std::string_view bytes);
} // namespace detail

} // namespace gf
