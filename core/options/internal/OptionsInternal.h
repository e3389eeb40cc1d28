// Helpers shared by Options.cpp (the table and what derives from it) and ConfigLoader.cpp
// (reading configs and reporting their problems).
#pragma once

#include "core/options/Options.h"

#include <string>
#include <vector>

namespace gf::detail {

/// nullptr when `key` is not a group.
const OptionGroup* findGroup(const std::string& key);
/// Every option and group key (the candidates of "did you mean").
const std::vector<std::string>& allKeys();
/// The candidate closest to `key` by edit distance (full key or last component), or "" when none
/// is close (at most max(2, length / 3) edits) or `key` is much longer than every candidate (a
/// 1 MB key is not compared character by character with each of them).
std::string closest(const std::string& key, const std::vector<std::string>& candidates);
/// A JSON value for a message: at most ~100 characters, never deeper than three levels.
std::string describeJson(const nlohmann::json& v);
std::string fmtNumber(double v);
std::string joinChoices(const std::vector<std::string>& c);
/// What is wrong with `value` for `spec` ("" when it is valid). `shown` is the value as the
/// message quotes it (its source text, or describeJson(value)).
std::string checkValue(const OptionSpec& spec, const nlohmann::json& value,
                       const std::string& shown);

} // namespace gf::detail
