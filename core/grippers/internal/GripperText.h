// Number formatting for the grippers' status lines (summary()): std::to_chars, which ignores the
// locale (a GUI sets one), so the text is the same on every machine.
#pragma once

#include <charconv>
#include <string>

namespace gf {

/// `v` with `decimals` digits after the point ("0.0300").
inline std::string formatFixed(double v, int decimals) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
    return std::string(buf, r.ptr);
}

/// `v` like printf's %g: 6 significant digits, fixed or exponent notation ("0.07").
inline std::string formatShort(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::general, 6);
    return std::string(buf, r.ptr);
}

} // namespace gf
