#include "core/dataset/Names.h"

#include <algorithm>
#include <array>
#include <cctype>

namespace gf {
namespace {

bool plainByte(unsigned char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '.' ||
           c == '_' || c == '-';
}

void appendHex(std::string& out, unsigned char c) {
    static const char* kHex = "0123456789ABCDEF";
    out += '%';
    out += kHex[c >> 4];
    out += kHex[c & 15];
}

int hexValue(char c) {
    if (c >= '0' && c <= '9')
        return c - '0';
    if (c >= 'A' && c <= 'F')
        return c - 'A' + 10;
    if (c >= 'a' && c <= 'f')
        return c - 'a' + 10;
    return -1;
}

/// Position of the '.' that starts one of our file suffixes at the end of `s`, or npos.
std::size_t reservedSuffixDot(std::string_view s) {
    static const std::array<std::string_view, 5> kSuffixes = {".json", ".h5", ".png", ".exr",
                                                              ".npy"};
    for (std::string_view suf : kSuffixes) {
        if (s.size() < suf.size())
            continue;
        const std::string_view tail = s.substr(s.size() - suf.size());
        const bool same = std::equal(tail.begin(), tail.end(), suf.begin(), [](char a, char b) {
            return std::tolower((unsigned char)a) == std::tolower((unsigned char)b);
        });
        if (same)
            return s.size() - suf.size();
    }
    return std::string_view::npos;
}

/// Length of the valid UTF-8 sequence starting at s[i], or 0.
std::size_t utf8Sequence(std::string_view s, std::size_t i) {
    const unsigned char c = (unsigned char)s[i];
    if (c < 0x80)
        return 1;
    std::size_t n = 0;
    unsigned int cp = 0;
    if (c >= 0xC2 && c <= 0xDF) {
        n = 2;
        cp = c & 0x1F;
    } else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        cp = c & 0x0F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        cp = c & 0x07;
    } else {
        return 0;
    }
    if (i + n > s.size())
        return 0;
    for (std::size_t k = 1; k < n; ++k) {
        const unsigned char d = (unsigned char)s[i + k];
        if ((d & 0xC0) != 0x80)
            return 0;
        cp = (cp << 6) | (d & 0x3F);
    }
    if ((n == 3 && cp < 0x800) || (n == 4 && (cp < 0x10000 || cp > 0x10FFFF)) ||
        (cp >= 0xD800 && cp <= 0xDFFF))
        return 0;
    return n;
}

} // namespace

std::string escapeIdSegment(std::string_view seg) {
    std::string out;
    out.reserve(seg.size());
    const std::size_t dot = reservedSuffixDot(seg);
    const bool dotsOnly =
        !seg.empty() && std::all_of(seg.begin(), seg.end(), [](char c) { return c == '.'; });
    for (std::size_t i = 0; i < seg.size(); ++i) {
        const unsigned char c = (unsigned char)seg[i];
        if (plainByte(c) && i != dot && !(dotsOnly && c == '.'))
            out += char(c);
        else
            appendHex(out, c);
    }
    return out;
}

std::string objectIdFromPath(const std::filesystem::path& relative, bool keepExtension) {
    std::string id;
    std::filesystem::path p = relative;
    if (!keepExtension && p.has_extension())
        p.replace_extension();
    for (const auto& part : p) {
        const std::string s = part.string();
        if (s.empty() || s == "/")
            continue;
        if (!id.empty())
            id += '/';
        id += escapeIdSegment(s);
    }
    return id;
}

std::string unescapeId(std::string_view id) {
    std::string out;
    out.reserve(id.size());
    for (std::size_t i = 0; i < id.size(); ++i) {
        if (id[i] == '%' && i + 2 < id.size() && hexValue(id[i + 1]) >= 0 &&
            hexValue(id[i + 2]) >= 0) {
            out += char(hexValue(id[i + 1]) * 16 + hexValue(id[i + 2]));
            i += 2;
        } else {
            out += id[i];
        }
    }
    return out;
}

bool isValidObjectId(std::string_view id) {
    if (id.empty())
        return false;
    std::size_t segStart = 0;
    for (std::size_t i = 0; i <= id.size(); ++i) {
        if (i == id.size() || id[i] == '/') {
            const std::string_view seg = id.substr(segStart, i - segStart);
            if (seg.empty() || seg == "." || seg == ".." || reservedSuffixDot(seg) != seg.npos)
                return false;
            segStart = i + 1;
            continue;
        }
        const unsigned char c = (unsigned char)id[i];
        if (c == '%') {
            if (i + 2 >= id.size() || hexValue(id[i + 1]) < 0 || hexValue(id[i + 2]) < 0)
                return false;
            i += 2;
        } else if (!plainByte(c)) {
            return false;
        }
    }
    return true;
}

bool isValidUtf8(std::string_view s) {
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t n = utf8Sequence(s, i);
        if (n == 0)
            return false;
        i += n;
    }
    return true;
}

std::string displayUtf8(std::string_view s) {
    if (isValidUtf8(s))
        return std::string(s);
    static const char* kHex = "0123456789abcdef";
    std::string out;
    out.reserve(s.size() + 8);
    for (std::size_t i = 0; i < s.size();) {
        const std::size_t n = utf8Sequence(s, i);
        if (n == 0) {
            const unsigned char c = (unsigned char)s[i];
            out += "\\x";
            out += kHex[c >> 4];
            out += kHex[c & 15];
            ++i;
        } else {
            out.append(s.substr(i, n));
            i += n;
        }
    }
    return out;
}

} // namespace gf
