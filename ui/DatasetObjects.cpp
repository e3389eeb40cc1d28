#include "ui/DatasetObjects.h"

#include "core/common/Error.h"
#include "core/dataset/ImageIO.h"
#include "core/options/Options.h"

#include <QObject>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace gf::ui {

namespace fs = std::filesystem;

Config datasetConfig(const ReviewDataset& ds) {
    try {
        return configFromJson(ds.manifestConfig());
    } catch (const std::exception&) {
        return Config(); // an older or foreign config: the mesh may load differently
    }
}

DatasetObject datasetObject(const ReviewDataset& ds, int o, bool geometry) {
    const ReviewObject& r = ds.objects()[std::size_t(o)];
    DatasetObject d;
    d.source.name = r.name.empty() ? r.id : r.name;
    d.source.id = r.id;
    if (r.source.rfind("builtin:", 0) == 0)
        d.source.builtin = r.source.substr(8);
    else
        d.source.file = r.source;
    // The geometry is read only now (the review opens only what it needs).
    const std::shared_ptr<const LabelData> full = geometry ? ds.fullLabels(o) : nullptr;
    const LabelData& labels = full ? *full : r.labels;
    auto sel = std::make_shared<SelectionResult>();
    sel->gripper = labels.summary.identity.gripper;
    sel->candidates = labels.candidates;
    for (std::size_t i = 0; i < sel->candidates.size(); ++i)
        sel->candidates[i].status = (r.state[i] & kReviewPruned) ? "pruned" : "kept";
    const nlohmann::json& rec = labels.object;
    if (rec.contains("funnel"))
        for (const auto& f : rec["funnel"]) {
            FilterStats s;
            s.name = f.value("filter", "");
            s.in = f.value("in", 0LL);
            s.out = f.value("out", 0LL);
            sel->funnel.push_back(s);
        }
    sel->survivedBeforeCap = rec.value("survived_before_cap", 0LL);
    sel->earlyStopped = rec.value("early_stopped", false);
    d.selection = sel;
    static const std::vector<LabelView> noViews;
    for (const LabelView& v : full ? full->views : noViews) {
        CameraPose p;
        p.index = v.index;
        p.T_world_camera.matrix() = v.T_world_camera;
        // The look-at point is not stored; the camera axis at the object's distance is.
        const Vec3 eye = p.T_world_camera.translation();
        const Vec3 com = rec.contains("center_of_mass")
                             ? Vec3(rec["center_of_mass"][0].get<double>(),
                                    rec["center_of_mass"][1].get<double>(),
                                    rec["center_of_mass"][2].get<double>())
                             : Vec3::Zero();
        const Vec3 axis = p.T_world_camera.linear().col(2);
        p.target = eye + axis * std::max(0.0, (com - eye).dot(axis));
        d.poses.push_back(p);
    }
    d.visibleViews = r.views;
    return d;
}

namespace {

std::string readAll(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
}

} // namespace

DatasetObjectFiles datasetObjectFiles(const ReviewDataset& ds, int o, const fs::path& meshDir) {
    const ReviewObject& r = ds.objects()[std::size_t(o)];
    std::vector<CandidateId> ids;
    for (const auto& c : r.labels.candidates)
        ids.push_back(c.id);
    return {ds.root(), meshDir, r.id, r.source, r.sha256, ds.fullLabels(o)->views, ids};
}

std::vector<MeshRecord> datasetMeshRecords(const ReviewDataset& ds) {
    std::vector<MeshRecord> out;
    out.reserve(ds.objects().size());
    for (const ReviewObject& r : ds.objects())
        out.push_back({r.source, r.sha256});
    return out;
}

LoadedDatasetObject loadDatasetObject(const DatasetObjectFiles& f, const Config& cfg) {
    LoadedDatasetObject out;
    ObjectSource src;
    src.name = f.id;
    src.id = f.id;
    if (f.source.rfind("builtin:", 0) == 0)
        src.builtin = f.source.substr(8);
    if (src.builtin.empty()) {
        out.mesh = locateMesh(f.source, f.sha256, f.root, f.meshDir);
        if (out.mesh.status == MeshStatus::Found) {
            src.file = out.mesh.path;
        } else if (out.mesh.status == MeshStatus::Changed) {
            out.meshProblem = QObject::tr("mesh %1 has changed since the export (its SHA-256 "
                                          "differs from the dataset's); it is not shown")
                                  .arg(QString::fromStdString(out.mesh.path.string()));
        } else {
            out.meshProblem =
                QObject::tr("mesh of %1 %2; its labels can still be reviewed in the table and "
                            "the depth view (File > Locate meshes… names a folder to look in)")
                    .arg(QString::fromStdString(f.id), QString::fromStdString(out.mesh.describe()));
        }
    }
    if (out.meshProblem.isEmpty()) {
        try {
            ObjectSession s(src);
            if (!src.file.empty())
                s.setContentDigest(f.sha256); // the lookup has just checked the file's bytes
            auto prep = s.prepared(cfg);
            if (!src.builtin.empty() && prep->sha256 != f.sha256)
                out.meshProblem = QObject::tr("built-in shape %1 differs from the one exported "
                                              "(another version); it is not shown")
                                      .arg(QString::fromStdString(src.builtin));
            else
                out.prepared = prep;
        } catch (const std::exception& e) {
            out.meshProblem = QString::fromStdString(e.what());
        }
    }
    // Depth images from the dataset's files; the grasps as the label file lists them.
    for (const LabelView& v : f.views) {
        auto vr = std::make_shared<ViewResult>();
        vr->pose.index = v.index;
        vr->pose.T_world_camera.matrix() = v.T_world_camera;
        const std::string& file = v.files.png;
        if (!file.empty()) {
            try {
                int w = 0, h = 0;
                const auto px = decodePng16(readAll(f.root / file), w, h);
                const double scale = cfg.export_.depth_scale;
                vr->noisy.width = w;
                vr->noisy.height = h;
                vr->noisy.depth.resize(px.size());
                for (std::size_t i = 0; i < px.size(); ++i)
                    vr->noisy.depth[i] = float(px[i] * scale);
            } catch (const std::exception& e) {
                out.viewProblem = QString::fromStdString(e.what());
            }
        }
        vr->clean = vr->noisy;
        for (std::size_t g = 0; g < v.candidates.size(); ++g) {
            ViewGrasp vg;
            vg.index = v.candidates[g]; // views name candidate rows
            vg.candidate = vg.index >= 0 && std::size_t(vg.index) < f.ids.size()
                               ? f.ids[std::size_t(vg.index)]
                               : -1;
            vg.pixels = v.pixels[g];
            for (char b : v.visible[g]) {
                ContactVisibility cv;
                cv.inFront = cv.inImage = cv.rayHit = cv.onDepth = b != 0;
                vg.visibility.push_back(cv);
            }
            vr->grasps.push_back(std::move(vg));
        }
        out.views[v.index] = vr;
    }
    return out;
}

} // namespace gf::ui
