// The stages of one object's pipeline (core/pipeline/ObjectSession.h) and which stages each one
// reads. Every option in Options.def names the stage it feeds; a stage's cache key covers its own
// options and those of every stage upstream of it, so no option can be left out of a key.
//
//   prepare ─┬─ sample ── select ──┬─ evaluate ──┐
//            ├─ collision ─────────┘             ├─ label ── export
//            └─ cameras ── render ───────────────┘
#pragma once

#include <string_view>

namespace gf {

enum class Stage : int {
    Prepare,   ///< load, clean, orient, mass properties, curvature, ray scene, object seed
    Sample,    ///< surface samples
    Select,    ///< the gripper's filters, early stop and cap
    Collision, ///< the physics collision model (hull or decomposition)
    Evaluate,  ///< metrics of the kept candidates (physics trials among them)
    Cameras,   ///< camera poses
    Render,    ///< depth images and noise
    Label,     ///< visibility and the grasps of each view
    Export     ///< files and dataset.json (not cached by the session)
};
inline constexpr int kStageCount = 9;

using StageMask = unsigned;
constexpr StageMask stageBit(Stage s) {
    return 1u << unsigned(s);
}

constexpr const char* stageName(Stage s) {
    constexpr const char* names[kStageCount] = {"prepare",   "sample",   "select",
                                                "collision", "evaluate", "cameras",
                                                "render",    "label",    "export"};
    return names[int(s)];
}

/// The stages `s` reads directly.
constexpr StageMask stageInputs(Stage s) {
    switch (s) {
    case Stage::Prepare:
        return 0;
    case Stage::Sample:
    case Stage::Collision:
    case Stage::Cameras:
        return stageBit(Stage::Prepare);
    case Stage::Select:
        return stageBit(Stage::Sample);
    case Stage::Evaluate:
        return stageBit(Stage::Select) | stageBit(Stage::Collision);
    case Stage::Render:
        return stageBit(Stage::Cameras);
    case Stage::Label:
        return stageBit(Stage::Render) | stageBit(Stage::Evaluate);
    case Stage::Export:
        return stageBit(Stage::Label);
    }
    return 0;
}

/// `s` and every stage it depends on, directly or not.
constexpr StageMask stageUpstream(Stage s) {
    StageMask m = stageBit(s);
    for (int i = 0; i < kStageCount; ++i)
        if (stageInputs(s) & stageBit(Stage(i)))
            m |= stageUpstream(Stage(i));
    return m;
}

/// The stages that recompute when an option tagged with `tags` changes: the tagged stages and
/// every stage downstream of them.
constexpr StageMask stageDownstream(StageMask tags) {
    StageMask m = 0;
    for (int i = 0; i < kStageCount; ++i)
        if (stageUpstream(Stage(i)) & tags)
            m |= stageBit(Stage(i));
    return m;
}

/// "select" -> Stage::Select; false for an unknown name.
constexpr bool parseStage(std::string_view name, Stage& out) {
    for (int i = 0; i < kStageCount; ++i)
        if (name == stageName(Stage(i))) {
            out = Stage(i);
            return true;
        }
    return false;
}

} // namespace gf
