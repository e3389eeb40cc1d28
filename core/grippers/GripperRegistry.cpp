#include "core/grippers/Gripper.h"
#include "core/grippers/ParallelJawGripper.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/grippers/VacuumGripper.h"

#include <functional>
#include <utility>

namespace gf {
namespace {

using Factory = std::function<std::unique_ptr<Gripper>()>;

// The one list of grippers. Explicit (no static self-registration) so that linking the core as a
// static library can never drop a gripper silently.
const std::vector<std::pair<std::string, Factory>>& registry() {
    static const std::vector<std::pair<std::string, Factory>> r = {
        {"parallel_jaw", [] { return std::make_unique<ParallelJawGripper>(); }},
        {"vacuum", [] { return std::make_unique<VacuumGripper>(); }},
        {"three_finger", [] { return std::make_unique<ThreeFingerGripper>(); }},
    };
    return r;
}

} // namespace

std::unique_ptr<Gripper> makeGripper(const std::string& type) {
    for (const auto& [name, make] : registry())
        if (name == type)
            return make();
    return nullptr;
}

std::vector<std::string> gripperTypes() {
    std::vector<std::string> out;
    for (const auto& entry : registry())
        out.push_back(entry.first);
    return out;
}

} // namespace gf
