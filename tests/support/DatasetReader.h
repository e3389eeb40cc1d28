// A small reader of the dataset layout (docs/DATASET.md) for tests, written independently of
// core/dataset's reader: manifest and label files in both formats (JSON through nlohmann, HDF5
// through its C API), camera-frame grasps derived from T_world_camera, and a check of every file
// a manifest references against its label file's record.
#pragma once

#include "core/common/Sha256.h"

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <hdf5.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace gftest {

using Vec3 = Eigen::Vector3d;
using Vec2 = Eigen::Vector2d;
using Mat4 = Eigen::Matrix4d;

struct Candidate {
    long long id = -1; ///< 53-bit, content-derived
    std::vector<Vec3> contacts, normals;
    Vec3 center, axis, approach;
    Mat4 T_object_gripper;
    bool hasWidth = false;
    double width = 0;
    std::string mode;
    std::vector<int> freeApproaches;
    std::map<std::string, double> metrics; ///< NaN for null
    int trials = 0;
    std::vector<bool> trialSuccess;
    std::string status;
    bool reviewed = false;
};

struct ViewGrasp {
    int candidate = -1; ///< the candidate's row in Labels::candidates (not its id)
    std::vector<Vec2> pixels;
    std::vector<bool> visible;
};

struct View {
    int index = 0;
    std::string png, exr, points;
    Mat4 T_world_camera;
    std::string noise;
    std::vector<ViewGrasp> grasps;
};

struct FileRec {
    std::string path, sha256;
    long long size = 0;
};

struct Labels {
    std::string format, version, id, name, source, sha256, resumeKey, gripper;
    nlohmann::json object;
    std::vector<Candidate> candidates;
    std::vector<View> views;
    std::vector<FileRec> files;
    std::map<std::string, long long> counts;
};

inline std::string slurpFile(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::ostringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

namespace detail {

inline Vec3 v3(const nlohmann::json& j) {
    return {j.at(0).get<double>(), j.at(1).get<double>(), j.at(2).get<double>()};
}
inline Mat4 m4(const nlohmann::json& j) {
    Mat4 m;
    for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
            m(r, c) = j.at(r).at(c).get<double>();
    return m;
}

inline Labels readJson(const std::filesystem::path& file) {
    const nlohmann::json j = nlohmann::json::parse(slurpFile(file));
    Labels L;
    L.format = j.at("format");
    L.version = j.at("version");
    L.id = j.at("id");
    L.name = j.at("name");
    L.source = j.at("source");
    L.sha256 = j.at("sha256");
    L.resumeKey = j.at("resume_key");
    L.gripper = j.at("gripper");
    L.object = j.at("object");
    const auto& c = j.at("candidates");
    for (std::size_t i = 0; i < c.at("count").get<std::size_t>(); ++i) {
        Candidate k;
        k.id = c["id"][i];
        for (const auto& p : c["contacts"][i])
            k.contacts.push_back(v3(p));
        for (const auto& p : c["normals"][i])
            k.normals.push_back(v3(p));
        k.center = v3(c["center"][i]);
        k.axis = v3(c["axis"][i]);
        k.approach = v3(c["approach"][i]);
        k.T_object_gripper = m4(c["T_object_gripper"][i]);
        if (c.contains("width")) {
            k.hasWidth = true;
            k.width = c["width"][i];
            k.mode = c["mode"][i];
        }
        k.freeApproaches = c["free_approaches"][i].get<std::vector<int>>();
        for (auto it = c["metrics"].begin(); it != c["metrics"].end(); ++it)
            k.metrics[it.key()] = it.value()[i].is_null() ? NAN : it.value()[i].get<double>();
        if (c.contains("trials")) {
            k.trials = int(c["trials"]["success"][i].size());
            for (const auto& s : c["trials"]["success"][i])
                k.trialSuccess.push_back(s.get<bool>());
        }
        k.status = c["status"][i];
        k.reviewed = c["reviewed"][i];
        L.candidates.push_back(k);
    }
    for (const auto& v : j.at("views")) {
        View w;
        w.index = v["view"];
        w.png = v.value("png", "");
        w.exr = v.value("exr", "");
        w.points = v.value("points", "");
        w.T_world_camera = m4(v["T_world_camera"]);
        w.noise = v["noise"];
        const auto& g = v["grasps"];
        for (std::size_t q = 0; q < g["candidate"].size(); ++q) {
            ViewGrasp vg;
            vg.candidate = g["candidate"][q];
            for (const auto& p : g["pixels"][q])
                vg.pixels.emplace_back(p[0].get<double>(), p[1].get<double>());
            for (const auto& b : g["visible"][q])
                vg.visible.push_back(b.get<bool>());
            w.grasps.push_back(vg);
        }
        L.views.push_back(w);
    }
    for (const auto& f : j.at("files"))
        L.files.push_back({f["path"], f["sha256"], f["size"].get<long long>()});
    for (auto it = j.at("counts").begin(); it != j.at("counts").end(); ++it)
        L.counts[it.key()] = it.value().get<long long>();
    return L;
}

class H5 {
public:
    explicit H5(const std::filesystem::path& p) {
        H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
        f_ = H5Fopen(p.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (f_ < 0)
            throw std::runtime_error(p.string() + ": not HDF5");
        str_ = H5Tcopy(H5T_C_S1);
        H5Tset_size(str_, H5T_VARIABLE);
        H5Tset_cset(str_, H5T_CSET_UTF8);
    }
    ~H5() {
        H5Tclose(str_);
        H5Fclose(f_);
    }
    bool has(const std::string& path) const { return H5Lexists(f_, path.c_str(), H5P_DEFAULT) > 0; }
    std::string attr(const char* name) const {
        const hid_t a = H5Aopen(f_, name, H5P_DEFAULT);
        char* p = nullptr;
        H5Aread(a, str_, &p);
        std::string s = p ? p : "";
        H5free_memory(p);
        H5Aclose(a);
        return s;
    }
    std::vector<double> num(const std::string& path) const {
        return read<double>(path, H5T_NATIVE_DOUBLE);
    }
    std::vector<long long> ints(const std::string& path) const {
        return read<long long>(path, H5T_NATIVE_LLONG);
    }
    std::vector<std::string> str(const std::string& path) const {
        const hid_t d = H5Dopen2(f_, path.c_str(), H5P_DEFAULT);
        if (d < 0)
            throw std::runtime_error("no dataset " + path);
        const hid_t s = H5Dget_space(d);
        const hssize_t n = H5Sget_simple_extent_npoints(s);
        std::vector<char*> ptrs(static_cast<std::size_t>(n), nullptr);
        if (n > 0)
            H5Dread(d, str_, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data());
        std::vector<std::string> out;
        for (char* p : ptrs)
            out.push_back(p ? p : "");
        if (n > 0)
            H5Dvlen_reclaim(str_, s, H5P_DEFAULT, ptrs.data());
        H5Sclose(s);
        H5Dclose(d);
        return out;
    }
    std::vector<std::string> members(const std::string& path) const {
        std::vector<std::string> names;
        const hid_t g = H5Gopen2(f_, path.c_str(), H5P_DEFAULT);
        H5G_info_t info;
        H5Gget_info(g, &info);
        for (hsize_t i = 0; i < info.nlinks; ++i) {
            char buf[256] = {};
            H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, buf, sizeof buf, H5P_DEFAULT);
            names.push_back(buf);
        }
        H5Gclose(g);
        return names;
    }

private:
    template <class T> std::vector<T> read(const std::string& path, hid_t type) const {
        const hid_t d = H5Dopen2(f_, path.c_str(), H5P_DEFAULT);
        if (d < 0)
            throw std::runtime_error("no dataset " + path);
        const hid_t s = H5Dget_space(d);
        const hssize_t n = H5Sget_simple_extent_npoints(s);
        std::vector<T> v(static_cast<std::size_t>(n));
        if (n > 0)
            H5Dread(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
        H5Sclose(s);
        H5Dclose(d);
        return v;
    }
    hid_t f_ = -1, str_ = -1;
};

inline Labels readHdf5(const std::filesystem::path& file) {
    const H5 h(file);
    Labels L;
    L.format = h.attr("format");
    L.version = h.attr("version");
    L.id = h.attr("id");
    L.name = h.attr("name");
    L.source = h.attr("source");
    L.sha256 = h.attr("sha256");
    L.resumeKey = h.attr("resume_key");
    L.gripper = h.attr("gripper");
    L.object = nlohmann::json::parse(h.str("object").at(0));
    const auto ids = h.ints("grasps/ids");
    const std::size_t n = ids.size();
    const auto C = h.num("grasps/contacts"), N = h.num("grasps/normals"),
               ce = h.num("grasps/centers"), ax = h.num("grasps/axes"),
               ap = h.num("grasps/approaches"), T = h.num("grasps/transforms");
    const std::size_t k = n ? C.size() / (3 * n) : 0;
    const bool width = h.has("grasps/widths");
    const auto W = width ? h.num("grasps/widths") : std::vector<double>();
    const auto M = width ? h.str("grasps/modes") : std::vector<std::string>();
    const auto fa = h.ints("grasps/free_approaches"), fo = h.ints("grasps/free_approach_offsets");
    const auto st = h.str("grasps/status");
    const auto rv = h.ints("grasps/reviewed");
    std::map<std::string, std::vector<double>> q;
    for (const auto& m : h.members("grasps/qualities"))
        q[m] = h.num("grasps/qualities/" + m);
    const bool trials = h.has("grasps/trials");
    const auto to = trials ? h.ints("grasps/trials/offsets") : std::vector<long long>();
    const auto ts = trials ? h.ints("grasps/trials/success") : std::vector<long long>();
    for (std::size_t i = 0; i < n; ++i) {
        Candidate c;
        c.id = ids[i];
        for (std::size_t m = 0; m < k; ++m) {
            c.contacts.emplace_back(C[(i * k + m) * 3], C[(i * k + m) * 3 + 1],
                                    C[(i * k + m) * 3 + 2]);
            c.normals.emplace_back(N[(i * k + m) * 3], N[(i * k + m) * 3 + 1],
                                   N[(i * k + m) * 3 + 2]);
        }
        c.center = Vec3(ce[3 * i], ce[3 * i + 1], ce[3 * i + 2]);
        c.axis = Vec3(ax[3 * i], ax[3 * i + 1], ax[3 * i + 2]);
        c.approach = Vec3(ap[3 * i], ap[3 * i + 1], ap[3 * i + 2]);
        for (int r = 0; r < 4; ++r)
            for (int s = 0; s < 4; ++s)
                c.T_object_gripper(r, s) = T[i * 16 + std::size_t(r * 4 + s)];
        if (width) {
            c.hasWidth = true;
            c.width = W[i];
            c.mode = M[i];
        }
        for (long long x = fo[i]; x < fo[i + 1]; ++x)
            c.freeApproaches.push_back(int(fa[std::size_t(x)]));
        for (const auto& [name, col] : q)
            c.metrics[name] = col[i];
        if (trials) {
            c.trials = int(to[i + 1] - to[i]);
            for (long long x = to[i]; x < to[i + 1]; ++x)
                c.trialSuccess.push_back(ts[std::size_t(x)] != 0);
        }
        c.status = st[i];
        c.reviewed = rv[i] != 0;
        L.candidates.push_back(c);
    }
    const auto vi = h.ints("views/index");
    const auto vT = h.num("views/T_world_camera");
    const auto vpng = h.str("views/png"), vexr = h.str("views/exr"), vpts = h.str("views/points"),
               vnoise = h.str("views/noise");
    const auto off = h.ints("views/grasp_offsets"), cand = h.ints("views/grasp_candidates");
    const auto pix = h.num("views/grasp_pixels");
    const auto vis = h.ints("views/grasp_visible");
    for (std::size_t v = 0; v < vi.size(); ++v) {
        View w;
        w.index = int(vi[v]);
        w.png = vpng[v];
        w.exr = vexr[v];
        w.points = vpts[v];
        w.noise = vnoise[v];
        for (int r = 0; r < 4; ++r)
            for (int s = 0; s < 4; ++s)
                w.T_world_camera(r, s) = vT[v * 16 + std::size_t(r * 4 + s)];
        for (long long g = off[v]; g < off[v + 1]; ++g) {
            ViewGrasp vg;
            vg.candidate = int(cand[std::size_t(g)]);
            for (std::size_t m = 0; m < k; ++m) {
                vg.pixels.emplace_back(pix[(std::size_t(g) * k + m) * 2],
                                       pix[(std::size_t(g) * k + m) * 2 + 1]);
                vg.visible.push_back(vis[std::size_t(g) * k + m] != 0);
            }
            w.grasps.push_back(vg);
        }
        L.views.push_back(w);
    }
    const auto fp = h.str("files/path"), fs = h.str("files/sha256");
    const auto fz = h.ints("files/size");
    for (std::size_t i = 0; i < fp.size(); ++i)
        L.files.push_back({fp[i], fs[i], fz[i]});
    for (const auto& m : h.members("counts"))
        L.counts[m] = h.ints("counts/" + m).at(0);
    return L;
}

} // namespace detail

inline Labels readLabelFile(const std::filesystem::path& file) {
    return file.extension() == ".h5" ? detail::readHdf5(file) : detail::readJson(file);
}

/// A visible grasp in the camera frame: T_world_camera^-1 applied to its candidate.
struct CameraGrasp {
    std::vector<Vec3> contacts, normals;
    Vec3 center, axis, approach;
    Mat4 T_camera_gripper;
};

inline CameraGrasp toCamera(const Candidate& c, const Mat4& T_world_camera) {
    const Mat4 Tcw = T_world_camera.inverse();
    const Eigen::Matrix3d R = Tcw.topLeftCorner<3, 3>();
    const Vec3 t = Tcw.topRightCorner<3, 1>();
    CameraGrasp g;
    for (const Vec3& p : c.contacts)
        g.contacts.push_back(R * p + t);
    for (const Vec3& n : c.normals)
        g.normals.push_back(R * n);
    g.center = R * c.center + t;
    g.axis = R * c.axis;
    g.approach = R * c.approach;
    g.T_camera_gripper = Tcw * c.T_object_gripper;
    return g;
}

/// Every problem with the files a manifest references: the label file against the manifest's
/// size and SHA-256, each image against the label file's record, and the manifest's image list
/// against the label's. Empty = consistent.
inline std::vector<std::string> verifyDataset(const std::filesystem::path& out) {
    std::vector<std::string> problems;
    const nlohmann::json m = nlohmann::json::parse(slurpFile(out / "dataset.json"));
    auto check = [&](const std::string& rel, long long size, const std::string& sha) {
        const std::filesystem::path p = out / rel;
        std::error_code ec;
        if (!std::filesystem::is_regular_file(p, ec)) {
            problems.push_back(rel + ": missing");
            return false;
        }
        if ((long long)std::filesystem::file_size(p) != size || gf::sha256File(p) != sha) {
            problems.push_back(rel + ": content differs from its record");
            return false;
        }
        return true;
    };
    for (const auto& o : m.at("objects")) {
        const auto& l = o.at("labels");
        if (!check(l.at("path"), l.at("size"), l.at("sha256")))
            continue;
        const Labels L = readLabelFile(out / l.at("path").get<std::string>());
        if (L.id != o.at("id"))
            problems.push_back(L.id + ": label id differs from the manifest's");
        std::vector<std::string> listed;
        for (const FileRec& f : L.files) {
            check(f.path, f.size, f.sha256);
            listed.push_back(f.path);
        }
        if (listed != o.at("images").get<std::vector<std::string>>())
            problems.push_back(L.id + ": manifest image list differs from the label's");
    }
    // The gripper's body mesh, a recorded file like the label files and images.
    for (const auto& g : m.at("grippers"))
        if (g.contains("body")) {
            const auto& mesh = g.at("body").at("mesh");
            check(mesh.at("path"), mesh.at("size"), mesh.at("sha256"));
        }
    return problems;
}

} // namespace gftest
