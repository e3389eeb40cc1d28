// The typed configuration, generated from Options.def. Members mirror the dotted keys:
// cfg.gripper.parallel_jaw.max_width is "gripper.parallel_jaw.max_width". Defaults are the
// declared defaults, so a default-constructed Config is the documented default configuration.
#pragma once

#include <string>
#include <vector>

namespace gf {

namespace detail {
std::vector<std::string> splitList(const char* commaSeparated);
}

struct Config {
#define GF_GROUP_BEGIN(path, member, title) struct member##_t {
#define GF_GROUP_END(member)                                                                       \
    bool operator==(const member##_t&) const = default;                                            \
    }                                                                                              \
    member;
#define GF_NUM(path, member, stage, type, def, lo, hi, unit, desc) type member = def;
#define GF_BOOL(path, member, stage, def, desc) bool member = def;
#define GF_ENUM(path, member, stage, def, choices, desc) std::string member = def;
#define GF_LIST(path, member, stage, def, choices, desc)                                           \
    std::vector<std::string> member = detail::splitList(def);
#include "core/options/Options.def"
#undef GF_GROUP_BEGIN
#undef GF_GROUP_END
#undef GF_NUM
#undef GF_BOOL
#undef GF_ENUM
#undef GF_LIST

    bool operator==(const Config&) const = default;
};

} // namespace gf
