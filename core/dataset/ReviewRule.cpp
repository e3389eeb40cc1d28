// A recursive-descent parser for the review rule language (grammar in ReviewRule.h) and its
// evaluator. Rules are a few dozen characters, so errors can afford to be precise: each names the
// column, what was expected there and what was found.
#include "core/dataset/ReviewRule.h"

#include "core/options/Options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace gf {

struct ReviewRule::Node {
    enum Kind { And, Or, Not, Compare, Truthy } kind = Truthy;
    enum Cmp { Lt, Le, Gt, Ge, Eq, Ne } cmp = Eq;
    std::unique_ptr<Node> a, b;
    int field = -1;
    bool isNull = false; ///< compares with null
    bool isText = false; ///< compares a text field with `text` (== or != only)
    double number = 0;
    std::string text;

    std::unique_ptr<Node> clone() const {
        auto n = std::make_unique<Node>();
        n->kind = kind;
        n->cmp = cmp;
        n->field = field;
        n->isNull = isNull;
        n->isText = isText;
        n->number = number;
        n->text = text;
        if (a)
            n->a = a->clone();
        if (b)
            n->b = b->clone();
        return n;
    }
};

namespace {

using Node = ReviewRule::Node;

struct Token {
    enum Kind { End, Name, Number, String, Op, And, Or, Not, LParen, RParen } kind = End;
    std::string text; ///< as written
    double number = 0;
    int column = 1; ///< 1-based
};

bool isNameStart(char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_';
}
bool isNameChar(char c) {
    return isNameStart(c) || (c >= '0' && c <= '9') || c == '.';
}
bool isDigit(char c) {
    return c >= '0' && c <= '9';
}

std::string lower(std::string s) {
    for (char& c : s)
        if (c >= 'A' && c <= 'Z')
            c = char(c - 'A' + 'a');
    return s;
}

std::string describe(const Token& t) {
    switch (t.kind) {
    case Token::End:
        return "the end of the rule";
    case Token::String:
        return "the text " + t.text;
    default:
        return "\"" + t.text + "\"";
    }
}

std::vector<Token> tokenize(std::string_view s) {
    std::vector<Token> out;
    std::size_t i = 0;
    while (true) {
        while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\n' || s[i] == '\r'))
            ++i;
        Token t;
        t.column = int(i) + 1;
        if (i >= s.size()) {
            out.push_back(t);
            return out;
        }
        const char c = s[i];
        auto two = [&](const char* op) { return s.substr(i, 2) == op; };
        if (c == '(' || c == ')') {
            t.kind = c == '(' ? Token::LParen : Token::RParen;
            t.text = std::string(1, c);
            ++i;
        } else if (two("&&") || two("||")) {
            t.kind = c == '&' ? Token::And : Token::Or;
            t.text = std::string(s.substr(i, 2));
            i += 2;
        } else if (two("<=") || two(">=") || two("==") || two("!=")) {
            t.kind = Token::Op;
            t.text = std::string(s.substr(i, 2));
            i += 2;
        } else if (c == '<' || c == '>' || c == '=') {
            t.kind = Token::Op;
            t.text = std::string(1, c);
            ++i;
        } else if (c == '!') {
            t.kind = Token::Not;
            t.text = "!";
            ++i;
        } else if (c == '"' || c == '\'') {
            const std::size_t close = s.find(c, i + 1);
            if (close == std::string_view::npos)
                throw RuleError("column " + std::to_string(t.column) + ": the text started by " +
                                    std::string(1, c) + " is not closed",
                                t.column);
            t.kind = Token::String;
            t.text = std::string(s.substr(i, close - i + 1));
            i = close + 1;
        } else if (isDigit(c) || ((c == '-' || c == '+' || c == '.') && i + 1 < s.size() &&
                                  (isDigit(s[i + 1]) || s[i + 1] == '.'))) {
            std::size_t j = i + 1;
            while (j < s.size() &&
                   (isDigit(s[j]) || s[j] == '.' || s[j] == 'e' || s[j] == 'E' ||
                    ((s[j] == '-' || s[j] == '+') && (s[j - 1] == 'e' || s[j - 1] == 'E'))))
                ++j;
            t.text = std::string(s.substr(i, j - i));
            const char* b = t.text.c_str() + (t.text[0] == '+' ? 1 : 0);
            const char* e = t.text.c_str() + t.text.size();
            const auto r = std::from_chars(b, e, t.number);
            if (r.ec != std::errc() || r.ptr != e || !std::isfinite(t.number))
                throw RuleError("column " + std::to_string(t.column) + ": \"" + t.text +
                                    "\" is not a number",
                                t.column);
            if (j < s.size() && isNameChar(s[j]))
                throw RuleError("column " + std::to_string(int(j) + 1) +
                                    ": expected an operator or the end of the number \"" + t.text +
                                    "\", found \"" + std::string(1, s[j]) + "\"",
                                int(j) + 1);
            t.kind = Token::Number;
            i = j;
        } else if (isNameStart(c)) {
            std::size_t j = i + 1;
            while (j < s.size() && isNameChar(s[j]))
                ++j;
            t.text = std::string(s.substr(i, j - i));
            const std::string w = lower(t.text);
            t.kind = w == "and"   ? Token::And
                     : w == "or"  ? Token::Or
                     : w == "not" ? Token::Not
                                  : Token::Name;
            i = j;
        } else {
            throw RuleError("column " + std::to_string(t.column) + ": unexpected character \"" +
                                std::string(1, c) + "\"",
                            t.column);
        }
        out.push_back(std::move(t));
    }
}

std::string joinWords(const std::vector<std::string>& w, const char* last) {
    std::string s;
    for (std::size_t i = 0; i < w.size(); ++i) {
        if (i > 0)
            s += i + 1 == w.size() ? std::string(" ") + last + " " : ", ";
        s += w[i];
    }
    return s;
}

class Parser {
public:
    Parser(std::string_view text, const std::vector<RuleField>& fields)
        : toks_(tokenize(text)), fields_(fields) {}

    std::unique_ptr<Node> parseRule(std::vector<int>& used) {
        if (toks_.front().kind == Token::End)
            throw RuleError("column 1: the rule is empty (e.g. \"epsilon < 0.002\")", 1);
        auto n = parseOr();
        if (peek().kind != Token::End) {
            const Token& t = peek();
            const char* what = t.kind == Token::RParen
                                   ? "\")\" has no matching \"(\""
                                   : "expected \"and\", \"or\" or the end of the rule";
            fail(t, std::string(what) + ", found " + describe(t));
        }
        used = used_;
        std::sort(used.begin(), used.end());
        used.erase(std::unique(used.begin(), used.end()), used.end());
        return n;
    }

private:
    const Token& peek() const { return toks_[pos_]; }
    const Token& next() { return toks_[pos_ < toks_.size() - 1 ? pos_++ : pos_]; }
    [[noreturn]] void fail(const Token& t, const std::string& what) const {
        throw RuleError("column " + std::to_string(t.column) + ": " + what, t.column);
    }

    std::unique_ptr<Node> binary(Node::Kind kind, std::unique_ptr<Node> a,
                                 std::unique_ptr<Node> b) {
        auto n = std::make_unique<Node>();
        n->kind = kind;
        n->a = std::move(a);
        n->b = std::move(b);
        return n;
    }
    std::unique_ptr<Node> parseOr() {
        auto n = parseAnd();
        while (peek().kind == Token::Or) {
            next();
            n = binary(Node::Or, std::move(n), parseAnd());
        }
        return n;
    }
    std::unique_ptr<Node> parseAnd() {
        auto n = parseUnary();
        while (peek().kind == Token::And) {
            next();
            n = binary(Node::And, std::move(n), parseUnary());
        }
        return n;
    }
    std::unique_ptr<Node> parseUnary() {
        const Token& t = peek();
        if (t.kind == Token::Not) {
            next();
            auto n = std::make_unique<Node>();
            n->kind = Node::Not;
            n->a = parseUnary();
            return n;
        }
        if (t.kind == Token::LParen) {
            next();
            auto n = parseOr();
            if (peek().kind != Token::RParen)
                fail(peek(), "expected \")\" to close the \"(\" at column " +
                                 std::to_string(t.column) + ", found " + describe(peek()));
            next();
            return n;
        }
        if (t.kind != Token::Name)
            fail(t, "expected a field name, \"not\" or \"(\", found " + describe(t));
        return parseComparison();
    }
    int resolve(const Token& t) {
        for (std::size_t i = 0; i < fields_.size(); ++i)
            if (fields_[i].name == t.text)
                return int(i);
        std::vector<std::string> names;
        std::string best;
        std::size_t bestD = 3; // suggest only close names
        for (const auto& f : fields_) {
            names.push_back(f.name);
            const std::size_t d = editDistance(lower(t.text), f.name);
            if (d < bestD) {
                bestD = d;
                best = f.name;
            }
        }
        fail(t, "unknown field \"" + t.text + "\"" +
                    (best.empty() ? std::string() : " (did you mean " + best + "?)") +
                    "; the fields are: " + joinWords(names, "and"));
    }
    std::unique_ptr<Node> parseComparison() {
        const Token name = next();
        const int field = resolve(name);
        used_.push_back(field);
        const RuleField& f = fields_[std::size_t(field)];
        auto n = std::make_unique<Node>();
        n->field = field;
        if (peek().kind != Token::Op) {
            if (f.kind == RuleField::Text)
                fail(peek(),
                     f.name + " is text: expected == or != after it, found " + describe(peek()));
            n->kind = Node::Truthy;
            return n;
        }
        const Token op = next();
        n->kind = Node::Compare;
        n->cmp = op.text == "<"    ? Node::Lt
                 : op.text == "<=" ? Node::Le
                 : op.text == ">"  ? Node::Gt
                 : op.text == ">=" ? Node::Ge
                 : op.text == "!=" ? Node::Ne
                                   : Node::Eq;
        const Token v = next();
        const bool isNull = v.kind == Token::Name && lower(v.text) == "null";
        if (f.kind == RuleField::Text) {
            if (n->cmp != Node::Eq && n->cmp != Node::Ne)
                fail(op, f.name + " is text (" + joinWords(f.values, "or") +
                             "): compare it with == or !=, not " + op.text);
            if (v.kind != Token::Name && v.kind != Token::String)
                fail(v, "expected " +
                            (f.values.empty() ? std::string("a word") : joinWords(f.values, "or")) +
                            " after \"" + op.text + "\", found " + describe(v));
            n->isText = true;
            n->text = v.kind == Token::String ? v.text.substr(1, v.text.size() - 2) : v.text;
            if (!f.values.empty() &&
                std::find(f.values.begin(), f.values.end(), n->text) == f.values.end())
                fail(v, "expected " + joinWords(f.values, "or") + " after \"" + op.text +
                            "\", found " + describe(v));
            return n;
        }
        if (isNull) {
            if (n->cmp != Node::Eq && n->cmp != Node::Ne)
                fail(op, "null compares only with == or !=, not " + op.text);
            n->isNull = true;
            return n;
        }
        if (v.kind == Token::Name && (lower(v.text) == "true" || lower(v.text) == "false")) {
            n->number = lower(v.text) == "true" ? 1 : 0;
            return n;
        }
        if (v.kind != Token::Number)
            fail(v, "expected a number after \"" + op.text + "\", found " + describe(v));
        n->number = v.number;
        return n;
    }

    std::vector<Token> toks_;
    std::size_t pos_ = 0;
    const std::vector<RuleField>& fields_;
    std::vector<int> used_;
};

bool eval(const Node& n, const RuleRow& row) {
    switch (n.kind) {
    case Node::And:
        return eval(*n.a, row) && eval(*n.b, row);
    case Node::Or:
        return eval(*n.a, row) || eval(*n.b, row);
    case Node::Not:
        return !eval(*n.a, row);
    case Node::Truthy: {
        const double v = row.number(n.field);
        return !std::isnan(v) && v != 0;
    }
    case Node::Compare:
        break;
    }
    if (n.isNull) {
        const bool undefined = std::isnan(row.number(n.field));
        return n.cmp == Node::Eq ? undefined : !undefined;
    }
    if (n.isText) {
        const bool eq = row.text(n.field) == n.text;
        return n.cmp == Node::Eq ? eq : !eq;
    }
    const double v = row.number(n.field);
    if (std::isnan(v))
        return false; // an undefined value satisfies no comparison
    switch (n.cmp) {
    case Node::Lt:
        return v < n.number;
    case Node::Le:
        return v <= n.number;
    case Node::Gt:
        return v > n.number;
    case Node::Ge:
        return v >= n.number;
    case Node::Eq:
        return v == n.number;
    case Node::Ne:
        return v != n.number;
    }
    return false;
}

std::string fmt(double v) {
    char buf[32];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string print(const Node& n, const std::vector<RuleField>& fields) {
    static const char* ops[] = {"<", "<=", ">", ">=", "==", "!="};
    switch (n.kind) {
    case Node::And:
        return "(" + print(*n.a, fields) + " and " + print(*n.b, fields) + ")";
    case Node::Or:
        return "(" + print(*n.a, fields) + " or " + print(*n.b, fields) + ")";
    case Node::Not:
        return "(not " + print(*n.a, fields) + ")";
    case Node::Truthy:
        return fields[std::size_t(n.field)].name;
    case Node::Compare:
        break;
    }
    const std::string lhs = fields[std::size_t(n.field)].name + " " + ops[n.cmp] + " ";
    if (n.isNull)
        return lhs + "null";
    if (fields[std::size_t(n.field)].kind == RuleField::Text)
        return lhs + n.text;
    return lhs + fmt(n.number);
}

} // namespace

ReviewRule::ReviewRule() = default;
ReviewRule::~ReviewRule() = default;
ReviewRule::ReviewRule(ReviewRule&&) noexcept = default;
ReviewRule& ReviewRule::operator=(ReviewRule&&) noexcept = default;
ReviewRule::ReviewRule(const ReviewRule& o)
    : text_(o.text_), root_(o.root_ ? o.root_->clone() : nullptr), used_(o.used_),
      fields_(o.fields_) {}
ReviewRule& ReviewRule::operator=(const ReviewRule& o) {
    if (this != &o) {
        ReviewRule copy(o);
        *this = std::move(copy);
    }
    return *this;
}

ReviewRule ReviewRule::parse(std::string_view text, const std::vector<RuleField>& fields) {
    ReviewRule r;
    const auto b = text.find_first_not_of(" \t\r\n");
    const auto e = text.find_last_not_of(" \t\r\n");
    r.text_ = b == std::string_view::npos ? std::string() : std::string(text.substr(b, e - b + 1));
    Parser p(text, fields);
    r.root_ = p.parseRule(r.used_);
    r.fields_ = fields;
    return r;
}

bool ReviewRule::matches(const RuleRow& row) const {
    return root_ && eval(*root_, row);
}

std::string ReviewRule::canonical() const {
    return root_ ? print(*root_, fields_) : std::string();
}

} // namespace gf
