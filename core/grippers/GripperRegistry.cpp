#include "core/common/Error.h"
#include "core/grippers/Gripper.h"
#include "core/grippers/ParallelJawGripper.h"
#include "core/grippers/ThreeFingerGripper.h"
#include "core/grippers/VacuumGripper.h"
#include "core/options/Options.h"

#include <cmath>
#include <limits>
#include <mutex>
#include <utility>

namespace gf {
namespace {

using Factory = std::function<std::unique_ptr<Gripper>()>;

struct Entry {
    std::string name;
    Factory make;
    std::unique_ptr<const Gripper> instance; ///< what findGripper hands out; never destroyed
};

struct Registry {
    std::mutex mutex;
    std::vector<std::unique_ptr<Entry>> entries; ///< stable addresses: entries are never erased

    // The built-in grippers, listed explicitly (no static self-registration, so linking the core
    // as a static library can never drop one). Their names are gripper.type's choices in
    // core/options/Options.def; registerGripper() adds a run-time gripper's name to them.
    Registry() {
        const Factory builtins[] = {
            [] { return std::make_unique<ParallelJawGripper>(); },
            [] { return std::make_unique<VacuumGripper>(); },
            [] { return std::make_unique<ThreeFingerGripper>(); },
        };
        for (const Factory& make : builtins) {
            auto e = std::make_unique<Entry>();
            e->instance = make();
            e->name = e->instance->name();
            e->make = make;
            entries.push_back(std::move(e));
        }
    }
};

Registry& registry() {
    static Registry r;
    return r;
}

const Entry* findEntry(const std::string& type) {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    for (const auto& e : r.entries)
        if (e->name == type)
            return e.get();
    return nullptr;
}

bool isIdentifier(const std::string& s) {
    if (s.empty())
        return false;
    for (char ch : s)
        if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_'))
            return false;
    return true;
}

} // namespace

double Gripper::columnValue(const GraspCandidate&, const std::string&) const {
    return std::numeric_limits<double>::quiet_NaN();
}

const Gripper* findGripper(const std::string& type) {
    const Entry* e = findEntry(type);
    return e ? e->instance.get() : nullptr;
}

std::unique_ptr<Gripper> makeGripper(const std::string& type) {
    const Entry* e = findEntry(type);
    return e ? e->make() : nullptr;
}

std::vector<std::string> gripperTypes() {
    Registry& r = registry();
    const std::lock_guard<std::mutex> lock(r.mutex);
    std::vector<std::string> out;
    for (const auto& e : r.entries)
        out.push_back(e->name);
    return out;
}

void registerGripper(std::function<std::unique_ptr<Gripper>()> make) {
    if (!make)
        throw Error("registerGripper: no factory given");
    auto e = std::make_unique<Entry>();
    e->instance = make();
    if (!e->instance)
        throw Error("registerGripper: the factory returned no gripper");
    e->name = e->instance->name();
    if (!isIdentifier(e->name))
        throw Error("registerGripper: gripper name \"" + e->name +
                    "\" is not an identifier (lower-case letters, digits, _)");
    e->make = std::move(make);
    const std::string name = e->name;
    Registry& r = registry();
    {
        const std::lock_guard<std::mutex> lock(r.mutex);
        for (const auto& other : r.entries)
            if (other->name == e->name)
                throw Error("registerGripper: a gripper named \"" + e->name +
                            "\" is already registered");
        r.entries.push_back(std::move(e));
    }
    addOptionChoice("gripper.type", name);
}

} // namespace gf
