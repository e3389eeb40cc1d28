// physics_study: how simulated_success behaves (docs/PHYSICS.md). On the demo shapes and a few
// real scans (CGAL's data set, fit to 0.1 m), parallel-jaw candidates at the default config:
//
//  (a) sensitivity: mean simulated_success per object as one physics parameter moves away from
//      its default (pad radius, grip force, density, the two tolerances), with the outcome
//      breakdown (held / slipped / rotated / escaped / missed) of every row;
//  (b) agreement: Pearson and Spearman correlation of simulated_success with epsilon,
//      robust_force_closure and the lever arm (com_distance) over the candidates, the 2x2
//      agreement counts (simulated_success >= 0.5 vs force_closure / robust_force_closure >= 0.5)
//      and how many trials a quasi-static two-contact model predicts; (b') the same over the
//      candidates the trial tests as planned (see fairTest());
//  (c) disagreements: the candidates where the analytic metrics and the trials disagree most,
//      each direction with the gravity wrench against the grip's friction limits, and for a few
//      a recorded re-run (runTrial, recordEvery 10) of the failing (or holding) direction: where
//      the fingertips start against the collision pieces, the settle phase, then translation,
//      rotation, rotation axis against the grasp axis, each fingertip's gap to the mesh and how
//      far the contact slid over the pad;
//  (d) the fingertips against the geometry: whether a fingertip fits at its contact (mesh), how
//      far the trial moved it out to clear the collision model, whether it still starts inside
//      it, and grips that settle on a decomposition piece off the mesh, against the escaped /
//      missed outcomes;
//  (e) the rest detector: recorded trials (the whole hold simulated) against the early "held"
//      verdicts, and how long the settle phase lasted;
//  (f) the friction cones' orientation: how much epsilon moves when the linearised cones turn
//      about their normals, at 8 and 16 edges, and the documented orientation rule against the
//      earlier frame-fixed one (docs/METRICS.md).
// Numbers and their reading: docs/PHYSICS.md and docs/METRICS.md.
//
//   build/bench/physics_study [--candidates N] [--threads N] [--meshes a.off,b.off] [--only a,b]
//                             [--parts sensitivity,agreement,disagreements,rest,cones] [--explain
//                             N]
//                             [--show OBJECT:ID[:DIR],...] [--set KEY=VALUE]... [--extra]
#include "BenchUtil.h"
#include "core/grasp/Wrench.h"
#include "core/metrics/Metric.h"
#include "core/options/Options.h"
#include "core/physics/Physics.h"
#include "core/pipeline/ObjectSession.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <set>
#include <sstream>
#include <string>
#include <vector>

using namespace gf;
namespace fs = std::filesystem;
using gf::bench::cgalMesh;

namespace {

using Clock = std::chrono::steady_clock;

template <class F> void tbbParallelFor(std::size_t n, F f) {
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) { f(i); });
}

double secondsSince(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::vector<std::string> split(const std::string& s, char sep) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    std::string item;
    while (std::getline(ss, item, sep))
        if (!item.empty())
            out.push_back(item);
    return out;
}

// ---------------------------------------------------------------------------------------------
// Statistics

double pearson(const std::vector<double>& x, const std::vector<double>& y) {
    const std::size_t n = x.size();
    if (n < 3 || y.size() != n)
        return std::numeric_limits<double>::quiet_NaN();
    const double mx = std::accumulate(x.begin(), x.end(), 0.0) / double(n);
    const double my = std::accumulate(y.begin(), y.end(), 0.0) / double(n);
    double sxy = 0, sxx = 0, syy = 0;
    for (std::size_t i = 0; i < n; ++i) {
        sxy += (x[i] - mx) * (y[i] - my);
        sxx += (x[i] - mx) * (x[i] - mx);
        syy += (y[i] - my) * (y[i] - my);
    }
    if (!(sxx > 1e-30) || !(syy > 1e-30))
        return std::numeric_limits<double>::quiet_NaN(); // a constant series
    return sxy / std::sqrt(sxx * syy);
}

/// Ranks 1..n, ties get their average rank.
std::vector<double> ranks(const std::vector<double>& x) {
    std::vector<std::size_t> order(x.size());
    std::iota(order.begin(), order.end(), std::size_t(0));
    std::stable_sort(order.begin(), order.end(),
                     [&](std::size_t a, std::size_t b) { return x[a] < x[b]; });
    std::vector<double> r(x.size());
    for (std::size_t i = 0; i < order.size();) {
        std::size_t j = i;
        while (j + 1 < order.size() && x[order[j + 1]] == x[order[i]])
            ++j;
        const double avg = 0.5 * double(i + j) + 1.0;
        for (std::size_t k = i; k <= j; ++k)
            r[order[k]] = avg;
        i = j + 1;
    }
    return r;
}

double spearman(const std::vector<double>& x, const std::vector<double>& y) {
    return pearson(ranks(x), ranks(y));
}

std::string fmtCorr(double r) {
    if (std::isnan(r))
        return "const";
    char b[16];
    std::snprintf(b, sizeof b, "%+.2f", r);
    return b;
}

// ---------------------------------------------------------------------------------------------
// Objects

struct StudyObject {
    std::string name;
    ObjectSource source;
    double fit = 0;
    std::unique_ptr<ObjectSession> session;
    Config cfg; ///< the default config of this object (fit size, candidates, metrics)
    std::shared_ptr<const PreparedObject> prepared;
    std::shared_ptr<const CollisionModel> model;
    std::vector<GraspCandidate> cands; ///< evaluated at the default config
    double selectSeconds = 0, evaluateSeconds = 0, modelSeconds = 0;
    std::vector<double> modelBuilds; ///< seconds of each collision-model build
    /// Per candidate (index = position in cands): the deepest overlap of a fingertip cube with
    /// the collision pieces where the trial places it (m, margins included; <= 0: none), and
    /// whether a fingertip's closing line starts inside a piece.
    std::vector<double> startOverlap;
    std::vector<double> startMeshOverlap; ///< the same against the mesh itself
    std::vector<bool> startInside;
    std::vector<double> nominalMeshOverlap; ///< fingertip at its nominal start vs the mesh (m)
    std::vector<double> walkOut;            ///< largest outward move of a fingertip's start (m)
    std::vector<double> settledGap; ///< largest fingertip-to-mesh gap when settled (m; -1: none)
    double pieceVolumeRatio = 0;    ///< sum of the pieces' volumes / mesh volume
};

/// The study's base config: the defaults, with --set overrides.
Config gBase;

const std::vector<std::string> kMetrics = {"force_closure", "epsilon", "robust_force_closure",
                                           "com_distance", "simulated_success"};

bool setUp(StudyObject& o, int candidates) {
    o.cfg = gBase;
    o.cfg.mesh.fit_size = o.fit;
    o.cfg.selection.max_candidates = candidates;
    o.cfg.metrics.enabled = kMetrics;
    o.session = std::make_unique<ObjectSession>(o.source);
    try {
        o.prepared = o.session->prepared(o.cfg);
        const auto t0 = Clock::now();
        o.session->filtered(o.cfg);
        o.selectSeconds = secondsSince(t0);
        o.model = o.session->collisionModel(o.cfg);
        o.modelSeconds = o.model->seconds();
        o.modelBuilds.push_back(o.modelSeconds);
        const auto t1 = Clock::now();
        o.cands = o.session->selection(o.cfg)->candidates;
        o.evaluateSeconds = secondsSince(t1);
    } catch (const std::exception& e) {
        std::printf("%-12s skipped: %s\n", o.name.c_str(), e.what());
        return false;
    }
    return !o.cands.empty();
}

/// The collision model of `o` at another density: mass and inertia scale with it, the shape
/// does not (what the session would build after re-preparing the mesh at that density).
std::shared_ptr<const CollisionModel> modelAtDensity(StudyObject& o, double density) {
    PreparedMesh pm = o.prepared->mesh;
    const double k = density / o.cfg.physics.density;
    pm.mass.mass *= k;
    pm.mass.inertia *= k;
    Config c = o.cfg;
    c.physics.density = density;
    auto m = CollisionModel::build(pm, c);
    o.modelBuilds.push_back(m->seconds());
    return m;
}

/// simulated_success of every candidate of `o` under `cfg` (the trials are kept on the copies).
std::vector<GraspCandidate> runSim(const StudyObject& o, const Config& cfg,
                                   const CollisionModel& model) {
    std::vector<GraspCandidate> cs = o.cands;
    for (GraspCandidate& c : cs) {
        c.metrics.clear();
        c.trials.clear();
    }
    Config run = cfg;
    run.metrics.enabled = {"simulated_success"};
    MetricContext ctx{o.prepared->mesh, *o.prepared->scene, run, o.prepared->seed};
    ctx.physics = &model;
    evaluateMetrics(cs, run.gripper.type, ctx);
    return cs;
}

double meanSim(const std::vector<GraspCandidate>& cs) {
    double s = 0;
    for (const GraspCandidate& c : cs)
        s += c.metrics.at("simulated_success");
    return cs.empty() ? 0 : s / double(cs.size());
}

const std::vector<std::string> kResults = {"held",    "slipped", "rotated",
                                           "escaped", "missed",  "shaken"};

std::map<std::string, int> outcomes(const std::vector<GraspCandidate>& cs) {
    std::map<std::string, int> m;
    for (const GraspCandidate& c : cs)
        for (const TrialOutcome& t : c.trials)
            ++m[t.result];
    return m;
}

std::string breakdown(const std::map<std::string, int>& m) {
    int total = 0;
    for (const auto& [k, v] : m)
        total += v;
    std::string s;
    char b[32];
    for (const std::string& k : kResults) {
        const auto it = m.find(k);
        std::snprintf(b, sizeof b, "%s%3.0f", s.empty() ? "" : "/",
                      total ? 100.0 * (it == m.end() ? 0 : it->second) / total : 0.0);
        s += b;
    }
    for (const auto& [k, v] : m) // anything unexpected
        if (std::find(kResults.begin(), kResults.end(), k) == kResults.end())
            s += " " + k + "=" + std::to_string(v);
    return s;
}

// ---------------------------------------------------------------------------------------------
// (a) Sensitivity

struct Variant {
    std::string key;
    double value;
    bool isDefault;
};

void sensitivity(std::vector<StudyObject>& objs, bool extra) {
    const Config& def = gBase;
    std::vector<Variant> vs;
    auto add = [&](const std::string& key, std::vector<double> values, double d) {
        for (double v : values)
            vs.push_back({key, v, v == d});
    };
    add("pad_radius", {0, 0.0025, 0.005, 0.01}, def.physics.pad_radius);
    add("grip_force", {5, 10, 20, 40}, def.physics.grip_force);
    add("density", {250, 500, 1000, 2000}, def.physics.density);
    add("max_translation", {0.005, 0.01, 0.02}, def.physics.max_translation);
    add("max_rotation", {5, 10, 20}, def.physics.max_rotation);
    // The shake phase (off by default): shake_time 1 s at the default amplitudes, and the two
    // amplitudes on their own.
    add("shake_time", {0, 1}, def.physics.shake_time);
    if (extra) { // the numerical and fingertip defaults
        add("time_step", {0.0005, 0.001, 0.002}, def.physics.time_step);
        add("solver_iterations", {10, 30, 60}, def.physics.solver_iterations);
        add("finger_size", {0.005, 0.01, 0.02}, def.physics.finger_size);
        add("hold_time", {0.5, 1, 2}, def.physics.hold_time);
    }

    std::printf("\n== (a) Sensitivity: mean simulated_success per object (* = default) ==\n");
    std::printf("%-17s %7s", "physics.", "value");
    for (const StudyObject& o : objs)
        std::printf(" %10s", o.name.c_str());
    std::printf(" %8s\n", "secs");
    // The breakdowns are printed after the table: outcome percentages held/slipped/rotated/
    // escaped/missed of all trials of the row.
    std::vector<std::vector<std::string>> rows(vs.size());
    for (std::size_t v = 0; v < vs.size(); ++v) {
        const auto t0 = Clock::now();
        std::printf("%-17s %7g%s", vs[v].key.c_str(), vs[v].value, vs[v].isDefault ? "*" : " ");
        for (StudyObject& o : objs) {
            std::vector<GraspCandidate> cs;
            if (vs[v].isDefault) {
                cs = o.cands; // the default run (deterministic: identical to a re-run)
            } else {
                Config c = o.cfg;
                auto& P = c.physics;
                std::shared_ptr<const CollisionModel> model = o.model;
                if (vs[v].key == "pad_radius")
                    P.pad_radius = vs[v].value;
                else if (vs[v].key == "grip_force")
                    P.grip_force = vs[v].value;
                else if (vs[v].key == "density")
                    model = modelAtDensity(o, vs[v].value);
                else if (vs[v].key == "max_translation")
                    P.max_translation = vs[v].value;
                else if (vs[v].key == "max_rotation")
                    P.max_rotation = vs[v].value;
                else if (vs[v].key == "time_step")
                    P.time_step = vs[v].value;
                else if (vs[v].key == "solver_iterations")
                    P.solver_iterations = (int)vs[v].value;
                else if (vs[v].key == "finger_size")
                    P.finger_size = vs[v].value;
                else if (vs[v].key == "hold_time")
                    P.hold_time = vs[v].value;
                else if (vs[v].key == "shake_time")
                    P.shake_time = vs[v].value;
                cs = runSim(o, c, *model);
            }
            std::printf(" %10.3f", meanSim(cs));
            std::fflush(stdout);
            rows[v].push_back(breakdown(outcomes(cs)));
        }
        std::printf(" %8.1f\n", secondsSince(t0));
    }
    std::printf("\nOutcome breakdown, %% of trials held/slipped/rotated/escaped/missed/shaken:\n");
    std::printf("%-17s %7s", "physics.", "value");
    for (const StudyObject& o : objs)
        std::printf(" %19s", o.name.c_str());
    std::printf("\n");
    for (std::size_t v = 0; v < vs.size(); ++v) {
        std::printf("%-17s %7g%s", vs[v].key.c_str(), vs[v].value, vs[v].isDefault ? "*" : " ");
        for (const std::string& s : rows[v])
            std::printf(" %19s", s.c_str());
        std::printf("\n");
    }
}

// ---------------------------------------------------------------------------------------------
// Quasi-static model of a two-finger grip (the limits of docs/PHYSICS.md)

struct PadProbe {
    bool flat = false; ///< flush: the surface under the whole fingertip face lies within 0.5 mm
                       ///< of a plane parallel to it
    double spread = 0; ///< m, largest depth difference of the surface under the face
    int misses = 0;    ///< probe rays that found no surface near the contact (an edge)
};

/// Probe the surface under a fingertip face: a 5 x 5 grid of rays along the closing direction.
PadProbe probePad(const RayScene& scene, const Vec3& contact, const Vec3& dir, double size) {
    PadProbe p;
    const Vec3 u = anyPerpendicular(dir).normalized(), v = dir.cross(u);
    const double h = 0.5 * size;
    double lo = 1e9, hi = -1e9;
    for (int i = -2; i <= 2; ++i)
        for (int j = -2; j <= 2; ++j) {
            const Vec3 o = contact + (h * i / 2.0) * u + (h * j / 2.0) * v - 0.01 * dir;
            const RayHit hit = scene.intersect(o, dir, 0.0, 0.02);
            if (!hit.hit) {
                ++p.misses;
                continue;
            }
            const double depth = hit.t - 0.01; // along dir, relative to the contact
            lo = std::min(lo, depth);
            hi = std::max(hi, depth);
        }
    p.spread = hi > lo ? hi - lo : 0;
    p.flat = p.misses == 0 && p.spread < 0.0005;
    return p;
}

struct GripLimits {
    double mass = 0, F = 0, mu = 0, rho = 0, h = 0, width = 0;
    Vec3 axis = Vec3::UnitX(); ///< unit, contact 0 -> contact 1
    Vec3 lever = Vec3::Zero(); ///< com - grasp centre
    bool flat0 = false, flat1 = false;
    double twistLimit() const { // both pads, about the grasp axis
        return mu * F *
               (2 * rho + (flat0 ? std::sqrt(2.0) * h : 0) + (flat1 ? std::sqrt(2.0) * h : 0));
    }
    double tiltMoment() const { // pressure moments of flat pads
        return F * h * ((flat0 ? 1 : 0) + (flat1 ? 1 : 0));
    }
};

GripLimits gripLimits(const GraspCandidate& c, const PreparedObject& obj, const Config& cfg,
                      const CollisionModel& model) {
    GripLimits g;
    g.mass = model.mass();
    g.F = cfg.physics.grip_force;
    g.mu = trialFriction(cfg, cfg.gripper.type);
    g.rho = cfg.physics.pad_radius;
    g.h = 0.5 * cfg.physics.finger_size;
    g.width = (c.contacts[1] - c.contacts[0]).norm();
    g.axis = (c.contacts[1] - c.contacts[0]).normalized();
    g.lever = obj.mesh.mass.com - c.center;
    g.flat0 = probePad(*obj.scene, c.contacts[0], g.axis, cfg.physics.finger_size).flat;
    g.flat1 = probePad(*obj.scene, c.contacts[1], -g.axis, cfg.physics.finger_size).flat;
    return g;
}

struct StaticCheck {
    double twist = 0, tilt = 0, shear = 0, push = 0; ///< required / available (> 1 fails)
    std::string verdict() const {
        std::string s;
        if (shear > 1)
            s += "+slip";
        if (twist > 1)
            s += "+twist";
        if (tilt > 1)
            s += "+tilt";
        if (push > 1)
            s += "+push";
        return s.empty() ? "holds" : s.substr(1);
    }
    bool holds() const { return verdict() == "holds"; }
};

/// The gravity wrench about the grasp centre against what the grip can hold statically: the
/// moving fingertip (contact 1) squeezes with F, the locked one (contact 0) reacts; tangential
/// friction mu N per contact, torsion mu N (pad_radius [+ sqrt 2 h on a flat face]) per pad,
/// tilt resisted by the friction couple and the flat pads' pressure moments.
StaticCheck staticCheck(const GripLimits& g, const Vec3& gravityDir, double gmag) {
    StaticCheck s;
    const Vec3 W = g.mass * gmag * gravityDir.normalized(); // load on the object
    const Vec3 tau = g.lever.cross(W);                      // about the grasp centre
    const double tauAxis = std::abs(tau.dot(g.axis));
    const Vec3 tauPerp = tau - tau.dot(g.axis) * g.axis;
    const double Waxis = W.dot(g.axis); // > 0: pushes the object toward the moving finger
    const Vec3 Wperp = W - Waxis * g.axis;
    s.push = Waxis > 0 ? Waxis / g.F : 0;
    const double N0 = g.F + std::max(0.0, -Waxis), N1 = g.F;
    // Tangential forces f0 + f1 = -Wperp; couple (w/2) axis x (f1 - f0) = -tauPerp (minus the
    // pads' pressure moments). Needed |f0|, |f1|.
    const double couple = std::max(0.0, tauPerp.norm() - g.tiltMoment());
    const Vec3 d = tauPerp.norm() > 1e-15
                       ? Vec3(2.0 * couple / g.width * g.axis.cross(tauPerp.normalized()))
                       : Vec3::Zero();
    const Vec3 sum = -Wperp;
    const double f0 = (0.5 * (sum - d)).norm(), f1 = (0.5 * (sum + d)).norm();
    s.shear = std::max(f0 / (g.mu * N0), f1 / (g.mu * N1));
    s.tilt = tauPerp.norm() / (g.mu * g.F * g.width + g.tiltMoment()); // couple alone
    const double twistCap = g.twistLimit() * (N0 + N1) / (2.0 * g.F);
    s.twist = twistCap > 0 ? tauAxis / twistCap
                           : (tauAxis > 1e-12 ? std::numeric_limits<double>::infinity() : 0);
    return s;
}

// ---------------------------------------------------------------------------------------------
// (b) Agreement

/// Whether the trial tests candidate i of `o` as planned: the fingertip fits at its contact,
/// starts clear of the collision model no farther than it closes during the settle phase, and
/// does not settle on a decomposition piece more than 2 mm off the mesh.
bool fairTest(const StudyObject& o, std::size_t i) {
    return o.nominalMeshOverlap[i] <= 0.001 && o.walkOut[i] <= 0.0115 &&
           o.startOverlap[i] <= 0.001 && o.settledGap[i] <= 0.002;
}

/// The agreement table over every candidate, or (clean) only over those whose fingertips start
/// clear of the collision model (overlap <= 1 mm): the launch artefacts left out.
void agreement(std::vector<StudyObject>& objs, bool clean) {
    if (clean)
        std::printf("\n== (b') The same, only the candidates the trial tests fairly (see (d)): the "
                    "fingertip fits at the contact, starts clear of the collision model within "
                    "11.5 mm, and does not grip a piece > 2 mm off the mesh ==\n");
    else
        std::printf("\n== (b) Agreement of simulated_success with the analytic metrics ==\n");
    std::printf("(r_P = Pearson, r_S = Spearman over the candidates; const = one series is "
                "constant)\n");
    std::printf(
        "%-10s %4s %6s %6s %8s %6s %6s | %6s %6s | %6s %6s | %6s %6s | %-17s | %-17s | %6s\n",
        "object", "n", "sim", "sim_sd", "eps", "rfc", "fc", "eps_rP", "eps_rS", "rfc_rP", "rfc_rS",
        "lev_rP", "lev_rS", "fc 2x2 ++/+-/-+/--", "rfc 2x2 ++/+-/-+/--", "static");
    std::vector<double> allSim, allEps, allRfc, allLev;
    for (const StudyObject& o : objs) {
        std::vector<double> sim, eps, rfc, fc, lev;
        std::vector<const GraspCandidate*> used;
        for (std::size_t i = 0; i < o.cands.size(); ++i) {
            if (clean && !fairTest(o, i))
                continue;
            const GraspCandidate& c = o.cands[i];
            used.push_back(&c);
            sim.push_back(c.metrics.at("simulated_success"));
            eps.push_back(c.metrics.at("epsilon"));
            rfc.push_back(c.metrics.at("robust_force_closure"));
            fc.push_back(c.metrics.at("force_closure"));
            lev.push_back(c.metrics.at("com_distance"));
        }
        allSim.insert(allSim.end(), sim.begin(), sim.end());
        allEps.insert(allEps.end(), eps.begin(), eps.end());
        allRfc.insert(allRfc.end(), rfc.begin(), rfc.end());
        allLev.insert(allLev.end(), lev.begin(), lev.end());
        // 2x2: (sim >= 0.5, other >= 0.5): ++, +-, -+, --
        auto table = [&](const std::vector<double>& other) {
            int t[4] = {0, 0, 0, 0};
            for (std::size_t i = 0; i < sim.size(); ++i)
                ++t[(sim[i] >= 0.5 ? 0 : 2) + (other[i] >= 0.5 ? 0 : 1)];
            char b[40];
            std::snprintf(b, sizeof b, "%d/%d/%d/%d", t[0], t[1], t[2], t[3]);
            return std::string(b);
        };
        // Trials the quasi-static model predicts right.
        int agree = 0, total = 0;
        for (const GraspCandidate* cp : used) {
            const GraspCandidate& c = *cp;
            const GripLimits g = gripLimits(c, *o.prepared, o.cfg, *o.model);
            for (const TrialOutcome& t : c.trials) {
                if (t.result == "missed" || t.result == "escaped")
                    continue; // no grip to check
                ++total;
                agree += staticCheck(g, t.gravity, o.cfg.physics.gravity).holds() == t.success;
            }
        }
        auto mean = [](const std::vector<double>& v) {
            return v.empty() ? 0.0 : std::accumulate(v.begin(), v.end(), 0.0) / double(v.size());
        };
        auto sd = [&](const std::vector<double>& v) {
            if (v.size() < 2)
                return 0.0;
            const double mv = mean(v);
            double ss = 0;
            for (double x : v)
                ss += (x - mv) * (x - mv);
            return std::sqrt(ss / double(v.size() - 1));
        };
        std::printf("%-10s %4zu %6.3f %6.3f %8.5f %6.3f %6.3f | %6s %6s | %6s %6s | %6s %6s | "
                    "%-17s | %-17s | %5.1f%%\n",
                    o.name.c_str(), sim.size(), mean(sim), sd(sim), mean(eps), mean(rfc), mean(fc),
                    fmtCorr(pearson(sim, eps)).c_str(), fmtCorr(spearman(sim, eps)).c_str(),
                    fmtCorr(pearson(sim, rfc)).c_str(), fmtCorr(spearman(sim, rfc)).c_str(),
                    fmtCorr(pearson(sim, lev)).c_str(), fmtCorr(spearman(sim, lev)).c_str(),
                    table(fc).c_str(), table(rfc).c_str(), total ? 100.0 * agree / total : 0.0);
    }
    std::printf("%-10s %4zu %6s %6s %8s %6s %6s | %6s %6s | %6s %6s | %6s %6s |\n", "pooled",
                allSim.size(), "", "", "", "", "", fmtCorr(pearson(allSim, allEps)).c_str(),
                fmtCorr(spearman(allSim, allEps)).c_str(), fmtCorr(pearson(allSim, allRfc)).c_str(),
                fmtCorr(spearman(allSim, allRfc)).c_str(), fmtCorr(pearson(allSim, allLev)).c_str(),
                fmtCorr(spearman(allSim, allLev)).c_str());
    std::printf("static = trials (excluding missed/escaped) whose outcome the quasi-static "
                "two-contact model predicts\n");
}

// ---------------------------------------------------------------------------------------------
// (c) Disagreements

std::string dirName(const Vec3& g) {
    const char* axes = "xyz";
    for (int a = 0; a < 3; ++a)
        if (std::abs(g[a]) > 0.999)
            return std::string(g[a] > 0 ? "+" : "-") + axes[a];
    char b[48];
    std::snprintf(b, sizeof b, "(%.2f,%.2f,%.2f)", g.x(), g.y(), g.z());
    return b;
}

char resultCode(const std::string& r) {
    if (r == "held")
        return 'H';
    if (r == "slipped")
        return 's';
    if (r == "rotated")
        return 'r';
    if (r == "escaped")
        return 'e';
    if (r == "missed")
        return 'm';
    if (r == "shaken")
        return 'k';
    return '?';
}

std::string codes(const GraspCandidate& c) {
    std::string s;
    for (const TrialOutcome& t : c.trials)
        s += resultCode(t.result);
    return s;
}

double angleDeg(const Vec3& a, const Vec3& b) {
    return radToDeg(std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)));
}

/// Gap between fingertip face and the mesh surface along the finger's closing line (mm; < 0:
/// the face is inside the mesh, which a decomposition lying outside the mesh allows), and how far
/// the object's original contact point has slid over the pad (mm).
void fingerState(const RayScene& scene, const Isometry& object, const Isometry& finger,
                 const Vec3& contact, double h, double* gapMm, double* slideMm) {
    const Vec3 x = finger.linear().col(0);
    const Vec3 face = finger.translation() + h * x; // world
    const Isometry inv = object.inverse();
    const Vec3 faceObj = inv * face, xObj = inv.linear() * x;
    const RayHit hit = scene.intersect(faceObj - 0.01 * xObj, xObj, 0.0, 0.05);
    *gapMm = hit.hit ? (hit.t - 0.01) * 1000.0 : std::numeric_limits<double>::infinity();
    const Vec3 cw = object * contact; // the contact point, moved with the object
    Vec3 off = cw - face;
    off -= off.dot(x) * x;
    *slideMm = off.norm() * 1000.0;
}

/// The collision model's convex pieces as outward planes (object frame): what Bullet collides
/// with, less its 0.5 mm margin.
struct Planes {
    std::vector<Vec3> n;
    std::vector<double> d;
};

std::vector<Planes> piecePlanes(const CollisionModel& model) {
    std::vector<Planes> out;
    for (const CollisionModel::Piece& p : model.pieces()) {
        Vec3 centre = Vec3::Zero();
        for (const Vec3& v : p.vertices)
            centre += v / double(p.vertices.size());
        Planes pl;
        for (const Face& f : p.faces) {
            Vec3 n =
                (p.vertices[f[1]] - p.vertices[f[0]]).cross(p.vertices[f[2]] - p.vertices[f[0]]);
            if (n.norm() < 1e-14)
                continue;
            n.normalize();
            double d = n.dot(p.vertices[f[0]]);
            if (n.dot(centre) > d) {
                n = -n;
                d = -d;
            }
            pl.n.push_back(n);
            pl.d.push_back(d);
        }
        out.push_back(std::move(pl));
    }
    return out;
}

/// Largest depth of `x` inside any piece (m; < 0: outside, a lower bound of the distance).
double depthInside(const std::vector<Planes>& pieces, const Vec3& x) {
    double best = -1e9;
    for (const Planes& pl : pieces) {
        double m = -1e9;
        for (std::size_t i = 0; i < pl.n.size(); ++i)
            m = std::max(m, pl.n[i].dot(x) - pl.d[i]);
        best = std::max(best, -m);
    }
    return best;
}

/// First entry of the ray o + t u (t >= 0) into any piece; infinity when it misses.
double rayPieces(const std::vector<Planes>& pieces, const Vec3& o, const Vec3& u) {
    double best = std::numeric_limits<double>::infinity();
    for (const Planes& pl : pieces) {
        double t0 = 0, t1 = 1e9;
        for (std::size_t i = 0; i < pl.n.size() && t0 <= t1; ++i) {
            const double num = pl.d[i] - pl.n[i].dot(o), den = pl.n[i].dot(u);
            if (std::abs(den) < 1e-15) {
                if (num < 0)
                    t1 = -1;
            } else if (den < 0) {
                t0 = std::max(t0, num / den);
            } else {
                t1 = std::min(t1, num / den);
            }
        }
        if (t0 <= t1)
            best = std::min(best, t0);
    }
    return best;
}

/// Deepest point of a fingertip cube (pose: centre, x = closing direction) inside the collision
/// pieces, margins included (m; <= 0: no overlap).
double fingerOverlap(const std::vector<Planes>& pieces, const Isometry& pose, double h,
                     double margin) {
    double worst = -1e9;
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j)
            for (int k = -3; k <= 3; ++k)
                worst = std::max(
                    worst, depthInside(pieces, pose * Vec3(h * i / 3.0, h * j / 3.0, h * k / 3.0)));
    return worst + margin;
}

/// How the collision pieces sit at a contact along the finger's line: offset of their surface
/// from the mesh contact (m; < 0 outside the mesh, > 0 inside; infinity: the line misses them).
double pieceSurfaceOffset(const std::vector<Planes>& pieces, const Vec3& contact, const Vec3& dir) {
    const double t = rayPieces(pieces, contact - 0.03 * dir, dir);
    return std::isinf(t) ? t : t - 0.03;
}

double hullVolume(const CollisionModel::Piece& p) {
    if (p.vertices.empty())
        return 0;
    double v = 0;
    for (const Face& f : p.faces)
        v += (p.vertices[f[0]] - p.vertices[0])
                 .dot((p.vertices[f[1]] - p.vertices[0]).cross(p.vertices[f[2]] - p.vertices[0]));
    return std::abs(v) / 6.0;
}

/// Whether `p` is inside the (closed) mesh: parity of the crossings of a ray.
bool insideMesh(const RayScene& scene, const Vec3& p) {
    const Vec3 dir = Vec3(0.5773, 0.5774, 0.5775).normalized();
    int crossings = 0;
    double t = 0;
    for (int k = 0; k < 1000; ++k) {
        const RayHit hit = scene.intersect(p, dir, t, 1e30);
        if (!hit.hit)
            break;
        ++crossings;
        t = hit.t + 1e-7;
    }
    return crossings % 2 == 1;
}

/// How deep a fingertip cube (pose: centre, x = closing direction) reaches into the mesh itself:
/// along 7 x 7 lines parallel to x through the cube, the length inside the mesh (m).
double fingerMeshOverlap(const RayScene& scene, const Isometry& pose, double h) {
    const Vec3 x = pose.linear().col(0);
    double worst = 0;
    for (int i = -3; i <= 3; ++i)
        for (int j = -3; j <= 3; ++j) {
            const Vec3 o = pose * Vec3(-h, h * i / 3.0, h * j / 3.0);
            if (insideMesh(scene, o)) {
                worst = std::max(worst, 2 * h);
                continue;
            }
            const RayHit hit = scene.intersect(o, x, 0.0, 2 * h);
            if (hit.hit)
                worst = std::max(worst, 2 * h - hit.t);
        }
    return worst;
}

/// Where every candidate's fingertips start and where the grip settles (a settle-only trial,
/// recorded every step): overlaps with the collision pieces and the mesh, how far the trial
/// moved each fingertip out from its nominal start (a gap outside the contact) to clear the
/// collision model, and how far the settled fingertips are from the mesh.
void analyseStarts(StudyObject& o) {
    const std::vector<Planes> pieces = piecePlanes(*o.model);
    double vol = 0;
    for (const CollisionModel::Piece& p : o.model->pieces())
        vol += hullVolume(p);
    o.pieceVolumeRatio =
        o.prepared->mesh.report.volume > 0 ? vol / o.prepared->mesh.report.volume : 0.0;
    Config settleOnly = o.cfg;
    settleOnly.physics.hold_time = 0;
    const double h = 0.5 * o.cfg.physics.finger_size, gap = 0.001;
    const std::size_t n = o.cands.size();
    o.startOverlap.assign(n, 0.0);
    o.startMeshOverlap.assign(n, 0.0);
    o.startInside.assign(n, false);
    o.nominalMeshOverlap.assign(n, 0.0);
    o.walkOut.assign(n, 0.0);
    o.settledGap.assign(n, -1.0);
    tbbParallelFor(n, [&](std::size_t i) {
        const GraspCandidate& c = o.cands[i];
        const TrialRun run =
            runTrial(c, Vec3::UnitX(), *o.model, settleOnly, settleOnly.gripper.type, 1);
        if (run.frames.empty())
            return;
        double worst = -1;
        const TrialFrame& first = run.frames[0];
        for (std::size_t j = 0; j < first.fingers.size() && j < c.contacts.size(); ++j) {
            const Isometry& f = first.fingers[j];
            const Vec3 x = f.linear().col(0);
            worst = std::max(worst, fingerOverlap(pieces, f, h, 0.0005));
            o.startMeshOverlap[i] =
                std::max(o.startMeshOverlap[i], fingerMeshOverlap(*o.prepared->scene, f, h));
            if (depthInside(pieces, f.translation() - h * x) > 0)
                o.startInside[i] = true; // the cube's back face is inside a piece
            Isometry nominal = f;
            nominal.translation() = c.contacts[j] - x * (h + gap);
            o.nominalMeshOverlap[i] = std::max(o.nominalMeshOverlap[i],
                                               fingerMeshOverlap(*o.prepared->scene, nominal, h));
            o.walkOut[i] = std::max(o.walkOut[i], (nominal.translation() - f.translation()).dot(x));
        }
        o.startOverlap[i] = worst;
        if (run.outcome.result != "escaped" && run.outcome.result != "missed") {
            const TrialFrame& last = run.frames.back();
            double g = 0;
            for (std::size_t j = 0; j < last.fingers.size() && j < c.contacts.size(); ++j) {
                double gapMm, slideMm;
                fingerState(*o.prepared->scene, last.object, last.fingers[j], c.contacts[j], h,
                            &gapMm, &slideMm);
                g = std::max(g, gapMm / 1000.0);
            }
            o.settledGap[i] = g;
        }
    });
}

/// (d) Where the fingertips start and what that does to the settle phase.
void startOverlaps(const std::vector<StudyObject>& objs) {
    std::printf("\n== (d) Fingertips against the geometry: why grips escape or are missed ==\n");
    std::printf("(each cell: candidates, and in brackets how many escaped or missed in every "
                "direction)\n");
    std::printf("  fits: the 1 cm fingertip at its nominal start (a 1 mm gap outside the contact) "
                "does not reach > 1 mm into the mesh\n");
    std::printf("  walked: the trial moved a fingertip > 11.5 mm out to clear the collision model "
                "(farther than it closes in settle_time)\n");
    std::printf("  inside: a fingertip still starts > 1 mm inside the collision model (the 3 cm "
                "walk did not clear it)\n");
    std::printf("  off-mesh grip: the grip settled with a fingertip > 2 mm from the mesh (on a "
                "decomposition piece bulging past it); sim = their mean simulated_success\n");
    std::printf("%-10s %8s %12s %12s %12s %12s %22s\n", "object", "pcs/mesh", "fits", "no fit",
                "walked", "inside", "off-mesh grip (sim)");
    for (const StudyObject& o : objs) {
        int cnt[4] = {0, 0, 0, 0}, em[4] = {0, 0, 0, 0}, off = 0;
        double offSim = 0;
        for (std::size_t i = 0; i < o.cands.size(); ++i) {
            bool allEm = !o.cands[i].trials.empty();
            for (const TrialOutcome& t : o.cands[i].trials)
                allEm = allEm && (t.result == "escaped" || t.result == "missed");
            const bool fits = o.nominalMeshOverlap[i] <= 0.001;
            const bool flags[4] = {fits, !fits, o.walkOut[i] > 0.0115, o.startOverlap[i] > 0.001};
            for (int k = 0; k < 4; ++k)
                if (flags[k]) {
                    ++cnt[k];
                    em[k] += allEm;
                }
            if (o.settledGap[i] > 0.002) {
                ++off;
                offSim += o.cands[i].metrics.at("simulated_success");
            }
        }
        std::printf("%-10s %8.2f", o.name.c_str(), o.pieceVolumeRatio);
        for (int k = 0; k < 4; ++k) {
            char cell[32];
            std::snprintf(cell, sizeof cell, "%d (%d)", cnt[k], em[k]);
            std::printf(" %12s", cell);
        }
        char cell[40];
        std::snprintf(cell, sizeof cell, "%d (%.2f)", off, off ? offSim / off : 0.0);
        std::printf(" %22s\n", cell);
    }
}

/// (e) The rest detector: a trial is decided "held" as soon as the object is nearly at rest, so
/// a recorded trial (which simulates the whole hold) shows whether the object later left the
/// tolerances after all. Also: how long the settle phase lasted.
/// (f) The friction cones' orientation: epsilon of every candidate with its cones turned about
/// each normal by a fraction of the edge spacing (all contacts alike), against the documented rule
/// (first edge towards the approach, docs/METRICS.md), at 8 and 16 edges; and the rule against
/// the earlier frame-fixed orientation (anyPerpendicular).
void coneOrientation(const std::vector<StudyObject>& objs) {
    std::printf("\n== (f) Epsilon and the orientation of the linearised friction cones ==\n"
                "(relative change of epsilon, candidates with epsilon > 0: median / 95th "
                "percentile / max; turned = cones turned by 1/4, 1/2, 3/4 of the edge spacing; "
                "frame = the frame-fixed orientation of earlier versions)\n");
    std::printf("%-10s %5s | %-24s | %-24s | %-24s\n", "object", "n", "turned, 8 edges",
                "turned, 16 edges", "frame vs rule, 8 edges");
    auto eps = [](const GraspCandidate& c, const StudyObject& o, int m, double turn, bool rule) {
        const double mu = trialFriction(o.cfg, o.cfg.gripper.type);
        const PreparedMesh& pm = o.prepared->mesh;
        const double L = torqueLength(pm), r = o.cfg.metrics.epsilon.pad_radius;
        std::vector<Wrench> w;
        for (std::size_t k = 0; k < c.contacts.size(); ++k) {
            const Vec3 n = -c.normals[k].normalized();
            Vec3 ref = Vec3::Zero();
            if (rule) {
                const Vec3 u = (c.approach - n * n.dot(c.approach)).normalized();
                ref = Eigen::AngleAxisd(turn * 2 * kPi / m, n) * u;
            }
            const auto cw = contactWrenches({c.contacts[k]}, {n}, mu, m, pm.mass.com, L, ref);
            w.insert(w.end(), cw.begin(), cw.end());
            for (double sgn : {1.0, -1.0}) {
                Wrench t = Wrench::Zero();
                t.tail<3>() = sgn * mu * r * n / L;
                w.push_back(t);
            }
        }
        return epsilonQuality(w);
    };
    auto stats = [](std::vector<double> v) {
        char b[64];
        if (v.empty())
            return std::string("-");
        std::sort(v.begin(), v.end());
        auto q = [&](double f) { return v[std::min(v.size() - 1, std::size_t(f * v.size()))]; };
        std::snprintf(b, sizeof b, "%5.2f%% %5.2f%% %6.2f%%", 100 * q(0.5), 100 * q(0.95),
                      100 * v.back());
        return std::string(b);
    };
    for (const StudyObject& o : objs) {
        std::vector<double> d8, d16, frame;
        for (const GraspCandidate& c : o.cands) {
            const double e8 = eps(c, o, 8, 0, true), e16 = eps(c, o, 16, 0, true);
            if (!(e8 > 0))
                continue;
            double w8 = 0, w16 = 0;
            for (double t : {0.25, 0.5, 0.75}) {
                w8 = std::max(w8, std::abs(eps(c, o, 8, t, true) - e8) / e8);
                if (e16 > 0)
                    w16 = std::max(w16, std::abs(eps(c, o, 16, t, true) - e16) / e16);
            }
            d8.push_back(w8);
            d16.push_back(w16);
            frame.push_back(std::abs(eps(c, o, 8, 0, false) - e8) / e8);
        }
        std::printf("%-10s %5zu | %-24s | %-24s | %-24s\n", o.name.c_str(), d8.size(),
                    stats(d8).c_str(), stats(d16).c_str(), stats(frame).c_str());
    }
}

void restCheck(const std::vector<StudyObject>& objs, int maxCands) {
    std::printf("\n== (e) Early 'held' verdicts of the rest detector vs the full hold (recorded "
                "trials, first %d candidates) ==\n",
                maxCands);
    std::printf("%-10s %7s %7s %14s %22s\n", "object", "trials", "held", "held, but left",
                "worst after verdict");
    for (const StudyObject& o : objs) {
        const auto& P = o.cfg.physics;
        const std::size_t n = std::min<std::size_t>(o.cands.size(), std::size_t(maxCands));
        std::vector<int> heldN(n, 0), wrongN(n, 0);
        std::vector<double> worstT(n, 0), worstR(n, 0);
        std::vector<std::string> examples(n);
        std::vector<double> settleEnd(n, -1); // s, when the grip had settled (-1: it did not)
        tbbParallelFor(n, [&](std::size_t i) {
            const GraspCandidate& c = o.cands[i];
            const std::vector<TrialRun> runs = runTrials(c, *o.model, o.cfg, o.cfg.gripper.type, 5);
            if (!runs.empty() && runs[0].outcome.result != "escaped" &&
                runs[0].outcome.result != "missed")
                for (const TrialFrame& f : runs[0].frames)
                    if (!f.gravityOn)
                        settleEnd[i] = f.time;
            for (const TrialRun& r : runs) {
                if (!r.outcome.success)
                    continue;
                ++heldN[i];
                std::size_t ref = 0;
                for (std::size_t k = 0; k < r.frames.size(); ++k)
                    if (!r.frames[k].gravityOn)
                        ref = k;
                const Isometry R0 = r.frames[ref].object;
                const Vec3 com = o.prepared->mesh.mass.com;
                double mt = 0, mr = 0;
                for (std::size_t k = ref + 1; k < r.frames.size(); ++k) {
                    if (r.frames[k].time - r.frames[ref].time > P.hold_time + 1e-9)
                        break;
                    mt = std::max(mt, (r.frames[k].object * com - R0 * com).norm());
                    mr = std::max(mr, radToDeg(Eigen::AngleAxisd(Mat3(r.frames[k].object.linear() *
                                                                      R0.linear().transpose()))
                                                   .angle()));
                }
                if (mt > P.max_translation || mr > P.max_rotation) {
                    ++wrongN[i];
                    char b[96];
                    std::snprintf(b, sizeof b, " #%lld g=%s (%.1f mm, %.1f deg)", (long long)c.id,
                                  dirName(r.outcome.gravity).c_str(), mt * 1000, mr);
                    examples[i] += b;
                }
                worstT[i] = std::max(worstT[i], mt / P.max_translation);
                worstR[i] = std::max(worstR[i], mr / P.max_rotation);
            }
        });
        int held = 0, wrong = 0;
        double wt = 0, wr = 0;
        for (std::size_t i = 0; i < n; ++i) {
            held += heldN[i];
            wrong += wrongN[i];
            wt = std::max(wt, worstT[i]);
            wr = std::max(wr, worstR[i]);
        }
        char worst[64];
        std::snprintf(worst, sizeof worst, "%.2f x tol_T, %.2f x tol_R", wt, wr);
        std::printf("%-10s %7zu %7d %14d %22s\n", o.name.c_str(),
                    n * gravityDirections(o.cfg).size(), held, wrong, worst);
        std::string ex;
        int shown = 0;
        for (std::size_t i = 0; i < n && shown < 4; ++i)
            if (!examples[i].empty()) {
                ex += examples[i];
                ++shown;
            }
        if (!ex.empty())
            std::printf("           e.g.%s\n", ex.c_str());
        std::vector<double> ends;
        for (double t : settleEnd)
            if (t >= 0)
                ends.push_back(t);
        int full = 0;
        for (double t : ends)
            full += t > P.settle_time - 0.006; // recorded every 5 steps
        if (!ends.empty())
            std::printf("           settle phase (gripped candidates): median %.3f s, %d of %zu "
                        "ran the whole settle_time (never calm)\n",
                        gf::bench::median(ends), full, ends.size());
        std::fflush(stdout);
    }
}

/// The point of a fingertip's front face nearest the mesh (object frame): rays along the closing
/// direction from a 9 x 9 grid over the face. Its offset from the face centre, its gap, and the
/// mesh normal there (outward).
bool leadingPoint(const RayScene& scene, const Isometry& object, const Isometry& finger, double h,
                  Vec3* point, Vec3* normal, double* lateral, double* gapOut) {
    const Isometry inv = object.inverse();
    double best = std::numeric_limits<double>::infinity();
    for (int i = -4; i <= 4; ++i)
        for (int j = -4; j <= 4; ++j) {
            const Vec3 local(h, h * i / 4.0, h * j / 4.0);
            const Vec3 o = inv * (finger * local);
            const Vec3 x = inv.linear() * finger.linear().col(0);
            const RayHit hit = scene.intersect(o - 0.003 * x, x, 0.0, 0.02);
            if (!hit.hit)
                continue;
            const double g = hit.t - 0.003;
            if (g < best) {
                best = g;
                *point = o + g * x;
                *normal = hit.normal.normalized();
                *lateral = std::hypot(local.y(), local.z());
            }
        }
    *gapOut = best;
    return std::isfinite(best);
}

void printState(const StudyObject& o, const GraspCandidate& c, const TrialFrame& f,
                const Isometry& ref, const Vec3& gravity, double h) {
    const Vec3 com = o.prepared->mesh.mass.com;
    const Vec3 axis = (c.contacts[1] - c.contacts[0]).normalized();
    const Vec3 dT = f.object * com - ref * com;
    const Eigen::AngleAxisd aa(Mat3(f.object.linear() * ref.linear().transpose()));
    const double rot = radToDeg(aa.angle());
    const double axAng =
        rot > 0.05 ? std::min(angleDeg(aa.axis(), axis), 180.0 - angleDeg(aa.axis(), axis)) : 0.0;
    std::printf("        t %.3fs dCOM %7.2f mm", f.time, dT.norm() * 1000.0);
    if (gravity.norm() > 0)
        std::printf(" (%5.1f deg from g)", dT.norm() > 1e-6 ? angleDeg(dT, gravity) : 0.0);
    else
        std::printf(" (%5.1f deg from axis)",
                    dT.norm() > 1e-6 ? std::min(angleDeg(dT, axis), 180 - angleDeg(dT, axis))
                                     : 0.0);
    std::printf(" rot %7.2f deg (axis %4.1f deg from grasp axis)", rot, axAng);
    for (std::size_t j = 0; j < f.fingers.size() && j < c.contacts.size(); ++j) {
        double gap, slide;
        fingerState(*o.prepared->scene, f.object, f.fingers[j], c.contacts[j], h, &gap, &slide);
        if (std::isinf(gap))
            std::printf(" | f%zu no surface", j);
        else
            std::printf(" | f%zu gap %5.2f slide %5.1f", j, gap, slide);
    }
    std::printf("\n");
}

void replay(const StudyObject& o, const GraspCandidate& c, std::size_t k, const Config& cfg,
            const CollisionModel& model) {
    const TrialOutcome& stored = c.trials[k];
    const TrialRun run = runTrial(c, stored.gravity, model, cfg, cfg.gripper.type, 10);
    const bool same = run.outcome.result == stored.result &&
                      run.outcome.translation == stored.translation &&
                      run.outcome.rotation == stored.rotation;
    std::printf("      replay g=%s (recordEvery 10, %zu frames): %s%s\n",
                dirName(stored.gravity).c_str(), run.frames.size(), run.outcome.result.c_str(),
                same ? " (same outcome as the metric's trial)"
                     : " (DIFFERENT from the metric's trial!)");
    if (run.frames.empty())
        return;
    const double h = 0.5 * cfg.physics.finger_size;
    const std::vector<Planes> pieces = piecePlanes(model);
    // Where the fingertips start against the collision pieces.
    {
        const TrialFrame& f = run.frames[0];
        std::printf("      start:");
        for (std::size_t j = 0; j < f.fingers.size() && j < c.contacts.size(); ++j) {
            const Vec3 x = f.fingers[j].linear().col(0);
            std::printf(" f%zu pieces' surface %+.2f mm from the mesh contact (+ = inside), cube "
                        "overlaps them by %.2f mm%s;",
                        j, pieceSurfaceOffset(pieces, c.contacts[j], x) * 1000,
                        std::max(0.0, fingerOverlap(pieces, f.fingers[j], h, 0.0005)) * 1000,
                        j == 0 ? "" : "");
        }
        std::printf("\n");
    }
    std::size_t ref = 0;
    for (std::size_t i = 0; i < run.frames.size(); ++i)
        if (!run.frames[i].gravityOn)
            ref = i;
    const bool noHold = ref + 1 >= run.frames.size();
    // Settle (gravity off): displacement from the start.
    std::printf("      settle (from the start):\n");
    const std::vector<double> settleMarks = {0.005, 0.01, 0.02, 0.03, 0.05, 0.1, 0.15, 0.25};
    std::size_t mi = 0;
    for (std::size_t i = 1; i <= ref && mi < settleMarks.size(); ++i) {
        const TrialFrame& f = run.frames[i];
        if (f.time + 1e-9 < settleMarks[mi] && i != ref)
            continue;
        while (mi < settleMarks.size() && settleMarks[mi] <= f.time + 1e-9)
            ++mi;
        printState(o, c, f, run.frames[0].object, Vec3::Zero(), h);
    }
    if (noHold)
        return;
    // Where the settled fingertips really touch: the point of each fingertip face nearest the
    // mesh, and the line between the two against the surface normals there.
    if (run.frames[ref].fingers.size() == 2 && c.contacts.size() == 2) {
        const TrialFrame& f = run.frames[ref];
        Vec3 pt[2], nrm[2];
        bool ok = true;
        std::printf("      settled contacts:");
        for (int j = 0; j < 2; ++j) {
            double lateral = 0, g = 0;
            ok = ok && leadingPoint(*o.prepared->scene, f.object, f.fingers[std::size_t(j)], h,
                                    &pt[j], &nrm[j], &lateral, &g);
            std::printf(" f%d touches %.1f mm off its centre line (gap %.2f mm);", j,
                        lateral * 1000, g * 1000);
        }
        if (ok) {
            const Vec3 line = (pt[1] - pt[0]).normalized();
            std::printf(" contact line %.1f / %.1f deg from the normals (cone %.1f), planned "
                        "%.1f / %.1f",
                        angleDeg(line, -nrm[0]), angleDeg(-line, -nrm[1]),
                        radToDeg(std::atan(trialFriction(cfg, cfg.gripper.type))),
                        angleDeg(-c.normals[0], (c.contacts[1] - c.contacts[0])),
                        angleDeg(-c.normals[1], (c.contacts[0] - c.contacts[1])));
        }
        std::printf("\n");
    }
    std::printf("      hold (from the settled grip):\n");
    const Isometry R0 = run.frames[ref].object;
    const double t0 = run.frames[ref].time;
    const std::vector<double> marks = {0.01, 0.02, 0.05, 0.1, 0.2, 0.3, 0.5, 0.75, 1.0};
    mi = 0;
    for (std::size_t i = ref + 1; i < run.frames.size() && mi < marks.size(); ++i) {
        const TrialFrame& f = run.frames[i];
        const double th = f.time - t0;
        if (th + 1e-9 < marks[mi] && i + 1 != run.frames.size())
            continue;
        while (mi < marks.size() && marks[mi] <= th + 1e-9)
            ++mi;
        printState(o, c, f, R0, stored.gravity, h);
    }
}

/// Explain one candidate: the static check of every direction and a replay of the first
/// direction that failed (wantFailure) or held, or of direction `forceDir` when >= 0.
void explain(const StudyObject& o, const GraspCandidate& c, bool doReplay, bool wantFailure,
             int forceDir = -1) {
    const GripLimits g = gripLimits(c, *o.prepared, o.cfg, *o.model);
    const Vec3 lp = g.lever - g.lever.dot(g.axis) * g.axis;
    const PadProbe p0 =
        probePad(*o.prepared->scene, c.contacts[0], g.axis, o.cfg.physics.finger_size);
    const PadProbe p1 =
        probePad(*o.prepared->scene, c.contacts[1], -g.axis, o.cfg.physics.finger_size);
    std::printf("    %s #%lld: sim %.3f eps %.5f rfc %.2f fc %.0f trials %s\n", o.name.c_str(),
                (long long)c.id, c.metrics.at("simulated_success"), c.metrics.at("epsilon"),
                c.metrics.at("robust_force_closure"), c.metrics.at("force_closure"),
                codes(c).c_str());
    std::printf("      width %.1f mm, normals %.1f/%.1f deg off the axis (atan mu = %.1f), lever "
                "(com to axis) %.1f mm, com offset along axis %.1f mm, mass %.3f kg, m g %.2f N\n",
                g.width * 1000, angleDeg(-c.normals[0], g.axis), angleDeg(c.normals[1], g.axis),
                radToDeg(std::atan(g.mu)), lp.norm() * 1000, g.lever.dot(g.axis) * 1000, g.mass,
                g.mass * o.cfg.physics.gravity);
    std::printf("      pads: f0 %s (depth spread %.2f mm, %d/25 rays miss), f1 %s (%.2f mm, %d/25 "
                "miss); limits: twist %.4f N m, tilt %.4f N m, shear 2 mu F %.1f N\n",
                p0.flat ? "flush" : "not flush", p0.spread * 1000, p0.misses,
                p1.flat ? "flush" : "not flush", p1.spread * 1000, p1.misses, g.twistLimit(),
                g.mu * g.F * g.width + g.tiltMoment(), 2 * g.mu * g.F);
    std::size_t pick = c.trials.size();
    for (std::size_t k = 0; k < c.trials.size(); ++k) {
        const TrialOutcome& t = c.trials[k];
        const Vec3 W = g.mass * o.cfg.physics.gravity * t.gravity;
        const Vec3 tau = g.lever.cross(W);
        const double ta = tau.dot(g.axis);
        const StaticCheck s = staticCheck(g, t.gravity, o.cfg.physics.gravity);
        std::printf("      g=%-3s %-8s t %6.2f mm r %6.2f deg | torque about axis %.4f, tilting "
                    "%.4f N m | need/limit: shear %.2f twist %.2f tilt %.2f push %.2f -> static "
                    "%s\n",
                    dirName(t.gravity).c_str(), t.result.c_str(), t.translation * 1000, t.rotation,
                    std::abs(ta), (tau - ta * g.axis).norm(), s.shear, s.twist, s.tilt, s.push,
                    s.verdict().c_str());
        if (pick == c.trials.size() && t.success != wantFailure)
            pick = k;
    }
    if (doReplay) {
        if (forceDir >= 0 && forceDir < (int)c.trials.size())
            pick = std::size_t(forceDir);
        if (pick == c.trials.size())
            pick = 0;
        replay(o, c, pick, o.cfg, *o.model);
    }
}

struct ShowRequest {
    std::string object;
    CandidateId id = -1;
    int direction = -1; ///< index into the gravity directions, -1: the first failing one
};

void disagreements(std::vector<StudyObject>& objs, int nExplain,
                   const std::vector<ShowRequest>& show) {
    std::printf("\n== (c) Disagreements (trial codes per gravity direction +x -x +y -y +z -z: "
                "H held, s slipped, r rotated, e escaped, m missed) ==\n");
    for (const StudyObject& o : objs) {
        const std::size_t n = o.cands.size();
        std::vector<double> eps, rfc, sim;
        for (const GraspCandidate& c : o.cands) {
            eps.push_back(c.metrics.at("epsilon"));
            rfc.push_back(c.metrics.at("robust_force_closure"));
            sim.push_back(c.metrics.at("simulated_success"));
        }
        const std::vector<double> er = ranks(eps);
        // Analytic score: the better of epsilon's percentile and robust_force_closure.
        std::vector<double> score(n);
        for (std::size_t i = 0; i < n; ++i)
            score[i] = std::max((er[i] - 1) / std::max<double>(1, double(n - 1)), rfc[i]);
        std::vector<std::size_t> idx(n);
        std::iota(idx.begin(), idx.end(), std::size_t(0));
        std::vector<std::size_t> over = idx, under = idx;
        // over-rated: analytic high, trials low; under-rated: the reverse.
        std::stable_sort(over.begin(), over.end(), [&](std::size_t a, std::size_t b) {
            return score[a] - sim[a] > score[b] - sim[b];
        });
        std::stable_sort(under.begin(), under.end(), [&](std::size_t a, std::size_t b) {
            const double sa = std::min((er[a] - 1) / std::max<double>(1, double(n - 1)), rfc[a]);
            const double sb = std::min((er[b] - 1) / std::max<double>(1, double(n - 1)), rfc[b]);
            return sim[a] - sa > sim[b] - sb;
        });
        std::printf("\n  %s: analytic high / trials low (score = max(eps percentile, rfc)):\n",
                    o.name.c_str());
        int shown = 0;
        std::vector<std::size_t> overPicked, underPicked;
        for (std::size_t i : over) {
            if (score[i] - sim[i] < 0.5 || shown >= 6)
                break;
            std::printf("    #%-4lld eps %.5f (pct %3.0f) rfc %.2f sim %.2f lever %5.1f mm start "
                        "overlap %4.1f mm (mesh %4.1f)  %s\n",
                        (long long)o.cands[i].id, eps[i],
                        100 * (er[i] - 1) / std::max<double>(1, double(n - 1)), rfc[i], sim[i],
                        o.cands[i].metrics.at("com_distance") * 1000,
                        std::max(0.0, o.startOverlap[i]) * 1000, o.startMeshOverlap[i] * 1000,
                        codes(o.cands[i]).c_str());
            overPicked.push_back(i);
            ++shown;
        }
        if (!shown)
            std::printf("    none (no candidate with score - sim >= 0.5)\n");
        std::printf("  %s: trials high / analytic low (score = min(eps percentile, rfc)):\n",
                    o.name.c_str());
        shown = 0;
        for (std::size_t i : under) {
            const double s = std::min((er[i] - 1) / std::max<double>(1, double(n - 1)), rfc[i]);
            if (sim[i] - s < 0.5 || shown >= 6)
                break;
            std::printf("    #%-4lld eps %.5f (pct %3.0f) rfc %.2f sim %.2f lever %5.1f mm start "
                        "overlap %4.1f mm (mesh %4.1f)  %s\n",
                        (long long)o.cands[i].id, eps[i],
                        100 * (er[i] - 1) / std::max<double>(1, double(n - 1)), rfc[i], sim[i],
                        o.cands[i].metrics.at("com_distance") * 1000,
                        std::max(0.0, o.startOverlap[i]) * 1000, o.startMeshOverlap[i] * 1000,
                        codes(o.cands[i]).c_str());
            underPicked.push_back(i);
            ++shown;
        }
        if (!shown)
            std::printf("    none (no candidate with sim - score >= 0.5)\n");
        {
            std::string ids;
            int failing = 0;
            for (std::size_t i = 0; i < n; ++i)
                if (sim[i] < 1.0) {
                    ++failing;
                    if (failing <= 16)
                        ids += " #" + std::to_string(o.cands[i].id) + " " + codes(o.cands[i]);
                }
            std::printf("  %s: %d candidates with a failed trial%s%s\n", o.name.c_str(), failing,
                        failing ? ":" : "", ids.c_str());
        }
        for (int k = 0; k < nExplain && k < (int)overPicked.size(); ++k) {
            std::printf("  explained (analytic high, trials low):\n");
            explain(o, o.cands[overPicked[std::size_t(k)]], true, true);
        }
        for (int k = 0; k < nExplain && k < (int)underPicked.size(); ++k) {
            std::printf("  explained (trials high, analytic low):\n");
            explain(o, o.cands[underPicked[std::size_t(k)]], true, false);
        }
        for (const ShowRequest& r : show)
            if (r.object == o.name)
                for (const GraspCandidate& c : o.cands)
                    if (c.id == r.id) {
                        std::printf("  requested:\n");
                        explain(o, c, true, true, r.direction);
                    }
    }
}

} // namespace

int main(int argc, char** argv) {
    int candidates = 100, threads = 2, nExplain = 1, restCandidates = 40;
    bool extra = false;
    std::string meshes = "elephant.off,homer.off,rotor.off";
    std::set<std::string> parts = {"sensitivity", "agreement", "disagreements", "rest", "cones"};
    std::vector<ShowRequest> show;
    std::set<std::string> only;
    const char* usage =
        "usage: physics_study [--candidates N] [--threads N] [--meshes a.off,b.off] [--only "
        "a,b]\n"
        "                     [--parts sensitivity,agreement,disagreements,rest,cones] [--explain "
        "N]\n"
        "                     [--rest-candidates N] [--show OBJECT:ID[:DIR],...] [--set K=V]\n"
        "                     [--extra]\n"
        "  --candidates N  selection.max_candidates per object (default 100)\n"
        "  --threads N     TBB threads (default 2)\n"
        "  --meshes LIST   CGAL data meshes (file names in data/meshes of libcgal-dev's "
        "data.tar.gz, or paths), fit to 0.1 m (default elephant.off,homer.off,rotor.off)\n"
        "  --only LIST     only these objects (names: sphere, cube, cylinder, mesh stems)\n"
        "  --parts LIST    which parts to run: sensitivity, agreement, disagreements, rest, cones\n"
        "                  (default: all; rest re-runs the first\n"
        "                  --rest-candidates N (40) candidates recorded over the whole hold)\n"
        "  --extra         sensitivity also over time_step, solver_iterations, finger_size and\n"
        "                  hold_time\n"
        "  --explain N     disagreements explained (with a replay) per object and kind "
        "(default 1)\n"
        "  --show LIST     also explain these candidates, e.g. cube:12,elephant:40:4 (replaying\n"
        "                  direction 4 = +z; default: the first failing direction)\n"
        "  --set KEY=VALUE override an option for the whole study (repeatable), e.g.\n"
        "                  --set physics.pad_radius=0\n";
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--candidates" && i + 1 < argc)
            candidates = std::max(1, std::atoi(argv[++i]));
        else if (a == "--threads" && i + 1 < argc)
            threads = std::max(1, std::atoi(argv[++i]));
        else if (a == "--meshes" && i + 1 < argc)
            meshes = argv[++i];
        else if (a == "--only" && i + 1 < argc) {
            for (const std::string& s : split(argv[++i], ','))
                only.insert(s);
        } else if (a == "--parts" && i + 1 < argc) {
            parts.clear();
            for (const std::string& s : split(argv[++i], ','))
                parts.insert(s);
        } else if (a == "--extra")
            extra = true;
        else if (a == "--rest-candidates" && i + 1 < argc)
            restCandidates = std::max(1, std::atoi(argv[++i]));
        else if (a == "--explain" && i + 1 < argc)
            nExplain = std::max(0, std::atoi(argv[++i]));
        else if (a == "--set" && i + 1 < argc) {
            const std::string kv = argv[++i];
            const auto eq = kv.find('=');
            if (eq == std::string::npos) {
                std::fprintf(stderr, "--set expects KEY=VALUE, got %s\n", kv.c_str());
                return 2;
            }
            nlohmann::json j;
            const std::string value = kv.substr(eq + 1);
            try {
                j[kv.substr(0, eq)] = nlohmann::json::parse(value);
            } catch (const std::exception&) {
                j[kv.substr(0, eq)] = value; // a string (an enum's choice)
            }
            try {
                gBase = configFromJson(j, gBase, "--set");
            } catch (const std::exception& e) {
                std::fprintf(stderr, "%s\n", e.what());
                return 2;
            }
        } else if (a == "--show" && i + 1 < argc) {
            for (const std::string& s : split(argv[++i], ',')) {
                const auto colon = s.find(':');
                if (colon != std::string::npos) {
                    ShowRequest r;
                    r.object = s.substr(0, colon);
                    r.id = std::atoll(s.c_str() + colon + 1);
                    const auto second = s.find(':', colon + 1);
                    if (second != std::string::npos)
                        r.direction = std::atoi(s.c_str() + second + 1);
                    show.push_back(r);
                }
            }
        } else {
            std::fprintf(a == "--help" || a == "-h" ? stdout : stderr, "%s", usage);
            return a == "--help" || a == "-h" ? 0 : 2;
        }
    }
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, threads);
    const auto tStart = Clock::now();

    std::vector<StudyObject> objs;
    for (const ObjectSource& s : demoObjects()) {
        StudyObject o;
        o.name = s.name;
        o.source = s;
        objs.push_back(std::move(o));
    }
    for (const std::string& m : split(meshes, ',')) {
        fs::path file = fs::exists(m) ? fs::path(m) : cgalMesh(m);
        if (file.empty()) {
            std::printf("%s: not found (libcgal-dev's data.tar.gz missing?)\n", m.c_str());
            continue;
        }
        StudyObject o;
        o.name = file.stem().string();
        o.source = ObjectSource{o.name, file, ""};
        o.fit = 0.1;
        objs.push_back(std::move(o));
    }
    if (!only.empty())
        objs.erase(std::remove_if(objs.begin(), objs.end(),
                                  [&](const StudyObject& o) { return !only.count(o.name); }),
                   objs.end());

    const Config& def = gBase;
    std::printf("physics_study: %d candidates per object, %d threads; defaults: finger %.3g m, "
                "pad %.3g m, grip %.3g N, density %.4g kg/m^3, mu %.2g, tolerances %.3g m / %.3g "
                "deg, dt %.3g s, %d iterations\n",
                candidates, threads, def.physics.finger_size, def.physics.pad_radius,
                def.physics.grip_force, def.physics.density, trialFriction(def, def.gripper.type),
                def.physics.max_translation, def.physics.max_rotation, def.physics.time_step,
                def.physics.solver_iterations);
    std::printf("\n%-12s %6s %6s %5s %6s %9s %8s %8s %8s %6s %8s %8s %8s %8s\n", "object", "tris",
                "closed", "model", "pieces", "vol/hull", "pcs/mesh", "model_s", "mass_kg", "cands",
                "select_s", "eval_s", "sim", "overlap");
    std::printf("(pcs/mesh = summed volume of the collision pieces / mesh volume; overlap = "
                "candidates whose fingertips start > 1 mm inside the collision model; then the "
                "outcomes in %% of trials held/slipped/rotated/escaped/missed)\n");
    std::vector<StudyObject> ok;
    for (StudyObject& o : objs) {
        if (!setUp(o, candidates))
            continue;
        analyseStarts(o);
        int overlapping = 0;
        for (double v : o.startOverlap)
            overlapping += v > 0.001;
        std::printf(
            "%-12s %6zu %6s %5s %6zu %9.3f %8.2f %8.3f %8.4f %6zu %8.2f %8.2f %8.3f %8d  %s\n",
            o.name.c_str(), o.prepared->mesh.mesh.faces.size(),
            o.prepared->mesh.report.closed ? "yes" : "no", o.model->kind().c_str(),
            o.model->pieces().size(), o.model->volumeRatio(), o.pieceVolumeRatio, o.modelSeconds,
            o.model->mass(), o.cands.size(), o.selectSeconds, o.evaluateSeconds, meanSim(o.cands),
            overlapping, breakdown(outcomes(o.cands)).c_str());
        std::fflush(stdout);
        ok.push_back(std::move(o));
    }
    objs = std::move(ok);

    if (parts.count("sensitivity")) {
        const auto t0 = Clock::now();
        sensitivity(objs, extra);
        std::printf("collision model builds (s, default + 3 densities):");
        for (const StudyObject& o : objs) {
            std::printf(" %s", o.name.c_str());
            for (double s : o.modelBuilds)
                std::printf(" %.2f", s);
            std::printf(";");
        }
        std::printf("\nsensitivity: %.1f s\n", secondsSince(t0));
    }
    if (parts.count("agreement")) {
        const auto t0 = Clock::now();
        agreement(objs, false);
        agreement(objs, true);
        startOverlaps(objs);
        std::printf("agreement: %.1f s\n", secondsSince(t0));
    }
    if (parts.count("cones")) {
        const auto t0 = Clock::now();
        coneOrientation(objs);
        std::printf("cones: %.1f s\n", secondsSince(t0));
    }
    if (parts.count("rest")) {
        const auto t0 = Clock::now();
        restCheck(objs, restCandidates);
        std::printf("rest check: %.1f s\n", secondsSince(t0));
    }
    if (parts.count("disagreements") || !show.empty()) {
        const auto t0 = Clock::now();
        disagreements(objs, nExplain, show);
        std::printf("disagreements: %.1f s\n", secondsSince(t0));
    }
    std::printf("\ntotal: %.1f s\n", secondsSince(tStart));
    return 0;
}
