// A streaming JSON writer: values go straight into a buffer that is handed to a sink whenever it
// grows past a threshold, so a document of any size is written with a few hundred kilobytes of
// memory and no DOM. Numbers print in their shortest round-trip form (std::to_chars), NaN and
// infinities as null; strings must be UTF-8 (displayUtf8 is applied to anything that is not).
// `indent` < 0 writes compact JSON, otherwise one element per line indented by that many spaces.
#pragma once

#include "core/dataset/Names.h"

#include <nlohmann/json.hpp>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <functional>
#include <string>
#include <string_view>
#include <vector>

namespace gf::detail {

class JsonOut {
public:
    using Sink = std::function<void(std::string_view)>;
    explicit JsonOut(Sink sink, int indent = -1) : sink_(std::move(sink)), indent_(indent) {
        buf_.reserve(kFlush + 4096);
    }
    ~JsonOut() = default;

    JsonOut& beginObject() { return open('{'); }
    JsonOut& endObject() { return close('}'); }
    JsonOut& beginArray() { return open('['); }
    JsonOut& endArray() { return close(']'); }
    /// A key inside an object; the next call writes its value.
    JsonOut& key(std::string_view k) {
        separate();
        writeString(k);
        buf_ += indent_ >= 0 ? ": " : ":";
        afterKey_ = true;
        return *this;
    }
    JsonOut& value(double v) {
        separate();
        if (!std::isfinite(v)) {
            buf_ += "null";
        } else {
            if (v == 0)
                v = 0; // no "-0"
            char tmp[32];
            auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
            buf_.append(tmp, r.ptr);
        }
        return done();
    }
    JsonOut& value(long long v) {
        separate();
        char tmp[24];
        auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
        buf_.append(tmp, r.ptr);
        return done();
    }
    JsonOut& value(int v) { return value((long long)v); }
    JsonOut& value(long v) { return value((long long)v); }
    JsonOut& value(std::size_t v) { return value((long long)v); }
    JsonOut& value(bool v) {
        separate();
        buf_ += v ? "true" : "false";
        return done();
    }
    JsonOut& value(std::string_view s) {
        separate();
        writeString(s);
        return done();
    }
    JsonOut& value(const char* s) { return value(std::string_view(s)); }
    JsonOut& value(const std::string& s) { return value(std::string_view(s)); }
    JsonOut& null() {
        separate();
        buf_ += "null";
        return done();
    }
    /// A value from a (small) DOM, e.g. the config or one object record; an ordered_json keeps
    /// its keys in the order they were read (a manifest rewritten by the review).
    JsonOut& value(const nlohmann::json& j) { return dom(j); }
    JsonOut& value(const nlohmann::ordered_json& j) { return dom(j); }
    template <class T> JsonOut& field(std::string_view k, const T& v) {
        key(k);
        return value(v);
    }
    /// Hand everything buffered to the sink.
    void flush() {
        if (!buf_.empty()) {
            sink_(buf_);
            buf_.clear();
        }
    }
    /// Finish the document: a trailing newline, then flush.
    void finish() {
        buf_ += '\n';
        flush();
    }

private:
    template <class J> JsonOut& dom(const J& j) {
        switch (j.type()) {
        case J::value_t::object:
            beginObject();
            for (auto it = j.begin(); it != j.end(); ++it) {
                key(it.key());
                value(it.value());
            }
            return endObject();
        case J::value_t::array:
            beginArray();
            for (const auto& e : j)
                value(e);
            return endArray();
        case J::value_t::string:
            return value(std::string_view(j.template get_ref<const std::string&>()));
        case J::value_t::boolean:
            return value(j.template get<bool>());
        case J::value_t::number_integer:
            return value(j.template get<long long>());
        case J::value_t::number_unsigned:
            return value((long long)j.template get<unsigned long long>());
        case J::value_t::number_float:
            return value(j.template get<double>());
        default:
            return null();
        }
    }

    static constexpr std::size_t kFlush = 1 << 18;

    struct Level {
        bool empty = true;
    };

    JsonOut& open(char c) {
        separate();
        buf_ += c;
        levels_.push_back({});
        return *this;
    }
    JsonOut& close(char c) {
        const bool empty = levels_.back().empty;
        levels_.pop_back();
        if (indent_ >= 0 && !empty)
            newline();
        buf_ += c;
        return done();
    }
    void newline() {
        buf_ += '\n';
        buf_.append(std::size_t(indent_) * levels_.size(), ' ');
    }
    /// Before a value or key: a comma and indentation unless it follows a key.
    void separate() {
        if (afterKey_) {
            afterKey_ = false;
            return;
        }
        if (levels_.empty())
            return;
        if (!levels_.back().empty)
            buf_ += ',';
        levels_.back().empty = false;
        if (indent_ >= 0)
            newline();
    }
    JsonOut& done() {
        if (buf_.size() >= kFlush)
            flush();
        return *this;
    }
    void writeString(std::string_view s) {
        if (!isValidUtf8(s)) {
            writeString(displayUtf8(s));
            return;
        }
        static const char* kHex = "0123456789abcdef";
        buf_ += '"';
        for (char ch : s) {
            const unsigned char c = (unsigned char)ch;
            switch (c) {
            case '"':
                buf_ += "\\\"";
                break;
            case '\\':
                buf_ += "\\\\";
                break;
            case '\n':
                buf_ += "\\n";
                break;
            case '\t':
                buf_ += "\\t";
                break;
            case '\r':
                buf_ += "\\r";
                break;
            case '\b':
                buf_ += "\\b";
                break;
            case '\f':
                buf_ += "\\f";
                break;
            default:
                if (c < 0x20) {
                    buf_ += "\\u00";
                    buf_ += kHex[c >> 4];
                    buf_ += kHex[c & 15];
                } else {
                    buf_ += ch;
                }
            }
        }
        buf_ += '"';
    }

    Sink sink_;
    int indent_ = -1;
    std::string buf_;
    std::vector<Level> levels_;
    bool afterKey_ = false;
};

} // namespace gf::detail
