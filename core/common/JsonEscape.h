// One decoder of JSON string escapes (RFC 8259, section 7) for the readers that walk JSON bytes
// themselves: the config reader (core/options, which keeps line and column) and the review's
// label-file scanner (core/dataset, which keeps byte offsets). Each reports errors in its own
// words; this only says what is wrong and where.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

namespace gf {

enum class JsonEscapeError {
    None,
    Unterminated,    ///< the text ends after the backslash
    BadLetter,       ///< not one of " \ / b f n r t u
    HexUnterminated, ///< the text ends inside the four hexadecimal digits of a \u escape
    HexDigit,        ///< a \u escape's digit is not hexadecimal
    HighWithoutLow,  ///< a high surrogate (U+D800..DBFF) not followed by a \u escape
    BadLow,          ///< a high surrogate followed by a \u escape that is not a low surrogate
    LoneLow,         ///< a low surrogate (U+DC00..DFFF) without a high one before it
};

struct JsonEscapeResult {
    JsonEscapeError error = JsonEscapeError::None;
    /// Without an error: the index just past the escape (a surrogate pair is one escape). With
    /// one: the index the error is at (the offending byte, or just past the escape's last digit
    /// for the surrogate errors and past the letter for BadLetter).
    std::size_t end = 0;
};

/// Decodes the escape whose letter is text[at] (the byte after the backslash) and appends the
/// character it stands for to `out` as UTF-8. Appends nothing on an error.
JsonEscapeResult decodeJsonEscape(std::string_view text, std::size_t at, std::string& out);

/// Appends the code point `cp` (at most U+10FFFF, not a surrogate) as UTF-8 (RFC 3629).
void appendUtf8(std::string& out, char32_t cp);

} // namespace gf
