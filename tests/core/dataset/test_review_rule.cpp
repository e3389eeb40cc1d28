// The review's rule language (core/dataset/ReviewRule.h): precedence and grouping, every
// operator, undefined values, text fields, and the errors a user sees (column, what was
// expected, unknown names with the valid ones).
#include "core/dataset/ReviewRule.h"

#include <QtTest>

#include <cmath>
#include <map>

using namespace gf;

namespace {

const std::vector<RuleField> kFields = {
    {"epsilon", RuleField::Number, {}},
    {"simulated_success", RuleField::Number, {}},
    {"width", RuleField::Number, {}},
    {"reviewed", RuleField::Number, {}},
    {"mode", RuleField::Text, {"squeeze", "expand"}},
};

struct Values : RuleRow {
    double eps = 0.001, sim = 0.8, width = 0.05, reviewed = 0;
    std::string mode = "squeeze";
    double number(int f) const override {
        switch (f) {
        case 0:
            return eps;
        case 1:
            return sim;
        case 2:
            return width;
        case 3:
            return reviewed;
        default:
            return NAN;
        }
    }
    std::string_view text(int f) const override { return f == 4 ? mode : std::string_view(); }
};

bool eval(const char* rule, const Values& v = Values()) {
    return ReviewRule::parse(rule, kFields).matches(v);
}

QString errorOf(const char* rule, int* column = nullptr) {
    try {
        ReviewRule::parse(rule, kFields);
    } catch (const RuleError& e) {
        if (column)
            *column = e.column();
        return QString::fromStdString(e.what());
    }
    return {};
}

} // namespace

class TestReviewRule : public QObject {
    Q_OBJECT
private slots:
    void comparisons() {
        Values v; // eps 0.001, sim 0.8, width 0.05
        QVERIFY(eval("epsilon < 0.002", v));
        QVERIFY(!eval("epsilon > 0.002", v));
        QVERIFY(eval("epsilon <= 0.001", v));
        QVERIFY(eval("epsilon >= 0.001", v));
        QVERIFY(!eval("epsilon < 0.001", v));
        QVERIFY(eval("width == 0.05", v));
        QVERIFY(eval("width = 0.05", v));
        QVERIFY(eval("width != 0.06", v));
        QVERIFY(eval("simulated_success >= 8e-1", v));
        QVERIFY(eval("epsilon > -1", v));
        QVERIFY(eval("  epsilon<.002  ", v));
        v.reviewed = 1;
        QVERIFY(eval("reviewed", v));
        QVERIFY(eval("reviewed == true", v));
        QVERIFY(!eval("not reviewed", v));
        QVERIFY(!eval("!reviewed", v));
    }

    void precedenceAndGrouping() {
        // not > and > or: "a or b and c" is "a or (b and c)".
        QCOMPARE(ReviewRule::parse("epsilon < 1 or width > 1 and simulated_success > 1", kFields)
                     .canonical(),
                 std::string("(epsilon < 1 or (width > 1 and simulated_success > 1))"));
        QCOMPARE(ReviewRule::parse("not epsilon < 1 and width > 1", kFields).canonical(),
                 std::string("((not epsilon < 1) and width > 1)"));
        QCOMPARE(ReviewRule::parse("(epsilon < 1 || width > 1) && !(mode == expand)", kFields)
                     .canonical(),
                 std::string("((epsilon < 1 or width > 1) and (not mode == expand))"));
        // Left-associative chains.
        QCOMPARE(ReviewRule::parse("epsilon < 1 and width < 1 and reviewed", kFields).canonical(),
                 std::string("((epsilon < 1 and width < 1) and reviewed)"));
        Values v; // eps < 1 true, width > 1 false, sim > 1 false
        QVERIFY(eval("epsilon < 1 or width > 1 and simulated_success > 1", v));
        QVERIFY(!eval("(epsilon < 1 or width > 1) and simulated_success > 1", v));
        QVERIFY(eval("not not epsilon < 1", v));
        QVERIFY(eval("NOT (width > 1) AND epsilon < 1", v)); // keywords in any case
    }

    void undefinedValues() {
        Values v;
        v.eps = NAN;
        // An undefined metric satisfies no comparison, not even !=; null tests it.
        QVERIFY(!eval("epsilon < 0.002", v));
        QVERIFY(!eval("epsilon >= 0.002", v));
        QVERIFY(!eval("epsilon != 0.002", v));
        QVERIFY(eval("epsilon == null", v));
        QVERIFY(!eval("epsilon != null", v));
        QVERIFY(eval("not epsilon < 0.002", v));
        v.eps = 0.5;
        QVERIFY(!eval("epsilon == null", v));
        QVERIFY(eval("epsilon != NULL", v));
    }

    void textFields() {
        Values v;
        QVERIFY(eval("mode == squeeze", v));
        QVERIFY(eval("mode == \"squeeze\"", v));
        QVERIFY(eval("mode != 'expand'", v));
        v.mode = "expand";
        QVERIFY(eval("mode == expand and width < 1", v));
    }

    void errorsNameTheColumnAndWhatWasExpected() {
        int col = 0;
        QString e = errorOf("epsilon <", &col);
        QCOMPARE(col, 10);
        QVERIFY2(e.contains("column 10") && e.contains("expected a number after \"<\"") &&
                     e.contains("the end of the rule"),
                 qPrintable(e));
        e = errorOf("epsilon < 0.002 and", &col);
        QCOMPARE(col, 20);
        QVERIFY2(e.contains("expected a field name"), qPrintable(e));
        e = errorOf("(epsilon < 0.002", &col);
        QVERIFY2(e.contains("expected \")\" to close the \"(\" at column 1"), qPrintable(e));
        e = errorOf("epsilon < 0.002)", &col);
        QCOMPARE(col, 16);
        QVERIFY2(e.contains("no matching"), qPrintable(e));
        e = errorOf("epsilon < 0.002 width > 1", &col);
        QCOMPARE(col, 17);
        QVERIFY2(e.contains("expected \"and\", \"or\" or the end of the rule, found \"width\""),
                 qPrintable(e));
        e = errorOf("epsilon < abc", &col);
        QCOMPARE(col, 11);
        QVERIFY2(e.contains("expected a number after \"<\", found \"abc\""), qPrintable(e));
        e = errorOf("epsilon < 0.0.2", &col);
        QVERIFY2(e.contains("\"0.0.2\" is not a number"), qPrintable(e));
        e = errorOf("epsilon < 2x");
        QVERIFY2(e.contains("column 12"), qPrintable(e));
        e = errorOf("epsilon # 1", &col);
        QCOMPARE(col, 9);
        QVERIFY2(e.contains("unexpected character \"#\""), qPrintable(e));
        e = errorOf("mode == 'squeeze", &col);
        QVERIFY2(e.contains("not closed"), qPrintable(e));
        e = errorOf("", &col);
        QVERIFY2(e.contains("empty"), qPrintable(e));
        e = errorOf("epsilon < null");
        QVERIFY2(e.contains("null compares only with == or !="), qPrintable(e));
    }

    void unknownFieldsListTheValidOnes() {
        int col = 0;
        QString e = errorOf("width > 0.065 and epsilom < 0.002", &col);
        QCOMPARE(col, 19);
        QVERIFY2(e.contains("unknown field \"epsilom\" (did you mean epsilon?)"), qPrintable(e));
        QVERIFY2(e.contains("epsilon, simulated_success, width, reviewed and mode"), qPrintable(e));
        e = errorOf("quality > 1");
        QVERIFY2(e.contains("unknown field \"quality\";") && !e.contains("did you mean"),
                 qPrintable(e));
    }

    void textFieldMisuse() {
        QString e = errorOf("mode < 3");
        QVERIFY2(e.contains("mode is text (squeeze or expand): compare it with == or !="),
                 qPrintable(e));
        e = errorOf("mode == sqeeze");
        QVERIFY2(e.contains("expected squeeze or expand after \"==\", found \"sqeeze\""),
                 qPrintable(e));
        e = errorOf("mode == 2");
        QVERIFY2(e.contains("expected squeeze or expand"), qPrintable(e));
        e = errorOf("mode and epsilon < 1");
        QVERIFY2(e.contains("mode is text: expected == or != after it"), qPrintable(e));
    }

    void copiesEvaluateAlike() {
        const ReviewRule r = ReviewRule::parse("epsilon < 0.002 or mode == expand", kFields);
        ReviewRule c = r;
        ReviewRule m;
        m = c;
        Values v;
        v.eps = 0.5;
        v.mode = "expand";
        QVERIFY(r.matches(v) && c.matches(v) && m.matches(v));
        v.mode = "squeeze";
        QVERIFY(!r.matches(v) && !c.matches(v) && !m.matches(v));
        QCOMPARE(m.text(), std::string("epsilon < 0.002 or mode == expand"));
        QCOMPARE(r.fieldsUsed(), (std::vector<int>{0, 4}));
    }
};

QTEST_GUILESS_MAIN(TestReviewRule)
#include "test_review_rule.moc"
