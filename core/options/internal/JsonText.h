// A JSON reader for config files that keeps where every key and value starts, keeps duplicate
// keys (so that they can be reported), allows // and /* */ comments, limits nesting and never
// throws: hostile files (100k-deep arrays, 1e400, invalid UTF-8, 10 MB strings) become syntax or
// value errors with a line and column instead of a crash. nlohmann::json's parser loses the
// positions of keys and drops duplicates, which config errors need.
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace gf::jsontext {

struct Position {
    int line = 1;   ///< 1-based
    int column = 1; ///< 1-based, in bytes
};

struct Key {
    std::string text; ///< unescaped
    Position pos;
    std::size_t begin = 0, end = 0; ///< byte range in the text, quotes included
};

struct Node {
    enum class Kind { Null, Bool, Integer, Unsigned, Real, String, Array, Object, HugeNumber };
    Kind kind = Kind::Null;
    Position pos;
    std::size_t begin = 0, end = 0; ///< byte range in the text
    bool boolean = false;
    long long integer = 0;
    unsigned long long unsignedInteger = 0;
    double real = 0;         ///< Real; HugeNumber: +-infinity
    std::string string;      ///< String
    std::vector<Node> items; ///< Array elements, Object values
    std::vector<Key> keys;   ///< Object keys, one per value, in file order (duplicates kept)
};

struct SyntaxError {
    Position pos;
    std::string what;
};

/// Nesting deeper than this is a syntax error (configs nest three levels).
inline constexpr int kMaxDepth = 64;
/// More values than this in one text are a syntax error (a config holds ~100): bounds the memory
/// a hostile file can take.
inline constexpr std::size_t kMaxValues = std::size_t(1) << 18;

/// Parse one JSON value (whole text, optional UTF-8 byte-order mark, comments allowed). Returns
/// false and fills `error` on a syntax error. A number too large for a double parses as
/// HugeNumber (a value error for whoever reads it), a tiny one as 0.
bool parse(const std::string& text, Node& out, SyntaxError& error);

/// The node as nlohmann::json (HugeNumber becomes +-infinity). Depth is bounded by kMaxDepth.
nlohmann::json toJson(const Node& n);

/// `text` quoted for a message: at most `maxChars` bytes (cut on a UTF-8 boundary, with the total
/// size when cut), control characters and invalid UTF-8 escaped, so a 10 MB string or a binary key
/// never floods the terminal.
std::string quote(const std::string& text, std::size_t maxChars = 100);
/// The source text of a value, for a message: whitespace runs collapsed, bounded like quote().
std::string excerpt(const std::string& text, std::size_t begin, std::size_t end,
                    std::size_t maxChars = 100);

} // namespace gf::jsontext
