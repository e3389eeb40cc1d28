// Depth image files (docs/DESIGN.md 3.6): 16-bit PNG (value x depth_scale = metres), float32 EXR
// (metres), and .npy arrays. Encoders return bytes so the caller writes them atomically; the
// output is deterministic (no timestamps).
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

namespace gf {

/// Depth in metres -> uint16 PNG bytes; value = round(depth / scale), clamped to 65535; 0 stays 0.
std::string encodePng16(std::span<const float> depth, int width, int height, double scale);
/// Decode a 16-bit grayscale PNG; throws IoError.
std::vector<std::uint16_t> decodePng16(const std::string& bytes, int& width, int& height);

/// Single-channel float32 EXR ("Z" channel), ZIP compression.
void writeExr(const std::filesystem::path& file, std::span<const float> depth, int width,
              int height);
std::vector<float> readExr(const std::filesystem::path& file, int& width, int& height);

/// .npy (format 1.0, little-endian float32, C order) of the given shape.
std::string encodeNpyFloat32(std::span<const float> data, const std::vector<int>& shape);

} // namespace gf
