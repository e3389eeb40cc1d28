// Candidate ids name grasps, not list positions: for every gripper, a recompute after a threshold
// change and back gives the same grasps the same ids, a grasp that survives a threshold change
// keeps its id (while the grasp at list position 0 changes), and ids are in [0, 2^53). The id
// hash is pinned to known values (a change would silently break every review tied to ids), and
// a collision is resolved deterministically in canonical order. Ids depend neither on the thread
// count nor on the order the samples are visited in.
#include "core/grippers/Gripper.h"
#include "core/grippers/internal/SelectionDriver.h"
#include "core/pipeline/ObjectSession.h"

// TBB before Qt: Qt's `emit` macro breaks tbb/profiling.h.
#include <tbb/task_arena.h>

#include <QtTest>

#include "support/CandidateIds.h"
#include "support/Fixtures.h"

#include <map>
#include <set>
#include <tuple>

using namespace gf;

namespace {

/// What a candidate is: its samples and its mode, plus where its contacts are (three-finger
/// contacts 2 and 3 are ray hits, so the samples alone do not name its plane).
using Content = std::tuple<std::vector<int>, std::string, double, double, double>;
Content contentOf(const GraspCandidate& c) {
    const Vec3 last = c.contacts.back();
    return {c.samples, c.mode, last.x(), last.y(), last.z()};
}

std::map<Content, CandidateId> idsByContent(const SelectionResult& r) {
    std::map<Content, CandidateId> m;
    for (const GraspCandidate& c : r.candidates)
        m[contentOf(c)] = c.id;
    return m;
}

/// The demo cube's selection under `cfg` in a session that lives across calls (as in the GUI).
std::shared_ptr<const SelectionResult> select(ObjectSession& s, const Config& cfg) {
    return s.filtered(cfg);
}

} // namespace

class TestCandidateIds : public QObject {
    Q_OBJECT

private slots:
    void idsFollowTheGraspAcrossThresholdChanges_data() {
        QTest::addColumn<QString>("gripper");
        QTest::addColumn<QString>("object");
        for (const char* g : {"parallel_jaw", "vacuum", "three_finger"})
            for (const char* o : {"cube", "cylinder"})
                QTest::newRow((std::string(g) + "/" + o).c_str()) << g << o;
    }

    void idsFollowTheGraspAcrossThresholdChanges() {
        QFETCH(QString, gripper);
        QFETCH(QString, object);
        Config base;
        base.gripper.type = gripper.toStdString();
        base.selection.max_candidates = 60;
        base.sampling.count = 1500;
        Config changed = base; // a tighter threshold: fewer survivors, a different cap
        // The jaw's flat 2 cm pads already reject most pairs whose axis is tilted to the faces by
        // more than a few degrees (a tilted pad enters the face; 8 deg kept every grasp): 5 deg.
        if (gripper == "parallel_jaw")
            changed.gripper.parallel_jaw.max_axis_angle = 5;
        else if (gripper == "vacuum")
            changed.gripper.vacuum.cup_radius = 0.014;
        else // the cube's triples pass any aperture that admits them at all: a smaller cap
             // keeps a farthest-point subset of the same survivors instead
            changed.selection.max_candidates = 30;

        ObjectSource src;
        src.name = object.toStdString();
        src.builtin = object.toStdString();
        ObjectSession session(src);
        const auto first = select(session, base);
        const auto tight = select(session, changed);
        const auto back = select(session, base);
        QVERIFY(first != back); // recomputed, not served from the cache
        gftest::checkIdsAndOrder(*first);
        gftest::checkIdsAndOrder(*tight);
        QVERIFY(first->candidates.size() >= 10);

        // Back to the first thresholds: the same grasps with the same ids.
        QCOMPARE(back->candidates.size(), first->candidates.size());
        for (std::size_t i = 0; i < first->candidates.size(); ++i) {
            QCOMPARE(back->candidates[i].id, first->candidates[i].id);
            QVERIFY(contentOf(back->candidates[i]) == contentOf(first->candidates[i]));
        }
        // Every grasp in both results keeps its id; no id names two different grasps.
        const auto a = idsByContent(*first), b = idsByContent(*tight);
        std::map<CandidateId, Content> byId;
        for (const auto& [content, id] : a)
            byId[id] = content;
        int shared = 0;
        for (const auto& [content, id] : b) {
            if (a.count(content)) {
                ++shared;
                QCOMPARE(id, a.at(content));
            } else {
                QVERIFY2(!byId.count(id), "an id of the first run names another grasp");
            }
        }
        QVERIFY2(shared > 0, "no grasp survived the change: the test shows nothing");
        QVERIFY2(shared < int(a.size()), "the change kept every grasp: the test shows nothing");
        // The shared grasps moved in the list: ids that were list positions would have renamed
        // them (and given their old ids to other grasps).
        auto positions = [](const SelectionResult& r) {
            std::map<Content, std::size_t> m;
            for (std::size_t i = 0; i < r.candidates.size(); ++i)
                m[contentOf(r.candidates[i])] = i;
            return m;
        };
        const auto pa = positions(*first), pb = positions(*tight);
        int moved = 0;
        for (const auto& [content, i] : pb)
            moved += pa.count(content) && pa.at(content) != i ? 1 : 0;
        QVERIFY(moved > 0);
    }

    void restartGivesTheSameIds() {
        // A fresh session (a restart of the inspector, a re-export) with the same inputs.
        Config cfg;
        cfg.selection.max_candidates = 50;
        ObjectSource src;
        src.name = "sphere";
        src.builtin = "sphere";
        ObjectSession s1(src), s2(src);
        const auto a = s1.selection(cfg), b = s2.selection(cfg);
        QCOMPARE(a->candidates.size(), b->candidates.size());
        for (std::size_t i = 0; i < a->candidates.size(); ++i) {
            QCOMPARE(a->candidates[i].id, b->candidates[i].id);
            QVERIFY(a->candidates[i].metrics == b->candidates[i].metrics);
        }
    }

    void hashIsPinned() {
        // Known values: the ids of exported datasets depend on them.
        QCOMPARE(selection::candidateId("parallel_jaw", {{3, 17, -1}, 0}),
                 CandidateId(1261722531579889));
        QCOMPARE(selection::candidateId("vacuum", {{3, -1, -1}, 0}), CandidateId(8491225616970891));
        // Every part of the key counts.
        const selection::CandidateKey k{{3, 17, -1}, 0};
        std::set<CandidateId> ids = {selection::candidateId("parallel_jaw", k)};
        ids.insert(selection::candidateId("three_finger", k));
        ids.insert(selection::candidateId("parallel_jaw", {{17, 3, -1}, 0}));
        ids.insert(selection::candidateId("parallel_jaw", {{3, 17, -1}, 1}));
        ids.insert(selection::candidateId("parallel_jaw", {{3, 17, 0}, 0}));
        ids.insert(selection::candidateId("parallel_jaw", k, 1));
        QCOMPARE(int(ids.size()), 6);
        // 53 bits: exact in any JSON reader; spread over the whole range.
        CandidateId high = 0;
        for (int i = 0; i < 2000; ++i) {
            const CandidateId id = selection::candidateId("vacuum", {{i, -1, -1}, 0});
            QVERIFY(id >= 0 && id <= kMaxCandidateId);
            high = std::max(high, id);
        }
        QVERIFY(high > kMaxCandidateId / 2);
    }

    void idsDoNotDependOnThreadsOrVisitingOrder_data() {
        QTest::addColumn<QString>("gripper");
        for (const char* g : {"parallel_jaw", "vacuum", "three_finger"})
            QTest::newRow(g) << g;
    }

    void idsDoNotDependOnThreadsOrVisitingOrder() {
        // Every survivor kept (no cap, no early stop): the selection seed only changes the order
        // the samples are visited in and the thread count only how chunks are scheduled, so the
        // same grasps must come out with the same ids, in the same (canonical) order.
        QFETCH(QString, gripper);
        Config cfg;
        cfg.gripper.type = gripper.toStdString();
        cfg.selection.max_candidates = 0;
        cfg.selection.early_stop = 0;
        const gftest::Object o = gftest::makeObject(builtinMesh("cube"), 600, 2);
        const Gripper* g = findGripper(cfg.gripper.type);
        QVERIFY(g);
        auto run = [&](std::uint64_t seed) {
            return g->select(SelectionInput{*o.mesh, *o.scene, o.samples, cfg, seed, false},
                             noTask());
        };
        const SelectionResult a = run(1);
        SelectionResult single, reseeded;
        tbb::task_arena one(1);
        one.execute([&] { single = run(1); });
        reseeded = run(987654321);
        QVERIFY(a.candidates.size() >= 10);
        gftest::checkIdsAndOrder(a);
        for (const SelectionResult* r : {&single, &reseeded}) {
            QCOMPARE(r->candidates.size(), a.candidates.size());
            for (std::size_t i = 0; i < a.candidates.size(); ++i) {
                QCOMPARE(r->candidates[i].id, a.candidates[i].id);
                QVERIFY(contentOf(r->candidates[i]) == contentOf(a.candidates[i]));
            }
        }
        // An id is a function of the grasp alone: without a collision it is the hash of the
        // grasp's own key, whatever else was selected (the parallel jaw's variant is its mode,
        // the cup has none; the three-finger plane is not on the candidate).
        if (gripper != "three_finger")
            for (const GraspCandidate& c : a.candidates) {
                selection::CandidateKey k{{c.samples[0], -1, -1}, 0};
                if (c.samples.size() > 1)
                    k.samples[1] = c.samples[1];
                if (c.mode == "expand")
                    k.variant = 1;
                QCOMPARE(c.id, selection::candidateId(cfg.gripper.type, k));
            }
    }

    void collisionsResolveInCanonicalOrder() {
        // A hash that collides on purpose: every key's first attempt gives 7.
        const auto idOf = [](const selection::CandidateKey& k, int attempt) -> CandidateId {
            return attempt == 0 ? 7 : 100 * k.samples[0] + attempt;
        };
        std::vector<selection::CandidateKey> keys = {
            {{1, -1, -1}, 0}, {{2, -1, -1}, 0}, {{3, -1, -1}, 0}};
        QCOMPARE(selection::assignCandidateIds(keys, idOf),
                 (std::vector<CandidateId>{7, 201, 301}));
        // A later key whose own first attempt is taken by an earlier key's retry moves on too.
        const auto chain = [](const selection::CandidateKey& k, int attempt) -> CandidateId {
            return k.samples[0] + attempt;
        };
        keys = {{{1, -1, -1}, 0}, {{1, 5, -1}, 0}, {{2, -1, -1}, 0}};
        QCOMPARE(selection::assignCandidateIds(keys, chain), (std::vector<CandidateId>{1, 2, 3}));
        // Deterministic: the same keys, the same ids.
        QCOMPARE(selection::assignCandidateIds(keys, chain),
                 selection::assignCandidateIds(keys, chain));
    }
};

QTEST_APPLESS_MAIN(TestCandidateIds)
#include "test_candidate_ids.moc"
