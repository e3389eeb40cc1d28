// The review's reader and writer of JSON label files (LabelFile.h, skimLabels / spliceLabels).
//
// Opening a reviewed dataset must not parse what the review does not use: a label file of 1000
// candidates and 10 views is ~1 MB, most of it contacts, normals, poses, trials and pixels. The
// scanner below walks the bytes once, checking the JSON grammar everywhere (a malformed file is
// rejected with the byte offset and what was expected), converting only the values the review
// reads, and remembering where the values a review changes lie. A save then copies the file's
// bytes and replaces only those values, producing what the exporter's writer would write for the
// same labels (the writer's output is a fixed function of the labels: the same keys in the same
// order, compact or one element per line).
#include "core/dataset/LabelFile.h"

#include "core/common/Error.h"
#include "core/common/FileUtil.h"
#include "core/common/JsonEscape.h"
#include "internal/JsonOut.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <functional>

namespace gf {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

class Scanner {
public:
    Scanner(std::string_view s, std::string where) : s_(s), where_(std::move(where)) {}

    [[noreturn]] void fail(const std::string& what) const {
        throw IoError(where_ + ": malformed label file (byte " + std::to_string(p_) + ": " + what +
                      ")");
    }
    [[noreturn]] void failKey(const std::string& key, const std::string& what) const {
        throw IoError(where_ + ": malformed label file (\"" + key + "\" " + what + ")");
    }
    std::size_t pos() const { return p_; }
    int depth() const { return depth_; }

    void ws() {
        while (p_ < s_.size()) {
            const char c = s_[p_];
            if (c != ' ' && c != '\n' && c != '\r' && c != '\t')
                break;
            ++p_;
        }
    }
    char peek() {
        ws();
        return p_ < s_.size() ? s_[p_] : '\0';
    }
    void expect(char c) {
        if (peek() != c)
            fail(std::string("expected '") + c + "'" + (p_ < s_.size() ? "" : " at end of file"));
        ++p_;
    }
    void end() {
        ws();
        if (p_ != s_.size())
            fail("text after the end of the document");
    }

    /// Members of an object: `member(key)` reads or skips the value.
    void object(const std::function<void(const std::string&)>& member) {
        expect('{');
        ++depth_;
        if (peek() == '}') {
            ++p_;
            --depth_;
            return;
        }
        for (;;) {
            if (peek() != '"')
                fail("expected a key");
            const std::string k = string();
            expect(':');
            member(k);
            const char c = peek();
            if (c != ',' && c != '}')
                fail("expected ',' or '}'");
            ++p_;
            if (c == '}')
                break;
        }
        --depth_;
    }
    /// Elements of an array: `element(i)` reads or skips each.
    void array(const std::function<void(std::size_t)>& element) {
        expect('[');
        ++depth_;
        if (peek() == ']') {
            ++p_;
            --depth_;
            return;
        }
        for (std::size_t i = 0;; ++i) {
            element(i);
            const char c = peek();
            if (c != ',' && c != ']')
                fail("expected ',' or ']'");
            ++p_;
            if (c == ']')
                break;
        }
        --depth_;
    }

    std::string string() {
        if (peek() != '"')
            fail("expected a string");
        ++p_;
        std::string out;
        for (;;) {
            if (p_ >= s_.size())
                fail("unterminated string");
            const char c = s_[p_++];
            if (c == '"')
                return out;
            if ((unsigned char)c < 0x20)
                fail("control character in a string");
            if (c != '\\') {
                out += c;
                continue;
            }
            const JsonEscapeResult r = decodeJsonEscape(s_, p_, out);
            switch (r.error) {
            case JsonEscapeError::None:
                p_ = r.end;
                break;
            case JsonEscapeError::Unterminated:
                fail("unterminated string");
            case JsonEscapeError::BadLetter:
                p_ = r.end;
                fail("bad escape in a string");
            default: // the \u escapes' errors, reported at the escape's digits
                ++p_;
                fail("bad \\u escape");
            }
        }
    }

    /// A number or null (NaN); `integral` requires an integer.
    double number(bool allowNull = true) {
        const char c = peek();
        if (allowNull && c == 'n') {
            literal("null");
            return NAN;
        }
        const std::size_t b = p_;
        skipNumber();
        double v = 0;
        const auto r = std::from_chars(s_.data() + b, s_.data() + p_, v);
        if (r.ec != std::errc() || r.ptr != s_.data() + p_)
            fail("number out of range");
        return v;
    }
    long long integer() {
        const std::size_t b = (peek(), p_);
        skipNumber();
        long long v = 0;
        const auto r = std::from_chars(s_.data() + b, s_.data() + p_, v);
        if (r.ec != std::errc() || r.ptr != s_.data() + p_)
            fail("expected an integer");
        return v;
    }
    bool boolean() {
        if (peek() == 't') {
            literal("true");
            return true;
        }
        if (peek() == 'f') {
            literal("false");
            return false;
        }
        fail("expected true or false");
    }
    /// A (small) value as a DOM.
    json dom() {
        const std::size_t b = (peek(), p_);
        skip();
        try {
            return json::parse(s_.substr(b, p_ - b));
        } catch (const std::exception& e) {
            p_ = b;
            fail(std::string("invalid value: ") + e.what());
        }
    }

    /// Any value, checked and not converted.
    void skip() {
        // Iterative: a hostile file of deep nesting cannot overflow the stack.
        std::vector<char> stack;
        for (;;) {
            const char c = peek();
            if (c == '{' || c == '[') {
                ++p_;
                if (peek() == (c == '{' ? '}' : ']')) {
                    ++p_;
                } else {
                    stack.push_back(c);
                    if (c == '{')
                        key();
                    continue;
                }
            } else if (c == '"') {
                skipString();
            } else if (c == 't') {
                literal("true");
            } else if (c == 'f') {
                literal("false");
            } else if (c == 'n') {
                literal("null");
            } else {
                skipNumber();
            }
            // After a value: the next element, or close containers.
            for (;;) {
                if (stack.empty())
                    return;
                const char d = peek();
                if (d == ',') {
                    ++p_;
                    if (stack.back() == '{')
                        key();
                    break;
                }
                if (d != (stack.back() == '{' ? '}' : ']'))
                    fail(stack.back() == '{' ? "expected ',' or '}'" : "expected ',' or ']'");
                ++p_;
                stack.pop_back();
            }
        }
    }

private:
    void key() {
        if (peek() != '"')
            fail("expected a key");
        skipString();
        expect(':');
    }
    void literal(const char* word) {
        const std::size_t n = std::strlen(word);
        if (s_.compare(p_, n, word) != 0)
            fail(std::string("expected ") + word);
        p_ += n;
    }
    void skipString() {
        ++p_; // the opening quote
        for (;;) {
            // Jump to the next quote or backslash; check for control characters on the way.
            while (p_ < s_.size() && s_[p_] != '"' && s_[p_] != '\\') {
                if ((unsigned char)s_[p_] < 0x20)
                    fail("control character in a string");
                ++p_;
            }
            if (p_ >= s_.size())
                fail("unterminated string");
            if (s_[p_] == '"') {
                ++p_;
                return;
            }
            p_ += 2; // an escape; its letter is checked by the JSON grammar only loosely here
        }
    }
    bool digit() const { return p_ < s_.size() && s_[p_] >= '0' && s_[p_] <= '9'; }
    /// RFC 8259 number: -? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?
    void skipNumber() {
        const std::size_t b = p_;
        if (p_ < s_.size() && s_[p_] == '-')
            ++p_;
        if (!digit()) {
            p_ = b;
            fail("expected a value");
        }
        if (s_[p_] == '0')
            ++p_;
        else
            while (digit())
                ++p_;
        if (p_ < s_.size() && s_[p_] == '.') {
            ++p_;
            if (!digit())
                fail("expected a digit after '.'");
            while (digit())
                ++p_;
        }
        if (p_ < s_.size() && (s_[p_] == 'e' || s_[p_] == 'E')) {
            ++p_;
            if (p_ < s_.size() && (s_[p_] == '+' || s_[p_] == '-'))
                ++p_;
            if (!digit())
                fail("expected a digit in the exponent");
            while (digit())
                ++p_;
        }
    }

    std::string_view s_;
    std::string where_;
    std::size_t p_ = 0;
    int depth_ = 0;
};

/// The span of the value the scanner is about to read; `read` reads (or skips) it.
template <class F> LabelEditSpans::Span spanOf(Scanner& sc, F&& read) {
    LabelEditSpans::Span s;
    sc.peek();
    s.begin = sc.pos();
    s.depth = sc.depth();
    read();
    s.end = sc.pos();
    return s;
}

} // namespace

LabelData skimJsonLabels(std::string_view bytes, const std::string& where, LabelEditSpans* out) {
    LabelData d;
    LabelEditSpans sp;
    Scanner sc(bytes, where);
    json head = json::object(); // the identity strings, for summaryFromJson's checks
    json files, counts;
    bool haveCandidates = false, haveViews = false, statusSeen = false, reviewedSeen = false;
    bool viewsHaveStatus = true;
    std::size_t n = 0;
    std::vector<long long> ids;
    std::vector<double> width;
    std::vector<std::string> mode, status;
    std::vector<std::vector<int>> freeApproaches;
    std::vector<std::pair<std::string, std::vector<double>>> metrics;
    std::vector<char> reviewed;
    bool hasWidth = false, hasMode = false, hasFree = false, hasId = false;

    auto strings = [&](std::vector<std::string>& v) {
        sc.array([&](std::size_t) { v.push_back(sc.string()); });
    };
    sc.object([&](const std::string& k) {
        if (k == "format" || k == "id" || k == "name" || k == "source" || k == "sha256" ||
            k == "resume_key" || k == "gripper") {
            head[k] = sc.string();
        } else if (k == "version") {
            sp.version = spanOf(sc, [&] { head[k] = sc.string(); });
        } else if (k == "object") {
            d.object = sc.dom();
        } else if (k == "candidates") {
            haveCandidates = true;
            sc.object([&](const std::string& c) {
                if (c == "count") {
                    const long long v = sc.integer();
                    if (v < 0)
                        sc.failKey("candidates.count", "is negative");
                    n = std::size_t(v);
                } else if (c == "id") {
                    hasId = true;
                    sc.array([&](std::size_t) { ids.push_back(sc.integer()); });
                } else if (c == "width") {
                    hasWidth = true;
                    sc.array([&](std::size_t) { width.push_back(sc.number(false)); });
                } else if (c == "mode") {
                    hasMode = true;
                    strings(mode);
                } else if (c == "free_approaches") {
                    hasFree = true;
                    sc.array([&](std::size_t) {
                        freeApproaches.emplace_back();
                        sc.array([&](std::size_t) {
                            freeApproaches.back().push_back(int(sc.integer()));
                        });
                    });
                } else if (c == "metrics") {
                    sc.object([&](const std::string& m) {
                        metrics.emplace_back(m, std::vector<double>());
                        auto& col = metrics.back().second;
                        sc.array([&](std::size_t) { col.push_back(sc.number()); });
                    });
                } else if (c == "status") {
                    statusSeen = true;
                    sp.status = spanOf(sc, [&] { strings(status); });
                } else if (c == "reviewed") {
                    reviewedSeen = true;
                    sp.reviewed = spanOf(sc, [&] {
                        sc.array([&](std::size_t) { reviewed.push_back(sc.boolean() ? 1 : 0); });
                    });
                } else {
                    sc.skip(); // geometry, poses, trials: read when the object is shown
                }
            });
        } else if (k == "views") {
            haveViews = true;
            sc.array([&](std::size_t) {
                LabelView v;
                bool haveIndex = false, haveGrasps = false, haveStatus = false;
                LabelEditSpans::Span st;
                sc.object([&](const std::string& f) {
                    if (f == "view") {
                        v.index = int(sc.integer());
                        haveIndex = true;
                    } else if (f == "png") {
                        v.files.png = sc.string();
                    } else if (f == "exr") {
                        v.files.exr = sc.string();
                    } else if (f == "points") {
                        v.files.points = sc.string();
                    } else if (f == "clean_png") {
                        v.files.cleanPng = sc.string();
                    } else if (f == "clean_exr") {
                        v.files.cleanExr = sc.string();
                    } else if (f == "noise") {
                        v.noise = sc.string();
                    } else if (f == "grasps") {
                        haveGrasps = true;
                        sc.object([&](const std::string& g) {
                            if (g == "candidate") {
                                sc.array([&](std::size_t) {
                                    v.candidates.push_back(int(sc.integer()));
                                });
                            } else if (g == "status") {
                                haveStatus = true;
                                st = spanOf(sc, [&] { strings(v.status); });
                            } else {
                                sc.skip(); // pixels, visibility
                            }
                        });
                    } else {
                        sc.skip(); // the camera pose, the primary file's name
                    }
                });
                if (!haveIndex || !haveGrasps)
                    sc.failKey("views[" + std::to_string(d.views.size()) + "]",
                               haveIndex ? "has no \"grasps\"" : "has no \"view\"");
                if (haveStatus && v.status.size() != v.candidates.size())
                    sc.failKey("views[" + std::to_string(d.views.size()) + "].grasps.status",
                               "has " + std::to_string(v.status.size()) + " entries for " +
                                   std::to_string(v.candidates.size()) + " grasps");
                viewsHaveStatus = viewsHaveStatus && haveStatus;
                sp.viewStatus.push_back(st);
                d.views.push_back(std::move(v));
            });
        } else if (k == "files") {
            files = sc.dom();
        } else if (k == "counts") {
            sp.counts = spanOf(sc, [&] { counts = sc.dom(); });
        } else if (k == "review") {
            sp.hasReview = true;
            sp.review = spanOf(sc, [&] { d.review = sc.dom(); });
        } else {
            sc.skip();
        }
    });
    sc.end();

    try {
        for (const char* key :
             {"format", "version", "id", "name", "source", "sha256", "resume_key", "gripper"})
            if (!head.contains(key))
                sc.failKey(key, "is missing");
        if (head["format"] != kLabelsFormat)
            throw IoError(where + ": not a GraspForge label file (format \"" +
                          head["format"].get<std::string>() + "\")");
        d.summary.format = head["format"];
        d.summary.version = head["version"];
        if (!isReadableVersion(d.summary.version))
            throw IoError(where + ": label file version \"" + d.summary.version +
                          "\" is not one this build reads (2.0, 2.1)");
        d.summary.identity.id = head["id"];
        d.summary.identity.name = head["name"];
        d.summary.identity.source = head["source"];
        d.summary.identity.sha256 = head["sha256"];
        d.summary.identity.resumeKey = head["resume_key"];
        d.summary.identity.gripper = head["gripper"];
        if (counts.is_null())
            sc.failKey("counts", "is missing");
        d.summary.counts = detail::countsFromJson(counts);
        if (files.is_null())
            sc.failKey("files", "is missing");
        d.summary.files = detail::filesFromJson(files, where);
    } catch (const IoError&) {
        throw;
    } catch (const std::exception& e) {
        throw IoError(where + ": malformed label file (" + e.what() + ")");
    }
    if (!haveCandidates)
        sc.failKey("candidates", "is missing");
    if (!haveViews)
        sc.failKey("views", "is missing");
    if (d.object.is_null())
        sc.failKey("object", "is missing");
    auto sized = [&](const char* key, bool have, std::size_t got) {
        if (!have)
            sc.failKey(std::string("candidates.") + key, "is missing");
        if (got != n)
            sc.failKey(std::string("candidates.") + key, "has " + std::to_string(got) +
                                                             " entries, \"count\" says " +
                                                             std::to_string(n));
    };
    sized("id", hasId, ids.size());
    sized("free_approaches", hasFree, freeApproaches.size());
    sized("status", statusSeen, status.size());
    sized("reviewed", reviewedSeen, reviewed.size());
    if (hasWidth || hasMode) {
        sized("width", hasWidth, width.size());
        sized("mode", hasMode, mode.size());
    }
    for (const auto& [name, col] : metrics)
        sized(("metrics." + name).c_str(), true, col.size());
    d.candidates.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
        GraspCandidate& g = d.candidates[i];
        g.id = ids[i];
        if (hasWidth) {
            g.width = width[i];
            g.mode = std::move(mode[i]);
        }
        g.freeApproaches = std::move(freeApproaches[i]);
        for (const auto& [name, col] : metrics)
            g.metrics.emplace_hint(g.metrics.end(), name, col[i]);
        g.status = std::move(status[i]);
    }
    d.reviewed = std::move(reviewed);
    for (std::size_t v = 0; v < d.views.size(); ++v)
        for (int row : d.views[v].candidates)
            if (row < -1 || row >= int(n))
                sc.failKey("views[" + std::to_string(v) + "].grasps.candidate",
                           "names row " + std::to_string(row) + " of " + std::to_string(n) +
                               " candidates");
    // A file without every status the writer writes (version 2.0) is rewritten whole.
    sp.spliceable = viewsHaveStatus && sp.counts.end > sp.counts.begin;
    sp.size = bytes.size();
    sp.hash = std::hash<std::string_view>()(bytes);
    if (out)
        *out = std::move(sp);
    return d;
}

namespace {

/// A value as JsonOut writes it `depth` containers deep: standalone, then every line break
/// (never inside a string: JsonOut escapes them) followed by the enclosing indentation.
template <class F> std::string valueAt(int indent, int depth, F&& write) {
    std::string s;
    {
        detail::JsonOut jo([&](std::string_view b) { s += b; }, indent);
        write(jo);
        jo.flush();
    }
    if (indent < 0 || depth == 0)
        return s;
    const std::string pad(std::size_t(indent) * std::size_t(depth), ' ');
    std::string o;
    o.reserve(s.size() + s.size() / 4);
    for (char c : s) {
        o += c;
        if (c == '\n')
            o += pad;
    }
    return o;
}

std::string stringsAt(int indent, int depth, const std::vector<std::string>& v) {
    return valueAt(indent, depth, [&](detail::JsonOut& jo) {
        jo.beginArray();
        for (const auto& s : v)
            jo.value(s);
        jo.endArray();
    });
}

} // namespace

std::string spliceJsonLabels(std::string_view bytes, const LabelEditSpans& sp, const LabelData& d,
                             int indent, LabelEditSpans* after) {
    if (!sp.spliceable || sp.views() != d.views.size() ||
        (sp.hasReview && !(d.review.is_array() && !d.review.empty())))
        throw WriteError("label file cannot be edited in place"); // a history is never emptied
    LabelEditSpans next = sp;
    struct Edit {
        std::size_t begin, end;
        std::string text;
        LabelEditSpans::Span* span; ///< where the new value's range goes
        std::size_t valueAt = 0;    ///< where in `text` the value starts
    };
    std::vector<Edit> edits;
    std::string version(1, '"');
    version.append(kDatasetVersion);
    version += '"';
    edits.push_back({sp.version.begin, sp.version.end, std::move(version), &next.version});
    std::vector<std::string> status;
    status.reserve(d.candidates.size());
    for (const auto& c : d.candidates)
        status.push_back(c.status);
    edits.push_back(
        {sp.status.begin, sp.status.end, stringsAt(indent, sp.status.depth, status), &next.status});
    edits.push_back({sp.reviewed.begin, sp.reviewed.end,
                     valueAt(indent, sp.reviewed.depth,
                             [&](detail::JsonOut& jo) {
                                 jo.beginArray();
                                 for (char r : d.reviewed)
                                     jo.value(r != 0);
                                 jo.endArray();
                             }),
                     &next.reviewed});
    for (std::size_t v = 0; v < d.views.size(); ++v) {
        std::vector<std::string> vs;
        vs.reserve(d.views[v].candidates.size());
        for (int row : d.views[v].candidates)
            vs.push_back(row >= 0 && std::size_t(row) < status.size() ? status[std::size_t(row)]
                                                                      : std::string("kept"));
        const auto& s = sp.viewStatus[v];
        edits.push_back({s.begin, s.end, stringsAt(indent, s.depth, vs), &next.viewStatus[v]});
    }
    const json countsJ = detail::countsJson(d.summary.counts);
    edits.push_back(
        {sp.counts.begin, sp.counts.end,
         valueAt(indent, sp.counts.depth, [&](detail::JsonOut& jo) { jo.value(countsJ); }),
         &next.counts});
    if (sp.hasReview) {
        edits.push_back(
            {sp.review.begin, sp.review.end,
             valueAt(indent, sp.review.depth, [&](detail::JsonOut& jo) { jo.value(d.review); }),
             &next.review});
    } else if (d.review.is_array() && !d.review.empty()) {
        // The writer writes the history right after the counts, and only when it has entries.
        std::string t = ",";
        if (indent >= 0)
            t += "\n" + std::string(std::size_t(indent) * std::size_t(sp.counts.depth), ' ');
        t += indent >= 0 ? "\"review\": " : "\"review\":";
        const std::size_t at = t.size();
        t += valueAt(indent, sp.counts.depth, [&](detail::JsonOut& jo) { jo.value(d.review); });
        next.hasReview = true;
        next.review.depth = sp.counts.depth;
        edits.push_back({sp.counts.end, sp.counts.end, std::move(t), &next.review, at});
    }
    std::sort(edits.begin(), edits.end(),
              [](const Edit& a, const Edit& b) { return a.begin < b.begin; });
    std::size_t size = bytes.size();
    for (const auto& e : edits)
        size += e.text.size() - (e.end - e.begin);
    std::string out;
    out.reserve(size);
    std::size_t at = 0;
    for (const auto& e : edits) {
        if (e.begin < at || e.end > bytes.size())
            throw WriteError("label file edits overlap");
        out.append(bytes.substr(at, e.begin - at));
        e.span->begin = out.size() + e.valueAt;
        out += e.text;
        e.span->end = out.size();
        at = e.end;
    }
    out.append(bytes.substr(at));
    if (after) {
        next.size = out.size();
        next.hash = std::hash<std::string_view>()(out);
        *after = std::move(next);
    }
    return out;
}

} // namespace gf
