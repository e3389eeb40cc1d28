// The rounded, columnar form of an object's candidates and of one view's grasps, shared by the
// JSON and HDF5 label writers so that both formats hold exactly the same values.
#pragma once

#include "core/common/Error.h"
#include "core/dataset/LabelFile.h"
#include "core/dataset/Records.h"
#include "core/grasp/Candidate.h"
#include "core/grippers/Gripper.h"
#include "core/render/Visibility.h"

#include <map>
#include <set>
#include <string>
#include <vector>

namespace gf::detail {

/// The registered gripper an object's labels are for; throws for an unknown name.
inline const Gripper& labelGripper(const std::string& gripper) {
    const Gripper* g = findGripper(gripper);
    if (!g)
        throw Error("unknown gripper type \"" + gripper + "\"");
    return *g;
}

inline int contactsPerGrasp(const std::string& gripper, const std::vector<GraspCandidate>& c) {
    if (!c.empty())
        return int(c.front().contacts.size());
    return labelGripper(gripper).contactCount();
}

struct CandidateColumns {
    std::size_t n = 0;
    int c = 2;                     ///< contacts per grasp
    std::vector<CandidateId> id;   ///< n
    std::vector<double> contacts;  ///< n * c * 3
    std::vector<double> normals;   ///< n * c * 3
    std::vector<double> center;    ///< n * 3
    std::vector<double> axis;      ///< n * 3
    std::vector<double> approach;  ///< n * 3
    std::vector<double> transform; ///< n * 16, row-major T_object_gripper
    bool hasWidth = false;         ///< parallel jaw: width and mode
    std::vector<double> width;
    std::vector<std::string> mode;
    std::vector<std::vector<int>> freeApproaches;
    std::map<std::string, std::vector<double>> metrics; ///< NaN where a candidate has none
    bool hasTrials = false;
    std::vector<std::vector<TrialOutcome>> trials; ///< rounded
    std::vector<std::string> status;
    std::vector<char> reviewed;
};

inline CandidateColumns candidateColumns(const std::string& gripper,
                                         const std::vector<GraspCandidate>& cands,
                                         const LabelExtras& extras = {}) {
    using namespace quantum;
    const Gripper& hand = labelGripper(gripper);
    CandidateColumns k;
    k.n = cands.size();
    k.c = contactsPerGrasp(gripper, cands);
    std::set<std::string> metricNames;
    for (const auto& c : cands) {
        for (const auto& [name, v] : c.metrics)
            metricNames.insert(name);
        k.hasWidth = k.hasWidth || !c.mode.empty();
        k.hasTrials = k.hasTrials || !c.trials.empty();
    }
    for (const auto& name : metricNames)
        k.metrics[name].reserve(k.n);
    auto push3 = [](std::vector<double>& out, const Vec3& v, double q) {
        out.push_back(roundTo(v.x(), q));
        out.push_back(roundTo(v.y(), q));
        out.push_back(roundTo(v.z(), q));
    };
    for (std::size_t ci = 0; ci < cands.size(); ++ci) {
        const GraspCandidate& c = cands[ci];
        k.id.push_back(c.id);
        for (int i = 0; i < k.c; ++i) {
            const Vec3 p = std::size_t(i) < c.contacts.size() ? c.contacts[std::size_t(i)]
                                                              : Vec3(Vec3::Constant(NAN));
            const Vec3 nrm = std::size_t(i) < c.normals.size() ? c.normals[std::size_t(i)]
                                                               : Vec3(Vec3::Constant(NAN));
            push3(k.contacts, p, kPosition);
            push3(k.normals, nrm, kUnit);
        }
        push3(k.center, c.center, kPosition);
        push3(k.axis, c.axis, kUnit);
        push3(k.approach, c.approach, kUnit);
        const Mat4 T =
            extras.T_object_gripper ? extras.T_object_gripper->at(ci) : Mat4(hand.pose(c).matrix());
        for (int r = 0; r < 4; ++r)
            for (int col = 0; col < 4; ++col)
                k.transform.push_back(roundTo(T(r, col), kMatrix));
        if (k.hasWidth) {
            k.width.push_back(roundTo(c.width, kPosition));
            k.mode.push_back(c.mode);
        }
        k.freeApproaches.push_back(c.freeApproaches);
        for (auto& [name, col] : k.metrics) {
            const auto it = c.metrics.find(name);
            col.push_back(it == c.metrics.end() ? NAN : roundSignificant(it->second));
        }
        if (k.hasTrials) {
            std::vector<TrialOutcome> t = c.trials;
            for (auto& o : t) {
                o.gravity = Vec3(roundTo(o.gravity.x(), kUnit), roundTo(o.gravity.y(), kUnit),
                                 roundTo(o.gravity.z(), kUnit));
                o.translation = roundTo(o.translation, kPosition);
                o.rotation = roundTo(o.rotation, kDegree);
            }
            k.trials.push_back(std::move(t));
        }
        k.status.push_back(c.status);
        k.reviewed.push_back(extras.reviewed && extras.reviewed->at(ci) ? 1 : 0);
    }
    return k;
}

struct ViewColumns {
    std::size_t g = 0;
    int c = 2;
    std::vector<int> candidate;      ///< g, each grasp's candidate row (its index in the columns)
    std::vector<std::string> status; ///< g: the candidate's status
    std::vector<double> pixels;      ///< g * c * 2
    std::vector<char> visible;       ///< g * c
};

/// The status of each candidate by row, for the views' grasps (which name candidate rows).
using StatusByRow = std::vector<std::string>;

inline StatusByRow statusByRow(const std::vector<GraspCandidate>& cands) {
    StatusByRow m;
    for (const auto& c : cands)
        m.push_back(c.status);
    return m;
}

inline ViewColumns viewColumns(int contacts, const std::vector<ViewGrasp>& grasps,
                               const StatusByRow& status) {
    ViewColumns v;
    v.g = grasps.size();
    v.c = contacts;
    for (const auto& g : grasps) {
        v.candidate.push_back(g.index);
        v.status.push_back(g.index >= 0 && std::size_t(g.index) < status.size()
                               ? status[std::size_t(g.index)]
                               : std::string("kept"));
        for (int i = 0; i < contacts; ++i) {
            const bool have = std::size_t(i) < g.pixels.size();
            v.pixels.push_back(have ? roundTo(g.pixels[std::size_t(i)].x(), quantum::kPixel) : NAN);
            v.pixels.push_back(have ? roundTo(g.pixels[std::size_t(i)].y(), quantum::kPixel) : NAN);
            v.visible.push_back(
                std::size_t(i) < g.visibility.size() && g.visibility[std::size_t(i)].visible() ? 1
                                                                                               : 0);
        }
    }
    return v;
}

inline std::vector<double> matrixRows(const Isometry& T) {
    std::vector<double> m;
    const Mat4 M = T.matrix();
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            m.push_back(roundTo(M(r, c), quantum::kMatrix));
    return m;
}

} // namespace gf::detail
