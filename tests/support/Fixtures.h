// A prepared test object: mesh, Embree scene and surface samples, built the way the pipeline
// builds them. Shared by the core tests of the grippers and metrics.
#pragma once

#include "core/geometry/RayScene.h"
#include "core/mesh/Mesh.h"
#include "core/options/Config.h"
#include "core/sampling/Sampler.h"

#include <cstdint>
#include <memory>

namespace gftest {

/// The scene references the mesh, so both live on the heap and never move.
struct Object {
    std::unique_ptr<gf::PreparedMesh> mesh;
    std::unique_ptr<gf::RayScene> scene;
    gf::SampleSet samples;
};

/// Prepare `m` (density in kg/m^3) and draw `count` samples (none when 0) with `seed`.
inline Object makeObject(gf::TriMesh m, int count, std::uint64_t seed = 1, double density = 500.0) {
    Object o;
    gf::PrepareOptions po;
    po.density = density;
    o.mesh = std::make_unique<gf::PreparedMesh>(gf::prepareMesh(std::move(m), po, "test"));
    o.scene = std::make_unique<gf::RayScene>(o.mesh->mesh);
    if (count > 0) {
        gf::Config cfg;
        cfg.sampling.count = count;
        o.samples = gf::sampleSurface(*o.mesh, cfg.sampling, seed);
    }
    return o;
}

} // namespace gftest
