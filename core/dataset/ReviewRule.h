// The "prune where" rule language of the review (docs/DATASET.md, "Review"): a boolean
// expression over a candidate's metrics and fields, e.g. `epsilon < 0.002`,
// `simulated_success < 0.5 or width > 0.065`, `not (mode == expand) && views >= 2`.
//
//   rule       := or
//   or         := and { ("or" | "||") and }
//   and        := unary { ("and" | "&&") unary }
//   unary      := ("not" | "!") unary | "(" or ")" | comparison | FIELD
//   comparison := FIELD op VALUE          op: <  <=  >  >=  ==  =  !=
//   VALUE      := number | word | "quoted" | 'quoted' | null
//
// `not` binds tighter than `and`, which binds tighter than `or`. A number field compares with a
// number (or with null: `epsilon == null` holds where the metric is undefined); an undefined
// value satisfies no other comparison, so `epsilon < 0.002` never prunes a candidate whose
// epsilon is undefined. A text field (mode, status) compares with == or != and a word. A bare
// number field is true where it is defined and non-zero (`reviewed`). Parsing resolves every
// name against the fields the dataset has, so a typo is an error before anything changes.
#pragma once

#include "core/common/Error.h"

#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace gf {

/// A rule that does not parse or names an unknown field. A usage error (exit code 2).
class RuleError : public ConfigError {
public:
    RuleError(const std::string& message, int column) : ConfigError(message), column_(column) {}
    /// 1-based column of the rule text where the problem is.
    int column() const { return column_; }

private:
    int column_ = 0;
};

/// A field a rule may name.
struct RuleField {
    enum Kind { Number, Text };
    std::string name;
    Kind kind = Number;
    std::vector<std::string> values; ///< Text: the words it takes (for error messages)
};

/// One candidate's values, by field index (the order of the fields given to parse()).
class RuleRow {
public:
    virtual ~RuleRow() = default;
    /// NaN where undefined.
    virtual double number(int field) const = 0;
    virtual std::string_view text(int field) const = 0;
};

class ReviewRule {
public:
    ReviewRule();
    ~ReviewRule();
    ReviewRule(const ReviewRule&);
    ReviewRule& operator=(const ReviewRule&);
    ReviewRule(ReviewRule&&) noexcept;
    ReviewRule& operator=(ReviewRule&&) noexcept;

    /// Throws RuleError: "column 11: expected a number after \"<\", found the end of the rule";
    /// "column 1: unknown field \"epsilom\" (did you mean epsilon?); fields: ...".
    static ReviewRule parse(std::string_view text, const std::vector<RuleField>& fields);

    bool matches(const RuleRow& row) const;
    /// The rule as written (trimmed).
    const std::string& text() const { return text_; }
    /// The rule re-printed with full parentheses (shows how it was grouped).
    std::string canonical() const;
    /// Field indices the rule reads, sorted, unique.
    const std::vector<int>& fieldsUsed() const { return used_; }

    struct Node;

private:
    std::string text_;
    std::unique_ptr<Node> root_;
    std::vector<int> used_;
    std::vector<RuleField> fields_;
};

} // namespace gf
