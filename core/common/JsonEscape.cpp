#include "core/common/JsonEscape.h"

namespace gf {

namespace {

/// Reads four hexadecimal digits from text[i]; on an error `r` says which and where.
bool hex4(std::string_view text, std::size_t i, char32_t& cp, JsonEscapeResult& r) {
    cp = 0;
    for (std::size_t k = i; k < i + 4; ++k) {
        if (k >= text.size()) {
            r = {JsonEscapeError::HexUnterminated, k};
            return false;
        }
        const char c = text[k];
        char32_t d = 0;
        if (c >= '0' && c <= '9')
            d = char32_t(c - '0');
        else if (c >= 'a' && c <= 'f')
            d = char32_t(c - 'a' + 10);
        else if (c >= 'A' && c <= 'F')
            d = char32_t(c - 'A' + 10);
        else {
            r = {JsonEscapeError::HexDigit, k};
            return false;
        }
        cp = cp * 16 + d;
    }
    return true;
}

} // namespace

void appendUtf8(std::string& out, char32_t cp) {
    if (cp < 0x80) {
        out += char(cp);
    } else if (cp < 0x800) {
        out += char(0xC0 | (cp >> 6));
        out += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
        out += char(0xE0 | (cp >> 12));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    } else {
        out += char(0xF0 | (cp >> 18));
        out += char(0x80 | ((cp >> 12) & 0x3F));
        out += char(0x80 | ((cp >> 6) & 0x3F));
        out += char(0x80 | (cp & 0x3F));
    }
}

JsonEscapeResult decodeJsonEscape(std::string_view text, std::size_t at, std::string& out) {
    if (at >= text.size())
        return {JsonEscapeError::Unterminated, at};
    char simple = 0;
    switch (text[at]) {
    case '"':
    case '\\':
    case '/':
        simple = text[at];
        break;
    case 'b':
        simple = '\b';
        break;
    case 'f':
        simple = '\f';
        break;
    case 'n':
        simple = '\n';
        break;
    case 'r':
        simple = '\r';
        break;
    case 't':
        simple = '\t';
        break;
    case 'u':
        break;
    default:
        return {JsonEscapeError::BadLetter, at + 1};
    }
    if (simple != 0) {
        out += simple;
        return {JsonEscapeError::None, at + 1};
    }
    // \uXXXX, a UTF-16 code unit: characters beyond U+FFFF are a surrogate pair of two escapes.
    JsonEscapeResult r;
    char32_t cp = 0;
    if (!hex4(text, at + 1, cp, r))
        return r;
    std::size_t end = at + 5;
    if (cp >= 0xD800 && cp <= 0xDBFF) {
        if (end + 1 >= text.size() || text[end] != '\\' || text[end + 1] != 'u')
            return {JsonEscapeError::HighWithoutLow, end};
        char32_t lo = 0;
        if (!hex4(text, end + 2, lo, r))
            return r;
        end += 6;
        if (lo < 0xDC00 || lo > 0xDFFF)
            return {JsonEscapeError::BadLow, end};
        cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
    } else if (cp >= 0xDC00 && cp <= 0xDFFF) {
        return {JsonEscapeError::LoneLow, end};
    }
    appendUtf8(out, cp);
    return {JsonEscapeError::None, end};
}

} // namespace gf
