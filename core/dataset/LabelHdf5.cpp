// The HDF5 label file (docs/DATASET.md, "HDF5 layout"), through the HDF5 C API. Names follow
// ACRONYM where they fit (grasps/transforms, grasps/qualities/<metric>); ragged lists are a flat
// dataset plus an offsets dataset of count + 1 entries. Views are appended to chunked,
// extendible datasets as they are rendered. Object modification times are not recorded, so the
// same object gives the same bytes. HDF5 types never leave this file.
#include "core/dataset/LabelFile.h"

#include "core/common/Error.h"
#include "core/dataset/Names.h"
#include "internal/Columns.h"

#include <hdf5.h>

#include <cmath>
#include <cstring>
#include <mutex>

namespace gf {

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

/// An HDF5 identifier closed with its own close function.
class Hid {
public:
    Hid() = default;
    Hid(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
    Hid(Hid&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
    Hid& operator=(Hid&& o) noexcept {
        reset();
        id_ = o.id_;
        close_ = o.close_;
        o.id_ = -1;
        return *this;
    }
    ~Hid() { reset(); }
    void reset() {
        if (id_ >= 0 && close_)
            close_(id_);
        id_ = -1;
    }
    hid_t get() const { return id_; }
    /// Give up ownership without closing.
    hid_t release() {
        const hid_t id = id_;
        id_ = -1;
        return id;
    }
    bool valid() const { return id_ >= 0; }
    operator hid_t() const { return id_; }

private:
    hid_t id_ = -1;
    herr_t (*close_)(hid_t) = nullptr;
};

/// HDF5 prints its error stack to stderr by default; we report our own errors instead.
void quietHdf5() {
    static std::once_flag once;
    std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

Hid stringType() {
    Hid t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    return t;
}

class Hdf5LabelWriter : public LabelWriter {
public:
    explicit Hdf5LabelWriter(const fs::path& file) : file_(file) {
        quietHdf5();
        Hid fcpl(H5Pcreate(H5P_FILE_CREATE), H5Pclose);
        H5Pset_obj_track_times(fcpl, 0);
        file_id_ = Hid(H5Fcreate(file.c_str(), H5F_ACC_TRUNC, fcpl, H5P_DEFAULT), H5Fclose);
        if (!file_id_.valid())
            fail("cannot create the HDF5 file");
        str_ = stringType();
    }

    void begin(const LabelIdentity& who, const json& record,
               const std::vector<GraspCandidate>& cands, const LabelExtras& extras) override {
        const detail::CandidateColumns k = detail::candidateColumns(who.gripper, cands, extras);
        c_ = k.c;
        status_ = detail::statusByRow(cands);
        attr(file_id_, "format", kLabelsFormat);
        attr(file_id_, "version", kDatasetVersion);
        attr(file_id_, "id", who.id);
        attr(file_id_, "name", displayUtf8(who.name));
        attr(file_id_, "source", displayUtf8(who.source));
        attr(file_id_, "sha256", who.sha256);
        attr(file_id_, "resume_key", displayUtf8(who.resumeKey));
        attr(file_id_, "gripper", who.gripper);
        stringScalar(file_id_, "object",
                     record.dump(-1, ' ', false, json::error_handler_t::replace));
        Hid g = group(file_id_, "grasps");
        const hsize_t n = k.n, c = hsize_t(k.c);
        ids(g, "ids", k.id, {n});
        doubles(g, "contacts", k.contacts, {n, c, 3});
        doubles(g, "normals", k.normals, {n, c, 3});
        doubles(g, "centers", k.center, {n, 3});
        doubles(g, "axes", k.axis, {n, 3});
        doubles(g, "approaches", k.approach, {n, 3});
        doubles(g, "transforms", k.transform, {n, 4, 4});
        if (k.hasWidth) {
            doubles(g, "widths", k.width, {n});
            strings(g, "modes", k.mode);
        }
        std::vector<int> flat;
        std::vector<long long> offsets{0};
        for (const auto& f : k.freeApproaches) {
            flat.insert(flat.end(), f.begin(), f.end());
            offsets.push_back((long long)flat.size());
        }
        ints(g, "free_approaches", flat, {hsize_t(flat.size())});
        longs(g, "free_approach_offsets", offsets, {hsize_t(offsets.size())});
        Hid q = group(g, "qualities");
        for (const auto& [name, col] : k.metrics)
            doubles(q, name.c_str(), col, {n});
        if (k.hasTrials) {
            Hid t = group(g, "trials");
            std::vector<long long> toff{0};
            std::vector<double> gravity, translation, rotation;
            std::vector<unsigned char> success;
            std::vector<std::string> result;
            for (const auto& ts : k.trials) {
                for (const auto& o : ts) {
                    gravity.insert(gravity.end(), {o.gravity.x(), o.gravity.y(), o.gravity.z()});
                    success.push_back(o.success ? 1 : 0);
                    result.push_back(o.result);
                    translation.push_back(o.translation);
                    rotation.push_back(o.rotation);
                }
                toff.push_back((long long)success.size());
            }
            const hsize_t T = success.size();
            longs(t, "offsets", toff, {hsize_t(toff.size())});
            doubles(t, "gravity", gravity, {T, 3});
            bytes(t, "success", success, {T});
            strings(t, "result", result);
            doubles(t, "translation", translation, {T});
            doubles(t, "rotation", rotation, {T});
        }
        strings(g, "status", k.status);
        std::vector<unsigned char> reviewed(k.reviewed.begin(), k.reviewed.end());
        bytes(g, "reviewed", reviewed, {n});

        views_ = group(file_id_, "views");
        vIndex_ = extendible(views_, "index", H5T_STD_I32LE, {}, 64);
        vT_ = extendible(views_, "T_world_camera", H5T_IEEE_F64LE, {4, 4}, 64);
        for (int f = 0; f < kFileKinds; ++f)
            vFiles_[f] = extendible(views_, kFileNames[f], str_, {}, 64);
        vNoise_ = extendible(views_, "noise", str_, {}, 64);
        vOffsets_ = extendible(views_, "grasp_offsets", H5T_STD_I64LE, {}, 64);
        vCand_ = extendible(views_, "grasp_candidates", H5T_STD_I32LE, {}, 4096);
        vPix_ = extendible(views_, "grasp_pixels", H5T_IEEE_F64LE, {hsize_t(c_), 2}, 1024);
        vVis_ = extendible(views_, "grasp_visible", H5T_STD_U8LE, {hsize_t(c_)}, 4096);
        vStatus_ = extendible(views_, "grasp_status", str_, {}, 4096);
        const long long zero = 0;
        append(vOffsets_, H5T_NATIVE_LLONG, 1, &zero, 0);
    }

    void addView(int index, const ViewFiles& files, const Isometry& T, const std::string& noise,
                 const std::vector<ViewGrasp>& grasps) override {
        const detail::ViewColumns v = detail::viewColumns(c_, grasps, status_);
        append(vIndex_, H5T_NATIVE_INT, 1, &index, views_n_);
        const std::vector<double> m = detail::matrixRows(T);
        append(vT_, H5T_NATIVE_DOUBLE, 1, m.data(), views_n_);
        const std::string* names[kFileKinds] = {&files.primary(), &files.png,      &files.exr,
                                                &files.points,    &files.cleanPng, &files.cleanExr};
        for (int f = 0; f < kFileKinds; ++f) {
            const char* p = names[f]->c_str();
            append(vFiles_[f], str_, 1, &p, views_n_);
        }
        const char* nz = noise.c_str();
        append(vNoise_, str_, 1, &nz, views_n_);
        if (v.g > 0) {
            append(vCand_, H5T_NATIVE_INT, v.g, v.candidate.data(), grasps_n_);
            append(vPix_, H5T_NATIVE_DOUBLE, v.g, v.pixels.data(), grasps_n_);
            std::vector<unsigned char> vis(v.visible.begin(), v.visible.end());
            append(vVis_, H5T_NATIVE_UCHAR, v.g, vis.data(), grasps_n_);
            std::vector<const char*> st;
            for (const auto& x : v.status)
                st.push_back(x.c_str());
            append(vStatus_, str_, v.g, st.data(), grasps_n_);
        }
        grasps_n_ += v.g;
        ++views_n_;
        const long long off = (long long)grasps_n_;
        append(vOffsets_, H5T_NATIVE_LLONG, 1, &off, views_n_);
    }

    void finish(const std::vector<FileRecord>& files, const LabelCounts& counts,
                const json& review) override {
        if (review.is_array() && !review.empty())
            stringScalar(file_id_, "review",
                         review.dump(-1, ' ', false, json::error_handler_t::replace));
        Hid g = group(file_id_, "files");
        std::vector<std::string> paths, shas;
        std::vector<long long> sizes;
        for (const auto& f : files) {
            paths.push_back(f.path);
            sizes.push_back(f.size);
            shas.push_back(f.sha256);
        }
        strings(g, "path", paths);
        longs(g, "size", sizes, {hsize_t(sizes.size())});
        strings(g, "sha256", shas);
        Hid cg = group(file_id_, "counts");
        const std::pair<const char*, long long> cs[] = {
            {"candidates", counts.candidates}, {"kept", counts.kept},
            {"pruned", counts.pruned},         {"reviewed", counts.reviewed},
            {"views", counts.views},           {"view_grasps", counts.viewGrasps}};
        for (const auto& [name, value] : cs)
            longs(cg, name, {value}, {});
        cg.reset();
        g.reset();
        vIndex_.reset();
        vT_.reset();
        for (auto& f : vFiles_)
            f.reset();
        vNoise_.reset();
        vOffsets_.reset();
        vCand_.reset();
        vPix_.reset();
        vVis_.reset();
        vStatus_.reset();
        views_.reset();
        str_.reset();
        errno = 0;
        const hid_t f = file_id_.release();
        const bool flushed = H5Fflush(f, H5F_SCOPE_GLOBAL) >= 0;
        const bool closed = H5Fclose(f) >= 0;
        if (!flushed || !closed)
            fail("write failed");
    }

private:
    static constexpr int kFileKinds = 6;
    static constexpr const char* kFileNames[kFileKinds] = {"file",   "png",       "exr",
                                                           "points", "clean_png", "clean_exr"};

    [[noreturn]] void fail(const std::string& what) const {
        // HDF5 reports "disk full" only deep in its error stack; errno still holds the reason.
        const int err = errno;
        throw WriteError(file_.string() + ": " + what +
                         (err ? std::string(" (") + std::strerror(err) + ")" : std::string()));
    }
    Hid group(hid_t loc, const char* name) {
        Hid gcpl(H5Pcreate(H5P_GROUP_CREATE), H5Pclose);
        H5Pset_obj_track_times(gcpl, 0);
        Hid g(H5Gcreate2(loc, name, H5P_DEFAULT, gcpl, H5P_DEFAULT), H5Gclose);
        if (!g.valid())
            fail(std::string("cannot create group ") + name);
        return g;
    }
    Hid dcpl(const std::vector<hsize_t>& dims, bool compress) {
        Hid p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        H5Pset_obj_track_times(p, 0);
        hsize_t total = 1;
        for (hsize_t d : dims)
            total *= d;
        if (compress && !dims.empty() && total >= 256) {
            std::vector<hsize_t> chunk = dims;
            const hsize_t row = total / dims[0];
            chunk[0] =
                std::max<hsize_t>(1, std::min<hsize_t>(dims[0], 65536 / std::max<hsize_t>(1, row)));
            H5Pset_chunk(p, int(chunk.size()), chunk.data());
            H5Pset_shuffle(p);
            H5Pset_deflate(p, 4);
        }
        return p;
    }
    void write(hid_t loc, const char* name, hid_t fileType, hid_t memType,
               const std::vector<hsize_t>& dims, const void* data, bool compress = true) {
        Hid space(dims.empty() ? H5Screate(H5S_SCALAR)
                               : H5Screate_simple(int(dims.size()), dims.data(), nullptr),
                  H5Sclose);
        Hid p = dcpl(dims, compress);
        Hid d(H5Dcreate2(loc, name, fileType, space, H5P_DEFAULT, p, H5P_DEFAULT), H5Dclose);
        if (!d.valid())
            fail(std::string("cannot create dataset ") + name);
        hsize_t total = 1;
        for (hsize_t x : dims)
            total *= x;
        if (total > 0 && H5Dwrite(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
            fail(std::string("cannot write dataset ") + name);
    }
    void doubles(hid_t loc, const char* name, const std::vector<double>& v,
                 const std::vector<hsize_t>& dims) {
        write(loc, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, dims, v.data());
    }
    void ints(hid_t loc, const char* name, const std::vector<int>& v,
              const std::vector<hsize_t>& dims) {
        write(loc, name, H5T_STD_I32LE, H5T_NATIVE_INT, dims, v.data());
    }
    void ids(hid_t loc, const char* name, const std::vector<CandidateId>& v,
             const std::vector<hsize_t>& dims) {
        write(loc, name, H5T_STD_I64LE, H5T_NATIVE_INT64, dims, v.data());
    }
    void longs(hid_t loc, const char* name, const std::vector<long long>& v,
               const std::vector<hsize_t>& dims) {
        write(loc, name, H5T_STD_I64LE, H5T_NATIVE_LLONG, dims, v.data());
    }
    void bytes(hid_t loc, const char* name, const std::vector<unsigned char>& v,
               const std::vector<hsize_t>& dims) {
        write(loc, name, H5T_STD_U8LE, H5T_NATIVE_UCHAR, dims, v.data());
    }
    void strings(hid_t loc, const char* name, const std::vector<std::string>& v) {
        std::vector<std::string> clean;
        std::vector<const char*> ptrs;
        clean.reserve(v.size());
        for (const auto& s : v)
            clean.push_back(displayUtf8(s));
        for (const auto& s : clean)
            ptrs.push_back(s.c_str());
        write(loc, name, str_, str_, {hsize_t(v.size())}, ptrs.data(), false);
    }
    void stringScalar(hid_t loc, const char* name, const std::string& s) {
        const char* p = s.c_str();
        write(loc, name, str_, str_, {}, &p, false);
    }
    void attr(hid_t loc, const char* name, const std::string& value) {
        Hid space(H5Screate(H5S_SCALAR), H5Sclose);
        Hid a(H5Acreate2(loc, name, str_, space, H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
        const char* p = value.c_str();
        if (!a.valid() || H5Awrite(a, str_, &p) < 0)
            fail(std::string("cannot write attribute ") + name);
    }
    /// A dataset of rows of shape `row`, starting empty, extended by append().
    Hid extendible(hid_t loc, const char* name, hid_t type, const std::vector<hsize_t>& row,
                   hsize_t chunkRows) {
        std::vector<hsize_t> dims{0}, maxd{H5S_UNLIMITED}, chunk{chunkRows};
        for (hsize_t r : row) {
            dims.push_back(r);
            maxd.push_back(r);
            chunk.push_back(r);
        }
        Hid space(H5Screate_simple(int(dims.size()), dims.data(), maxd.data()), H5Sclose);
        Hid p(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
        H5Pset_obj_track_times(p, 0);
        H5Pset_chunk(p, int(chunk.size()), chunk.data());
        if (!H5Tis_variable_str(type)) {
            H5Pset_shuffle(p);
            H5Pset_deflate(p, 4);
        }
        Hid d(H5Dcreate2(loc, name, type, space, H5P_DEFAULT, p, H5P_DEFAULT), H5Dclose);
        if (!d.valid())
            fail(std::string("cannot create dataset ") + name);
        return d;
    }
    /// Append `rows` rows at row `at` (the current length).
    void append(hid_t d, hid_t memType, std::size_t rows, const void* data, std::size_t at) {
        if (rows == 0)
            return;
        Hid space(H5Dget_space(d), H5Sclose);
        const int rank = H5Sget_simple_extent_ndims(space);
        std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
        H5Sget_simple_extent_dims(space, dims.data(), nullptr);
        std::vector<hsize_t> ext = dims;
        ext[0] = at + rows;
        if (H5Dset_extent(d, ext.data()) < 0)
            fail("cannot extend a view dataset");
        Hid fspace(H5Dget_space(d), H5Sclose);
        std::vector<hsize_t> start(std::size_t(rank), 0), count = dims;
        start[0] = at;
        count[0] = rows;
        H5Sselect_hyperslab(fspace, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
        Hid mspace(H5Screate_simple(rank, count.data(), nullptr), H5Sclose);
        if (H5Dwrite(d, memType, mspace, fspace, H5P_DEFAULT, data) < 0)
            fail("cannot write a view");
    }

    fs::path file_;
    Hid file_id_, str_, views_;
    Hid vIndex_, vT_, vFiles_[kFileKinds], vNoise_, vOffsets_, vCand_, vPix_, vVis_, vStatus_;
    int c_ = 2;
    detail::StatusByRow status_;
    std::size_t views_n_ = 0, grasps_n_ = 0;
};

// ---- reading ---------------------------------------------------------------------------------

class Hdf5In {
public:
    explicit Hdf5In(const fs::path& file) : file_(file) {
        quietHdf5();
        f_ = Hid(H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
        if (!f_.valid())
            throw IoError(file.string() + ": cannot be opened as HDF5");
        str_ = stringType();
    }
    [[noreturn]] void fail(const std::string& what) const {
        throw IoError(file_.string() + ": malformed label file (" + what + ")");
    }
    bool has(const char* path) const {
        return H5Lexists(f_, path, H5P_DEFAULT) > 0 && H5Oexists_by_name(f_, path, H5P_DEFAULT) > 0;
    }
    std::string attr(const char* name) const {
        Hid a(H5Aopen(f_, name, H5P_DEFAULT), H5Aclose);
        if (!a.valid())
            fail(std::string("no attribute ") + name);
        char* p = nullptr;
        if (H5Aread(a, str_, &p) < 0)
            fail(std::string("cannot read attribute ") + name);
        std::string s = p ? p : "";
        H5free_memory(p);
        return s;
    }
    std::vector<hsize_t> dims(const char* path) const {
        Hid d = open(path);
        Hid s(H5Dget_space(d), H5Sclose);
        const int rank = H5Sget_simple_extent_ndims(s);
        std::vector<hsize_t> v(std::size_t(std::max(rank, 0)));
        H5Sget_simple_extent_dims(s, v.data(), nullptr);
        return v;
    }
    template <class T> std::vector<T> read(const char* path, hid_t memType) const {
        Hid d = open(path);
        Hid s(H5Dget_space(d), H5Sclose);
        const hssize_t n = H5Sget_simple_extent_npoints(s);
        std::vector<T> v(std::size_t(std::max<hssize_t>(n, 0)));
        if (n > 0 && H5Dread(d, memType, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
            fail(std::string("cannot read ") + path);
        return v;
    }
    std::vector<double> doubles(const char* p) const { return read<double>(p, H5T_NATIVE_DOUBLE); }
    std::vector<int> ints(const char* p) const { return read<int>(p, H5T_NATIVE_INT); }
    std::vector<CandidateId> ids(const char* p) const {
        return read<CandidateId>(p, H5T_NATIVE_INT64);
    }
    std::vector<long long> longs(const char* p) const {
        return read<long long>(p, H5T_NATIVE_LLONG);
    }
    std::vector<unsigned char> bytes(const char* p) const {
        return read<unsigned char>(p, H5T_NATIVE_UCHAR);
    }
    std::vector<std::string> strings(const char* path) const {
        Hid d = open(path);
        Hid s(H5Dget_space(d), H5Sclose);
        const hssize_t n = H5Sget_simple_extent_npoints(s);
        std::vector<char*> ptrs(std::size_t(std::max<hssize_t>(n, 0)), nullptr);
        if (n > 0 && H5Dread(d, str_, H5S_ALL, H5S_ALL, H5P_DEFAULT, ptrs.data()) < 0)
            fail(std::string("cannot read ") + path);
        std::vector<std::string> out;
        for (char* p : ptrs)
            out.push_back(p ? p : "");
        if (n > 0)
            H5Dvlen_reclaim(str_, s, H5P_DEFAULT, ptrs.data());
        return out;
    }
    /// Member names of a group, in HDF5's name order.
    std::vector<std::string> members(const char* path) const {
        std::vector<std::string> names;
        Hid g(H5Gopen2(f_, path, H5P_DEFAULT), H5Gclose);
        if (!g.valid())
            return names;
        H5G_info_t info;
        H5Gget_info(g, &info);
        for (hsize_t i = 0; i < info.nlinks; ++i) {
            const ssize_t len =
                H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
            std::string name(std::size_t(std::max<ssize_t>(len, 0)), '\0');
            H5Lget_name_by_idx(g, ".", H5_INDEX_NAME, H5_ITER_INC, i, name.data(),
                               std::size_t(len) + 1, H5P_DEFAULT);
            names.push_back(name);
        }
        return names;
    }

private:
    Hid open(const char* path) const {
        Hid d(H5Dopen2(f_, path, H5P_DEFAULT), H5Dclose);
        if (!d.valid())
            fail(std::string("no dataset ") + path);
        return d;
    }
    fs::path file_;
    Hid f_, str_;
};

LabelSummary summaryOf(const Hdf5In& in, const fs::path& file) {
    LabelSummary s;
    s.format = in.attr("format");
    if (s.format != kLabelsFormat)
        throw IoError(file.string() + ": not a GraspForge label file (format \"" + s.format +
                      "\")");
    s.version = in.attr("version");
    if (!isReadableVersion(s.version))
        throw IoError(file.string() + ": label file version \"" + s.version +
                      "\" is not one this build reads (2.0, 2.1)");
    s.identity.id = in.attr("id");
    s.identity.name = in.attr("name");
    s.identity.source = in.attr("source");
    s.identity.sha256 = in.attr("sha256");
    s.identity.resumeKey = in.attr("resume_key");
    s.identity.gripper = in.attr("gripper");
    const auto one = [&](const char* p) {
        const auto v = in.longs(p);
        if (v.size() != 1)
            in.fail(std::string("bad ") + p);
        return v[0];
    };
    s.counts.candidates = one("counts/candidates");
    s.counts.kept = one("counts/kept");
    s.counts.pruned = one("counts/pruned");
    s.counts.reviewed = one("counts/reviewed");
    s.counts.views = one("counts/views");
    s.counts.viewGrasps = one("counts/view_grasps");
    const auto paths = in.strings("files/path");
    const auto sizes = in.longs("files/size");
    const auto shas = in.strings("files/sha256");
    if (paths.size() != sizes.size() || paths.size() != shas.size())
        in.fail("files/* differ in length");
    for (std::size_t i = 0; i < paths.size(); ++i)
        s.files.push_back({paths[i], sizes[i], shas[i]});
    return s;
}

} // namespace

namespace detail {

std::unique_ptr<LabelWriter> createHdf5Writer(const fs::path& file) {
    return std::make_unique<Hdf5LabelWriter>(file);
}

LabelSummary readHdf5Summary(const fs::path& file) {
    Hdf5In in(file);
    return summaryOf(in, file);
}

LabelData readHdf5Labels(const fs::path& file, bool skim) {
    // A skim (the review's open) leaves out the geometry, the poses, the trials and the
    // pixels: the datasets it does not read are neither read nor decompressed.
    Hdf5In in(file);
    LabelData d;
    d.summary = summaryOf(in, file);
    {
        const auto text = in.strings("object");
        if (text.size() != 1)
            in.fail("object");
        try {
            d.object = json::parse(text[0]);
        } catch (const std::exception& e) {
            in.fail(std::string("object: ") + e.what());
        }
    }
    const auto ids = in.ids("grasps/ids");
    const std::size_t n = ids.size();
    const auto cdims = in.dims("grasps/contacts");
    const std::size_t c = cdims.size() == 3 ? std::size_t(cdims[1]) : 0;
    auto geometry = [&](const char* name) {
        return skim ? std::vector<double>() : in.doubles(name);
    };
    const auto contacts = geometry("grasps/contacts");
    const auto normals = geometry("grasps/normals");
    const auto centers = geometry("grasps/centers");
    const auto axes = geometry("grasps/axes");
    const auto approaches = geometry("grasps/approaches");
    const auto transforms = geometry("grasps/transforms");
    const bool width = in.has("grasps/widths");
    const auto widths = width ? in.doubles("grasps/widths") : std::vector<double>();
    const auto modes = width ? in.strings("grasps/modes") : std::vector<std::string>();
    const auto freeFlat = in.ints("grasps/free_approaches");
    const auto freeOff = in.longs("grasps/free_approach_offsets");
    const auto status = in.strings("grasps/status");
    const auto reviewed = in.bytes("grasps/reviewed");
    if ((!skim &&
         (contacts.size() != n * c * 3 || normals.size() != n * c * 3 || centers.size() != n * 3 ||
          axes.size() != n * 3 || approaches.size() != n * 3 || transforms.size() != n * 16)) ||
        freeOff.size() != n + 1 || status.size() != n || reviewed.size() != n ||
        (width && (widths.size() != n || modes.size() != n)))
        in.fail("grasps/* differ in length");
    std::map<std::string, std::vector<double>> metrics;
    for (const auto& m : in.members("grasps/qualities")) {
        metrics[m] = in.doubles(("grasps/qualities/" + m).c_str());
        if (metrics[m].size() != n)
            in.fail("grasps/qualities/" + m + " has the wrong length");
    }
    const bool trials = !skim && in.has("grasps/trials");
    std::vector<long long> tOff;
    std::vector<double> tGrav, tTrans, tRot;
    std::vector<unsigned char> tSucc;
    std::vector<std::string> tRes;
    if (trials) {
        tOff = in.longs("grasps/trials/offsets");
        tGrav = in.doubles("grasps/trials/gravity");
        tSucc = in.bytes("grasps/trials/success");
        tRes = in.strings("grasps/trials/result");
        tTrans = in.doubles("grasps/trials/translation");
        tRot = in.doubles("grasps/trials/rotation");
        if (tOff.size() != n + 1 || tGrav.size() != tSucc.size() * 3)
            in.fail("grasps/trials/* differ in length");
    }
    auto v3 = [](const std::vector<double>& a, std::size_t i) {
        return Vec3(a[3 * i], a[3 * i + 1], a[3 * i + 2]);
    };
    for (std::size_t i = 0; i < n; ++i) {
        GraspCandidate g;
        g.id = ids[i];
        if (!skim) {
            for (std::size_t k = 0; k < c; ++k) {
                g.contacts.push_back(v3(contacts, i * c + k));
                g.normals.push_back(v3(normals, i * c + k));
            }
            g.center = v3(centers, i);
            g.axis = v3(axes, i);
            g.approach = v3(approaches, i);
            Mat4 T;
            for (int r = 0; r < 4; ++r)
                for (int q = 0; q < 4; ++q)
                    T(r, q) = transforms[i * 16 + std::size_t(r * 4 + q)];
            d.T_object_gripper.push_back(T);
        }
        if (width) {
            g.width = widths[i];
            g.mode = modes[i];
        }
        for (long long k = freeOff[i]; k < freeOff[i + 1]; ++k)
            g.freeApproaches.push_back(freeFlat.at(std::size_t(k)));
        for (const auto& [name, col] : metrics)
            g.metrics[name] = col[i];
        if (trials)
            for (long long k = tOff[i]; k < tOff[i + 1]; ++k) {
                const std::size_t q = std::size_t(k);
                TrialOutcome o;
                o.gravity = v3(tGrav, q);
                o.success = tSucc.at(q) != 0;
                o.result = tRes.at(q);
                o.translation = tTrans.at(q);
                o.rotation = tRot.at(q);
                g.trials.push_back(o);
            }
        g.status = status[i];
        d.reviewed.push_back(char(reviewed[i]));
        d.candidates.push_back(std::move(g));
    }
    const auto vIndex = in.ints("views/index");
    const auto vT = skim ? std::vector<double>() : in.doubles("views/T_world_camera");
    const auto vNoise = in.strings("views/noise");
    const auto vPng = in.strings("views/png"), vExr = in.strings("views/exr"),
               vPts = in.strings("views/points"), vCp = in.strings("views/clean_png"),
               vCe = in.strings("views/clean_exr");
    const auto vOff = in.longs("views/grasp_offsets");
    const auto vCand = in.ints("views/grasp_candidates");
    const auto vPix = skim ? std::vector<double>() : in.doubles("views/grasp_pixels");
    const auto vVis = skim ? std::vector<unsigned char>() : in.bytes("views/grasp_visible");
    const bool haveStatus = in.has("views/grasp_status"); // 2.1
    const auto vStatus = haveStatus ? in.strings("views/grasp_status") : std::vector<std::string>();
    const std::size_t V = vIndex.size();
    if ((!skim && (vT.size() != V * 16 || vPix.size() != vCand.size() * c * 2 ||
                   vVis.size() != vCand.size() * c)) ||
        vNoise.size() != V || vPng.size() != V || vOff.size() != V + 1 ||
        (haveStatus && vStatus.size() != vCand.size()))
        in.fail("views/* differ in length");
    for (std::size_t v = 0; v < V; ++v) {
        LabelView lv;
        lv.index = vIndex[v];
        lv.files = {vPng[v], vExr[v], vPts[v], vCp[v], vCe[v]};
        if (!skim)
            for (int r = 0; r < 4; ++r)
                for (int q = 0; q < 4; ++q)
                    lv.T_world_camera(r, q) = vT[v * 16 + std::size_t(r * 4 + q)];
        lv.noise = vNoise[v];
        for (long long k = vOff[v]; k < vOff[v + 1]; ++k) {
            const std::size_t q = std::size_t(k);
            lv.candidates.push_back(vCand.at(q));
            if (!skim) {
                std::vector<Vec2> px;
                std::vector<char> vis;
                for (std::size_t m = 0; m < c; ++m) {
                    px.emplace_back(vPix.at((q * c + m) * 2), vPix.at((q * c + m) * 2 + 1));
                    vis.push_back(char(vVis.at(q * c + m)));
                }
                lv.pixels.push_back(std::move(px));
                lv.visible.push_back(std::move(vis));
            }
            if (haveStatus)
                lv.status.push_back(vStatus[q]);
        }
        d.views.push_back(std::move(lv));
    }
    if (in.has("review")) {
        const auto text = in.strings("review");
        try {
            d.review = text.size() == 1 ? json::parse(text[0]) : json();
        } catch (const std::exception& e) {
            in.fail(std::string("review: ") + e.what());
        }
        if (!d.review.is_array())
            in.fail("review is not a list");
    }
    return d;
}

} // namespace detail

} // namespace gf
