// A JSON Schema checker for the subset of draft 2020-12 our schemas use: type (string or list),
// properties, required, additionalProperties (bool or schema), items, minItems, maxItems, enum,
// minimum, maximum, minLength, maxLength, uniqueItems, $ref to "#/$defs/...". Returns the
// problems found ("/objects/0/mesh/closed: expected boolean"); empty means valid.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace gftest {

class SchemaChecker {
public:
    explicit SchemaChecker(nlohmann::json schema) : root_(std::move(schema)) {}

    std::vector<std::string> check(const nlohmann::json& doc, std::size_t maxProblems = 20) {
        problems_.clear();
        max_ = maxProblems;
        visit(doc, root_, "");
        return problems_;
    }

private:
    static bool hasType(const nlohmann::json& v, const std::string& t) {
        if (t == "object")
            return v.is_object();
        if (t == "array")
            return v.is_array();
        if (t == "string")
            return v.is_string();
        if (t == "boolean")
            return v.is_boolean();
        if (t == "null")
            return v.is_null();
        if (t == "integer")
            return v.is_number_integer() ||
                   (v.is_number_float() && v.get<double>() == double(int64_t(v.get<double>())));
        if (t == "number")
            return v.is_number();
        return false;
    }

    void problem(const std::string& where, const std::string& what) {
        if (problems_.size() < max_)
            problems_.push_back((where.empty() ? "/" : where) + ": " + what);
    }

    const nlohmann::json& resolve(const nlohmann::json& s) const {
        if (s.is_object() && s.contains("$ref")) {
            const std::string ref = s["$ref"].get<std::string>();
            const std::string prefix = "#/$defs/";
            if (ref.rfind(prefix, 0) == 0)
                return root_["$defs"][ref.substr(prefix.size())];
        }
        return s;
    }

    void visit(const nlohmann::json& v, const nlohmann::json& schemaIn, const std::string& at) {
        if (problems_.size() >= max_)
            return;
        const nlohmann::json& s = resolve(schemaIn);
        if (s.is_boolean()) {
            if (!s.get<bool>())
                problem(at, "not allowed");
            return;
        }
        if (s.contains("type")) {
            bool ok = false;
            if (s["type"].is_array()) {
                for (const auto& t : s["type"])
                    ok = ok || hasType(v, t.get<std::string>());
            } else {
                ok = hasType(v, s["type"].get<std::string>());
            }
            if (!ok) {
                problem(at, "expected " + s["type"].dump() + ", got " + v.dump().substr(0, 40));
                return;
            }
        }
        if (s.contains("enum")) {
            bool ok = false;
            for (const auto& e : s["enum"])
                ok = ok || e == v;
            if (!ok)
                problem(at, "value " + v.dump() + " not in " + s["enum"].dump());
        }
        if (v.is_number()) {
            if (s.contains("minimum") && v.get<double>() < s["minimum"].get<double>())
                problem(at, "below minimum " + s["minimum"].dump());
            if (s.contains("maximum") && v.get<double>() > s["maximum"].get<double>())
                problem(at, "above maximum " + s["maximum"].dump());
        }
        if (v.is_string()) {
            const auto n = v.get<std::string>().size();
            if (s.contains("minLength") && n < s["minLength"].get<std::size_t>())
                problem(at, "string too short");
            if (s.contains("maxLength") && n > s["maxLength"].get<std::size_t>())
                problem(at, "string too long");
        }
        if (v.is_array()) {
            if (s.contains("minItems") && v.size() < s["minItems"].get<std::size_t>())
                problem(at, "fewer than " + s["minItems"].dump() + " items");
            if (s.contains("maxItems") && v.size() > s["maxItems"].get<std::size_t>())
                problem(at, "more than " + s["maxItems"].dump() + " items");
            if (s.value("uniqueItems", false))
                for (std::size_t i = 0; i < v.size(); ++i)
                    for (std::size_t j = i + 1; j < v.size(); ++j)
                        if (v[i] == v[j])
                            problem(at, "duplicate items");
            if (s.contains("items"))
                for (std::size_t i = 0; i < v.size(); ++i)
                    visit(v[i], s["items"], at + "/" + std::to_string(i));
        }
        if (v.is_object()) {
            if (s.contains("required"))
                for (const auto& r : s["required"])
                    if (!v.contains(r.get<std::string>()))
                        problem(at, "missing required \"" + r.get<std::string>() + "\"");
            const nlohmann::json props = s.value("properties", nlohmann::json::object());
            for (auto it = v.begin(); it != v.end(); ++it) {
                const std::string child = at + "/" + it.key();
                if (props.contains(it.key())) {
                    visit(it.value(), props[it.key()], child);
                } else if (s.contains("additionalProperties")) {
                    const auto& ap = s["additionalProperties"];
                    if (ap.is_boolean() && !ap.get<bool>())
                        problem(child, "unexpected key");
                    else if (ap.is_object())
                        visit(it.value(), ap, child);
                }
            }
        }
    }

    nlohmann::json root_;
    std::vector<std::string> problems_;
    std::size_t max_ = 20;
};

} // namespace gftest
