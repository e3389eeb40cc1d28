#include "internal/JsonText.h"

#include "core/common/JsonEscape.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>

namespace gf::jsontext {

namespace {

/// Length of the valid UTF-8 sequence starting at s[i] (RFC 3629: no overlong forms, no
/// surrogates, at most U+10FFFF), or 0 when it is not one.
std::size_t utf8Length(const std::string& s, std::size_t i) {
    const auto b = [&](std::size_t k) { return (unsigned char)s[k]; };
    const unsigned char c = b(i);
    if (c < 0x80)
        return 1;
    std::size_t n = 0;
    unsigned char lo = 0x80, hi = 0xBF; // range of the second byte
    if (c >= 0xC2 && c <= 0xDF)
        n = 2;
    else if (c >= 0xE0 && c <= 0xEF) {
        n = 3;
        if (c == 0xE0)
            lo = 0xA0;
        if (c == 0xED)
            hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
        n = 4;
        if (c == 0xF0)
            lo = 0x90;
        if (c == 0xF4)
            hi = 0x8F;
    } else
        return 0;
    if (i + n > s.size())
        return 0;
    if (b(i + 1) < lo || b(i + 1) > hi)
        return 0;
    for (std::size_t k = 2; k < n; ++k)
        if (b(i + k) < 0x80 || b(i + k) > 0xBF)
            return 0;
    return n;
}

/// Appends s[i] (and the rest of its UTF-8 sequence) to `out` in a form safe for a terminal;
/// returns the number of input bytes consumed.
std::size_t appendSafe(std::string& out, const std::string& s, std::size_t i) {
    const unsigned char c = (unsigned char)s[i];
    char buf[8];
    if (c == '"') {
        out += "\\\"";
    } else if (c == '\\') {
        out += "\\\\";
    } else if (c == '\n') {
        out += "\\n";
    } else if (c == '\t') {
        out += "\\t";
    } else if (c < 0x20 || c == 0x7F) {
        std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
        out += buf;
    } else if (c < 0x80) {
        out += char(c);
    } else if (const std::size_t n = utf8Length(s, i); n > 0) {
        out.append(s, i, n);
        return n;
    } else {
        std::snprintf(buf, sizeof buf, "\\x%02x", unsigned(c));
        out += buf;
    }
    return 1;
}

class Parser {
public:
    Parser(const std::string& text, SyntaxError& err) : t_(text), err_(err) {}

    bool run(Node& out) {
        if (t_.compare(0, 3, "\xEF\xBB\xBF") == 0)
            i_ = 3; // byte-order mark
        if (!skipSpace() || !value(out, 0))
            return false;
        if (!skipSpace())
            return false;
        if (i_ < t_.size())
            return fail("unexpected text after the end of the JSON value");
        return true;
    }

private:
    const std::string& t_;
    SyntaxError& err_;
    std::size_t i_ = 0;
    Position pos_;
    std::size_t values_ = 0;

    bool fail(const std::string& what) { return fail(pos_, what); }
    bool fail(Position at, const std::string& what) {
        err_.pos = at;
        err_.what = what;
        return false;
    }

    bool atEnd() const { return i_ >= t_.size(); }
    char peek() const { return t_[i_]; }
    void step() {
        if (t_[i_] == '\n') {
            ++pos_.line;
            pos_.column = 1;
        } else {
            ++pos_.column;
        }
        ++i_;
    }

    /// Whitespace and comments.
    bool skipSpace() {
        while (!atEnd()) {
            const char c = peek();
            if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
                step();
            } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '/') {
                while (!atEnd() && peek() != '\n')
                    step();
            } else if (c == '/' && i_ + 1 < t_.size() && t_[i_ + 1] == '*') {
                const Position start = pos_;
                step();
                step();
                while (!atEnd() && !(peek() == '*' && i_ + 1 < t_.size() && t_[i_ + 1] == '/'))
                    step();
                if (atEnd())
                    return fail(start, "unterminated /* comment");
                step();
                step();
            } else {
                break;
            }
        }
        return true;
    }

    std::string describeHere() const {
        if (atEnd())
            return "the end of the file";
        std::string s = "'";
        appendSafe(s, t_, i_);
        return s + "'";
    }

    bool value(Node& n, int depth) {
        if (atEnd())
            return fail("unexpected end of the file; expected a value");
        if (++values_ > kMaxValues)
            return fail("more than " + std::to_string(kMaxValues) + " values; not a config file");
        n.pos = pos_;
        n.begin = i_;
        bool ok = false;
        switch (peek()) {
        case '{':
            ok = object(n, depth + 1);
            break;
        case '[':
            ok = array(n, depth + 1);
            break;
        case '"':
            n.kind = Node::Kind::String;
            ok = string(n.string);
            break;
        case 't':
            ok = literal("true", n, Node::Kind::Bool, true);
            break;
        case 'f':
            ok = literal("false", n, Node::Kind::Bool, false);
            break;
        case 'n':
            ok = literal("null", n, Node::Kind::Null, false);
            break;
        default:
            if (peek() == '-' || (peek() >= '0' && peek() <= '9'))
                ok = number(n);
            else
                return fail("unexpected " + describeHere() + "; expected a value");
        }
        n.end = i_;
        return ok;
    }

    bool literal(const char* word, Node& n, Node::Kind kind, bool b) {
        const std::string w = word;
        if (t_.compare(i_, w.size(), w) != 0)
            return fail("unexpected " + describeHere() + "; expected a value");
        for (std::size_t k = 0; k < w.size(); ++k)
            step();
        n.kind = kind;
        n.boolean = b;
        return true;
    }

    bool object(Node& n, int depth) {
        if (depth > kMaxDepth)
            return fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
        n.kind = Node::Kind::Object;
        step(); // {
        if (!skipSpace())
            return false;
        if (!atEnd() && peek() == '}') {
            step();
            return true;
        }
        for (;;) {
            if (!skipSpace())
                return false;
            if (atEnd() || peek() != '"')
                return fail("unexpected " + describeHere() + "; expected a key in double quotes");
            Key k;
            k.pos = pos_;
            k.begin = i_;
            if (!string(k.text))
                return false;
            k.end = i_;
            if (!skipSpace())
                return false;
            if (atEnd() || peek() != ':')
                return fail("unexpected " + describeHere() + "; expected ':' after the key");
            step();
            if (!skipSpace())
                return false;
            n.keys.push_back(std::move(k));
            n.items.emplace_back();
            if (!value(n.items.back(), depth))
                return false;
            if (!skipSpace())
                return false;
            if (!atEnd() && peek() == ',') {
                step();
                continue;
            }
            if (!atEnd() && peek() == '}') {
                step();
                return true;
            }
            return fail("unexpected " + describeHere() + "; expected ',' or '}'");
        }
    }

    bool array(Node& n, int depth) {
        if (depth > kMaxDepth)
            return fail("nesting deeper than " + std::to_string(kMaxDepth) + " levels");
        n.kind = Node::Kind::Array;
        step(); // [
        if (!skipSpace())
            return false;
        if (!atEnd() && peek() == ']') {
            step();
            return true;
        }
        for (;;) {
            if (!skipSpace())
                return false;
            n.items.emplace_back();
            if (!value(n.items.back(), depth))
                return false;
            if (!skipSpace())
                return false;
            if (!atEnd() && peek() == ',') {
                step();
                continue;
            }
            if (!atEnd() && peek() == ']') {
                step();
                return true;
            }
            return fail("unexpected " + describeHere() + "; expected ',' or ']'");
        }
    }

    bool string(std::string& out) {
        const Position start = pos_;
        step(); // opening quote
        for (;;) {
            if (atEnd())
                return fail(start, "unterminated string");
            // Plain bytes in one run: a 10 MB string must not cost a call per byte.
            std::size_t j = i_;
            while (j < t_.size() && t_[j] != '"' && t_[j] != '\\' && (unsigned char)t_[j] >= 0x20 &&
                   (unsigned char)t_[j] < 0x80)
                ++j;
            if (j > i_) {
                out.append(t_, i_, j - i_);
                pos_.column += int(std::min<std::size_t>(j - i_, 1u << 30));
                i_ = j;
                continue;
            }
            const unsigned char c = (unsigned char)peek();
            if (c == '"') {
                step();
                return true;
            }
            if (c < 0x20)
                return fail("control character in a string (write it as an escape, e.g. \\n)");
            if (c >= 0x80) {
                const std::size_t n = utf8Length(t_, i_);
                if (n == 0)
                    return fail("invalid UTF-8 in a string");
                out.append(t_, i_, n);
                i_ += n;
                ++pos_.column;
                continue;
            }
            // Backslash escape: decoded by the shared decoder, then stepped over byte by byte so
            // that the line and column stay exact (an invalid escape letter may be a newline).
            step();
            const JsonEscapeResult r = decodeJsonEscape(t_, i_, out);
            while (i_ < r.end)
                step();
            switch (r.error) {
            case JsonEscapeError::None:
                break;
            case JsonEscapeError::Unterminated:
                return fail(start, "unterminated string");
            case JsonEscapeError::BadLetter:
                return fail("invalid escape '\\" + std::string(1, t_[i_ - 1]) + "' in a string");
            case JsonEscapeError::HexUnterminated:
                return fail("unterminated \\u escape");
            case JsonEscapeError::HexDigit:
                return fail("a \\u escape needs four hexadecimal digits");
            case JsonEscapeError::HighWithoutLow:
                return fail("a \\u escape of a high surrogate must be followed by a low surrogate");
            case JsonEscapeError::BadLow:
                return fail("invalid low surrogate in a \\u escape");
            case JsonEscapeError::LoneLow:
                return fail("a \\u escape of a lone low surrogate");
            }
        }
    }

    bool digits() {
        if (atEnd() || peek() < '0' || peek() > '9')
            return fail("invalid number: expected a digit, got " + describeHere());
        while (!atEnd() && peek() >= '0' && peek() <= '9')
            step();
        return true;
    }

    bool number(Node& n) {
        const std::size_t b = i_;
        const bool negative = peek() == '-';
        if (negative)
            step();
        if (!atEnd() && peek() == '0') {
            step();
        } else if (!digits()) {
            return false;
        }
        bool integral = true;
        if (!atEnd() && peek() == '.') {
            integral = false;
            step();
            if (!digits())
                return false;
        }
        if (!atEnd() && (peek() == 'e' || peek() == 'E')) {
            integral = false;
            step();
            if (!atEnd() && (peek() == '+' || peek() == '-'))
                step();
            if (!digits())
                return false;
        }
        const char* first = t_.data() + b;
        const char* last = t_.data() + i_;
        if (integral) {
            long long v = 0;
            if (std::from_chars(first, last, v).ec == std::errc()) {
                n.kind = Node::Kind::Integer;
                n.integer = v;
                return true;
            }
            unsigned long long u = 0;
            if (!negative && std::from_chars(first, last, u).ec == std::errc()) {
                n.kind = Node::Kind::Unsigned;
                n.unsignedInteger = u;
                return true;
            }
        }
        double d = 0;
        const auto r = std::from_chars(first, last, d);
        if (r.ec == std::errc() && std::isfinite(d)) {
            n.kind = Node::Kind::Real;
            n.real = d;
            return true;
        }
        // Out of the range of a double: too large (1e400) or too small (1e-400, which is 0).
        n.kind = decimalExponent(first, last) > 0 ? Node::Kind::HugeNumber : Node::Kind::Real;
        const double mag =
            n.kind == Node::Kind::HugeNumber ? std::numeric_limits<double>::infinity() : 0.0;
        n.real = negative ? -mag : mag;
        return true;
    }

    /// Roughly log10 of a number token's magnitude (saturating), to tell overflow from underflow.
    static long long decimalExponent(const char* p, const char* end) {
        if (p < end && *p == '-')
            ++p;
        long long intDigits = 0, leadingFractionZeros = 0;
        bool seenNonZero = false, inFraction = false;
        long long exp = 0;
        for (; p < end; ++p) {
            if (*p == '.') {
                inFraction = true;
            } else if (*p == 'e' || *p == 'E') {
                ++p;
                bool neg = false;
                if (p < end && (*p == '+' || *p == '-'))
                    neg = *p++ == '-';
                for (; p < end; ++p)
                    exp = std::min<long long>(exp * 10 + (*p - '0'), 1LL << 40);
                exp = neg ? -exp : exp;
                break;
            } else if (!inFraction) {
                if (seenNonZero || *p != '0') {
                    seenNonZero = true;
                    intDigits = std::min<long long>(intDigits + 1, 1LL << 40);
                }
            } else if (!seenNonZero) {
                if (*p == '0')
                    leadingFractionZeros = std::min<long long>(leadingFractionZeros + 1, 1LL << 40);
                else
                    seenNonZero = true;
            }
        }
        return (intDigits > 0 ? intDigits - 1 : -leadingFractionZeros - 1) + exp;
    }
};

} // namespace

bool parse(const std::string& text, Node& out, SyntaxError& error) {
    out = Node();
    return Parser(text, error).run(out);
}

nlohmann::json toJson(const Node& n) {
    using nlohmann::json;
    switch (n.kind) {
    case Node::Kind::Null:
        return nullptr;
    case Node::Kind::Bool:
        return n.boolean;
    case Node::Kind::Integer:
        return n.integer;
    case Node::Kind::Unsigned:
        return n.unsignedInteger;
    case Node::Kind::Real:
    case Node::Kind::HugeNumber:
        return n.real;
    case Node::Kind::String:
        return n.string;
    case Node::Kind::Array: {
        json a = json::array();
        for (const Node& c : n.items)
            a.push_back(toJson(c));
        return a;
    }
    case Node::Kind::Object: {
        json o = json::object();
        for (std::size_t k = 0; k < n.items.size(); ++k)
            o[n.keys[k].text] = toJson(n.items[k]);
        return o;
    }
    }
    return nullptr;
}

std::string quote(const std::string& text, std::size_t maxChars) {
    std::string out = "\"";
    std::size_t i = 0;
    while (i < text.size() && i < maxChars)
        i += appendSafe(out, text, i);
    out += '"';
    if (i < text.size())
        out.insert(out.size() - 1, "...") += " (" + std::to_string(text.size()) + " bytes)";
    return out;
}

std::string excerpt(const std::string& text, std::size_t begin, std::size_t end,
                    std::size_t maxChars) {
    end = std::min(end, text.size());
    std::string out;
    std::size_t i = begin;
    bool space = false;
    while (i < end && i - begin < maxChars) {
        const char c = text[i];
        if (c == ' ' || c == '\t' || c == '\n' || c == '\r') {
            space = true;
            ++i;
            continue;
        }
        if (space && !out.empty())
            out += ' ';
        space = false;
        // Source text: quotes and backslashes stay as written.
        if (c == '"' || c == '\\') {
            out += c;
            ++i;
        } else {
            i += appendSafe(out, text, i);
        }
    }
    if (i < end)
        out += "... (" + std::to_string(end - begin) + " bytes)";
    return out;
}

} // namespace gf::jsontext
