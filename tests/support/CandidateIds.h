// Checks of the content-derived candidate ids shared by the gripper tests.
#pragma once

#include "core/grasp/Candidate.h"

#include <QtTest>

#include <algorithm>
#include <set>
#include <vector>

namespace gftest {

/// The kept candidates' ids are distinct and in [0, 2^53), and the list is in canonical order
/// (the contacts' sample indices never decrease lexicographically).
inline void checkIdsAndOrder(const gf::SelectionResult& r) {
    std::set<gf::CandidateId> seen;
    for (std::size_t i = 0; i < r.candidates.size(); ++i) {
        const gf::GraspCandidate& c = r.candidates[i];
        QVERIFY2(c.id >= 0 && c.id <= gf::kMaxCandidateId, qPrintable(QString::number(c.id)));
        QVERIFY2(seen.insert(c.id).second, "two candidates share an id");
        if (i > 0)
            QVERIFY(!std::lexicographical_compare(c.samples.begin(), c.samples.end(),
                                                  r.candidates[i - 1].samples.begin(),
                                                  r.candidates[i - 1].samples.end()));
    }
}

} // namespace gftest
