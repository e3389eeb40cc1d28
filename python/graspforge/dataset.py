"""Reading a GraspForge dataset (layout 2.0, docs/DATASET.md): the manifest, one label file per
object (JSON or HDF5), depth images and point clouds.

Opening reads only the manifest; an object's label file is read the first time its candidates or
views are asked for (and kept in a small cache), so a manifest of any size opens at once.
"""

import builtins
import collections
import hashlib
import json
import math
import os

import numpy as np

from . import _exr

FORMAT = "graspforge-dataset"
LABEL_FORMAT = "graspforge-labels"
SUPPORTED_MAJOR = "2"


class DatasetError(ValueError):
    """A dataset that does not read as docs/DATASET.md describes (names the file and key)."""


class MetricDict(dict):
    """name -> value; an unknown name says which names there are."""

    def __missing__(self, key):
        raise KeyError(f"no metric {key!r}; this dataset has {sorted(self)}")


def _load_json(path):
    try:
        with builtins.open(path, "rb") as f:
            return json.loads(f.read().decode("utf-8"))
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except (UnicodeDecodeError, json.JSONDecodeError) as e:
        raise DatasetError(f"{path}: not valid JSON ({e})") from None


def _key(doc, key, path, where=""):
    try:
        return doc[key]
    except (KeyError, TypeError):
        raise DatasetError(f"{path}: missing key {where}{key!r}") from None


def _float_array(values, shape_tail, path, key):
    """JSON numbers as float64 with the given trailing shape, also when there are none."""
    try:
        a = np.array(values, dtype=np.float64)
    except (TypeError, ValueError):
        raise DatasetError(f"{path}: {key} is not a regular array of numbers") from None
    if a.size == 0:
        return np.zeros((0,) + tuple(shape_tail))
    if tuple(a.shape[1:]) != tuple(shape_tail):
        raise DatasetError(f"{path}: {key} has shape {a.shape}, expected (N, "
                           f"{', '.join(map(str, shape_tail))})")
    return a


def _metric_column(values, n, path, name):
    col = np.array([math.nan if v is None else float(v) for v in values], dtype=np.float64)
    if col.shape != (n,):
        raise DatasetError(f"{path}: metric {name!r} has {col.size} values for {n} candidates")
    return col


# ---- label files ------------------------------------------------------------------------------


class Candidates:
    """An object's grasp candidates, once, in the object frame, as columns sharing one index (the
    candidate's row; `ids` holds the content-derived ids). N candidates, C = contacts_per_grasp contacts each (2 parallel jaw, 1 vacuum,
    3 three finger)."""

    def __init__(self, **columns):
        self.__dict__.update(columns)

    def __len__(self):
        return int(self.ids.shape[0])

    def metric(self, name):
        """One metric's column (NaN where it is undefined for a candidate)."""
        return self.metrics[name]

    def free_approaches_of(self, i):
        return self.free_approaches[self.free_approach_offsets[i]:self.free_approach_offsets[i + 1]]

    def trials_of(self, i):
        """The simulated trials of candidate i ({gravity, success, result, translation,
        rotation}), or None when the dataset has none."""
        if self.trials is None:
            return None
        a, b = self.trials["offsets"][i], self.trials["offsets"][i + 1]
        return {k: v[a:b] for k, v in self.trials.items() if k != "offsets"}


def _offsets(lengths):
    off = np.zeros(len(lengths) + 1, dtype=np.int64)
    np.cumsum(lengths, out=off[1:])
    return off


def _candidates_from_json(c, path):
    n = int(_key(c, "count", path, "candidates."))
    k = int(_key(c, "contacts_per_grasp", path, "candidates."))
    get = lambda key: _key(c, key, path, "candidates.")  # noqa: E731
    fa = [list(x) for x in get("free_approaches")]
    trials = None
    if "trials" in c:
        t = c["trials"]
        lengths = [len(s) for s in t["success"]]
        flat = lambda key: [x for row in t[key] for x in row]  # noqa: E731
        trials = {
            "offsets": _offsets(lengths),
            "gravity": np.array(flat("gravity"), dtype=np.float64).reshape(-1, 3),
            "success": np.array(flat("success"), dtype=bool),
            "result": np.array(flat("result"), dtype=object),
            "translation": np.array(flat("translation"), dtype=np.float64),
            "rotation": np.array(flat("rotation"), dtype=np.float64),
        }
    cols = Candidates(
        contacts_per_grasp=k,
        ids=np.array(get("id"), dtype=np.int64).reshape(-1),
        contacts=_float_array(get("contacts"), (k, 3), path, "candidates.contacts"),
        normals=_float_array(get("normals"), (k, 3), path, "candidates.normals"),
        center=_float_array(get("center"), (3,), path, "candidates.center"),
        axis=_float_array(get("axis"), (3,), path, "candidates.axis"),
        approach=_float_array(get("approach"), (3,), path, "candidates.approach"),
        T_object_gripper=_float_array(get("T_object_gripper"), (4, 4), path,
                                      "candidates.T_object_gripper"),
        width=np.array(c["width"], dtype=np.float64) if "width" in c else None,
        mode=np.array(c["mode"], dtype=object) if "mode" in c else None,
        free_approaches=np.array([x for row in fa for x in row], dtype=np.int64),
        free_approach_offsets=_offsets([len(row) for row in fa]),
        metrics=MetricDict({name: _metric_column(v, n, path, name)
                            for name, v in get("metrics").items()}),
        trials=trials,
        status=np.array(get("status"), dtype=object),
        reviewed=np.array(get("reviewed"), dtype=bool),
    )
    if len(cols) != n:
        raise DatasetError(f"{path}: candidates.count is {n} but candidates.id has {len(cols)}")
    return cols


def _views_from_json(views, k, path):
    out = []
    for v in views:
        g = _key(v, "grasps", path, "views[].")
        out.append({
            "index": int(_key(v, "view", path, "views[].")),
            "file": v.get("file"),
            **{key: v.get(key) for key in ("png", "exr", "points", "clean_png", "clean_exr")},
            "T_world_camera": np.array(_key(v, "T_world_camera", path, "views[]."), dtype=np.float64),
            "noise": v.get("noise", "none"),
            "candidates": np.array(g["candidate"], dtype=np.int64).reshape(-1),
            "pixels": _float_array(g["pixels"], (k, 2), path, "views[].grasps.pixels"),
            "visible": np.array(g["visible"], dtype=bool).reshape(-1, k),
        })
    return out


def _read_json_labels(path):
    doc = _load_json(path)
    if doc.get("format") != LABEL_FORMAT:
        raise DatasetError(f"{path}: format is {doc.get('format')!r}, expected {LABEL_FORMAT!r}")
    cand = _candidates_from_json(_key(doc, "candidates", path), path)
    return {
        "id": doc.get("id"),
        "gripper": doc.get("gripper"),
        "object": _key(doc, "object", path),
        "candidates": cand,
        "views": _views_from_json(_key(doc, "views", path), cand.contacts_per_grasp, path),
        "files": doc.get("files", []),
        "counts": doc.get("counts", {}),
    }


def _h5py():
    try:
        import h5py
    except ImportError:
        raise ImportError(
            "this dataset's label files are HDF5 (export.labels = hdf5): reading them needs h5py "
            "(Debian: apt-get install python3-h5py; pip: pip install h5py)") from None
    return h5py


def _read_hdf5_labels(path):
    h5py = _h5py()
    try:
        f = h5py.File(path, "r")
    except FileNotFoundError:
        raise FileNotFoundError(f"{path}: no such file") from None
    except OSError as e:
        raise DatasetError(f"{path}: not a readable HDF5 file ({e})") from None
    with f:
        def arr(name, dtype=None):
            if name not in f:
                raise DatasetError(f"{path}: missing dataset {name!r}")
            a = f[name][()]
            return a if dtype is None else np.asarray(a, dtype=dtype)

        def strings(name):
            if name not in f:
                raise DatasetError(f"{path}: missing dataset {name!r}")
            return np.array(list(f[name].asstr()[()]), dtype=object)

        if f.attrs.get("format") != LABEL_FORMAT:
            raise DatasetError(f"{path}: format attribute is {f.attrs.get('format')!r}, "
                               f"expected {LABEL_FORMAT!r}")
        contacts = arr("grasps/contacts", np.float64)
        k = contacts.shape[1] if contacts.ndim == 3 else 0
        n = contacts.shape[0]
        trials = None
        if "grasps/trials" in f:
            trials = {
                "offsets": arr("grasps/trials/offsets", np.int64),
                "gravity": arr("grasps/trials/gravity", np.float64).reshape(-1, 3),
                "success": arr("grasps/trials/success").astype(bool),
                "result": strings("grasps/trials/result"),
                "translation": arr("grasps/trials/translation", np.float64),
                "rotation": arr("grasps/trials/rotation", np.float64),
            }
        q = f["grasps/qualities"] if "grasps/qualities" in f else {}
        cand = Candidates(
            contacts_per_grasp=k,
            ids=arr("grasps/ids", np.int64),
            contacts=contacts,
            normals=arr("grasps/normals", np.float64),
            center=arr("grasps/centers", np.float64).reshape(n, 3),
            axis=arr("grasps/axes", np.float64).reshape(n, 3),
            approach=arr("grasps/approaches", np.float64).reshape(n, 3),
            T_object_gripper=arr("grasps/transforms", np.float64).reshape(n, 4, 4),
            width=arr("grasps/widths", np.float64) if "grasps/widths" in f else None,
            mode=strings("grasps/modes") if "grasps/modes" in f else None,
            free_approaches=arr("grasps/free_approaches", np.int64),
            free_approach_offsets=arr("grasps/free_approach_offsets", np.int64),
            metrics=MetricDict({name: np.asarray(q[name][()], dtype=np.float64) for name in q}),
            trials=trials,
            status=strings("grasps/status"),
            reviewed=arr("grasps/reviewed").astype(bool),
        )
        index = arr("views/index", np.int64)
        T = arr("views/T_world_camera", np.float64).reshape(-1, 4, 4)
        files = {key: strings("views/" + key)
                 for key in ("file", "png", "exr", "points", "clean_png", "clean_exr")}
        noise = strings("views/noise")
        off = arr("views/grasp_offsets", np.int64)
        gc = arr("views/grasp_candidates", np.int64)
        gp = arr("views/grasp_pixels", np.float64).reshape(-1, k, 2)
        gv = arr("views/grasp_visible").astype(bool).reshape(-1, k)
        views = []
        for v in range(index.shape[0]):
            views.append({
                "index": int(index[v]),
                **{key: (col[v] or None) for key, col in files.items()},
                "T_world_camera": T[v],
                "noise": noise[v],
                "candidates": gc[off[v]:off[v + 1]],
                "pixels": gp[off[v]:off[v + 1]],
                "visible": gv[off[v]:off[v + 1]],
            })
        record = {
            "path": list(f["files/path"].asstr()[()]) if "files/path" in f else [],
            "size": list(f["files/size"][()]) if "files/size" in f else [],
            "sha256": list(f["files/sha256"].asstr()[()]) if "files/sha256" in f else [],
        }
        return {
            "id": f.attrs.get("id"),
            "gripper": f.attrs.get("gripper"),
            "object": json.loads(f["object"].asstr()[()]),
            "candidates": cand,
            "views": views,
            "files": [{"path": p, "size": int(s), "sha256": h}
                      for p, s, h in zip(record["path"], record["size"], record["sha256"])],
            "counts": {name: int(f["counts/" + name][()]) for name in f.get("counts", {})},
        }


def read_labels(path):
    """Read one label file (labels/<id>.json or .h5) into plain numpy columns."""
    path = os.fspath(path)
    if path.endswith(".h5"):
        return _read_hdf5_labels(path)
    return _read_json_labels(path)


def _sha256(path):
    h = hashlib.sha256()
    with builtins.open(path, "rb") as f:
        for block in iter(lambda: f.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


# ---- camera, views, grasps ---------------------------------------------------------------------


class Camera:
    """The pinhole camera shared by every view: OpenCV frame (x right, y down, z forward)."""

    def __init__(self, cam, path):
        self.width = int(_key(cam, "width", path, "camera."))
        self.height = int(_key(cam, "height", path, "camera."))
        self.fx, self.fy = float(cam["fx"]), float(cam["fy"])
        self.cx, self.cy = float(cam["cx"]), float(cam["cy"])
        self.K = np.array(_key(cam, "K", path, "camera."), dtype=np.float64)
        self.near, self.far = float(cam.get("near", 0)), float(cam.get("far", 0))
        self.depth_scale = float(_key(cam, "depth_scale", path, "camera."))

    def project(self, points):
        """Camera-frame points (... x 3) to continuous pixel coordinates (u, v) (... x 2)."""
        p = np.asarray(points, dtype=np.float64)
        return np.stack([self.fx * p[..., 0] / p[..., 2] + self.cx,
                         self.fy * p[..., 1] / p[..., 2] + self.cy], axis=-1)

    def backproject(self, depth):
        """An organized point cloud H x W x 3 (camera frame) of a z-depth image, pixel centres
        back-projected; (0, 0, 0) where the depth is 0 (no return)."""
        depth = np.asarray(depth, dtype=np.float32)
        h, w = depth.shape
        u = (np.arange(w, dtype=np.float32) + 0.5 - self.cx) / self.fx
        v = (np.arange(h, dtype=np.float32) + 0.5 - self.cy) / self.fy
        x = depth * u[None, :]
        y = depth * v[:, None]
        return np.stack([x, y, depth], axis=-1)


def _transform_points(T, p):
    return p @ T[:3, :3].T + T[:3, 3]


class Grasp:
    """One candidate as a view sees it, in the camera frame; `candidate` is its row in the
    object's candidate columns, `candidate_id` its content-derived id. `contacts`, `normals` and `pixels`
    hold the visible contacts only (their indices in `contact_index`) unless the view was asked
    for all contacts; `visible` always gives the per-contact flags of all C contacts."""

    def __init__(self, view, row, all_contacts):
        cand = view.object.candidates
        cam = view._camera_columns()
        i = int(cam["rows"][row])
        self.view = view
        self.candidate = i  # the candidate's row in obj.candidates (what the label file stores)
        self.candidate_id = int(cand.ids[i])  # its content-derived id
        self.visible = view._data["visible"][row].copy()
        self.contact_index = (np.arange(self.visible.shape[0]) if all_contacts
                              else np.flatnonzero(self.visible))
        self.T_object_gripper = cand.T_object_gripper[i]
        self.T_camera_gripper = cam["T_camera_gripper"][row]
        self.contacts = cam["contacts"][row][self.contact_index]
        self.normals = cam["normals"][row][self.contact_index]
        self.pixels = view._data["pixels"][row][self.contact_index]
        self.center = cam["center"][row]
        self.axis = cam["axis"][row]
        self.approach = cam["approach"][row]
        self.width = None if cand.width is None else float(cand.width[i])
        self.mode = None if cand.mode is None else cand.mode[i]
        self.metrics = MetricDict({k: float(v[i]) for k, v in cand.metrics.items()})
        self.status = cand.status[i]
        self.reviewed = bool(cand.reviewed[i])
        self.free_approaches = cand.free_approaches_of(i)

    def __repr__(self):
        return (f"Grasp(candidate={self.candidate}, view={self.view.index}, "
                f"visible={self.visible.tolist()}, status={self.status!r})")

    def gripper_mesh(self, frame="camera"):
        """The gripper drawn at this grasp: (vertices V x 3, triangles F x 3), in the camera
        frame (or the object frame with frame="object")."""
        from . import geometry
        obj = self.view.object
        cand = obj.candidates
        ds = obj.dataset
        body = ds.gripper.get("body")
        if body:  # the exact body the export checked (export.gripper_mesh)
            T_go = np.linalg.inv(np.asarray(self.T_object_gripper, float))
            c = np.asarray(cand.contacts[self.candidate], float) @ T_go[:3, :3].T + T_go[:3, 3]
            v, f = geometry.body_mesh(body, ds.gripper_type, ds.gripper_dimensions, c, self.mode)
        else:  # an export without it: boxes sized from the gripper's dimensions
            v, f = geometry.gripper_mesh(ds.gripper_type, ds.gripper_dimensions,
                                         cand.contacts[self.candidate], self.T_object_gripper,
                                         self.mode)
        if frame not in ("object", "camera"):
            raise ValueError(f"frame must be 'camera' or 'object', not {frame!r}")
        T = self.T_object_gripper if frame == "object" else self.T_camera_gripper
        return _transform_points(T, v), f

    def open3d_gripper(self, frame="camera", color=(0.1, 0.6, 0.1)):
        from . import o3d
        return o3d.gripper(self, frame=frame, color=color)


class View:
    """One depth image of an object and the candidates its camera sees."""

    def __init__(self, obj, data):
        self.object = obj
        self._data = data
        self.index = data["index"]
        self.T_world_camera = data["T_world_camera"]
        self.T_camera_world = np.linalg.inv(self.T_world_camera)
        self.noise = data["noise"]
        self.files = {k: data[k] for k in ("file", "png", "exr", "points", "clean_png",
                                            "clean_exr") if data.get(k)}

    @property
    def camera(self):
        return self.object.dataset.camera

    @property
    def K(self):
        return self.camera.K

    @property
    def candidate_rows(self):
        """The rows (in the object's candidate columns) of the candidates this view lists (per
        render.visibility)."""
        return self._data["candidates"]

    @property
    def candidate_ids(self):
        """The content-derived ids of the candidates this view lists."""
        return self.object.candidates.ids[self._data["candidates"]]

    def __len__(self):
        return int(self._data["candidates"].shape[0])

    def _camera_columns(self):
        """The view's candidates in the camera frame, as columns (computed once per view)."""
        cam = self._data.get("_camera")
        if cam is None:
            cand = self.object.candidates
            ids = self._data["candidates"]
            T = self.T_camera_world
            R, t = T[:3, :3], T[:3, 3]
            cam = {
                "rows": ids,
                "T_camera_gripper": T @ cand.T_object_gripper[ids],
                "contacts": cand.contacts[ids] @ R.T + t,
                "normals": cand.normals[ids] @ R.T,
                "center": cand.center[ids] @ R.T + t,
                "axis": cand.axis[ids] @ R.T,
                "approach": cand.approach[ids] @ R.T,
            }
            self._data["_camera"] = cam
        return cam

    def __repr__(self):
        return f"View(object={self.object.id!r}, index={self.index}, grasps={len(self)})"

    def _path(self, key):
        rel = self.files.get(key)
        if rel is None:
            written = ", ".join(sorted(self.files)) or "none"
            raise DatasetError(f"{self.object.id} view {self.index}: the export wrote no "
                               f"{key!r} file for it (written: {written})")
        return os.path.join(self.object.dataset.root, rel)

    def depth(self, clean=False, source="auto"):
        """The z-depth image in metres, float32 H x W, 0 where there is no return. From the PNG
        (value x depth_scale) when it was written, else from the EXR; source="png" or "exr"
        chooses; clean=True reads the noise-free image (export.clean_depth)."""
        prefix = "clean_" if clean else ""
        if source == "auto":
            source = "png" if (prefix + "png") in self.files else "exr"
        if source == "png":
            from PIL import Image
            with Image.open(self._path(prefix + "png")) as im:
                raw = np.asarray(im)
            if raw.ndim != 2:
                raise DatasetError(f"{self._path(prefix + 'png')}: expected a one-channel "
                                   f"16-bit depth PNG, got shape {raw.shape}")
            return (raw.astype(np.float64) * self.camera.depth_scale).astype(np.float32)
        if source == "exr":
            return _exr.read_exr_channel(self._path(prefix + "exr"), "Z")
        raise ValueError(f"source must be 'auto', 'png' or 'exr', not {source!r}")

    def depth_png(self):
        """The PNG's raw uint16 values (value x depth_scale = metres)."""
        from PIL import Image
        with Image.open(self._path("png")) as im:
            return np.asarray(im).astype(np.uint16)

    def points(self):
        """Organized point cloud H x W x 3 float32, camera frame, (0, 0, 0) where there is no
        return: the exported .npy (export.points), else back-projected from depth()."""
        if "points" in self.files:
            return np.load(self._path("points"))
        return self.camera.backproject(self.depth())

    def grasps(self, all_contacts=False, status=None):
        """The candidates this view sees, as Grasps in the camera frame (visible contacts only
        unless all_contacts); status="kept" keeps only candidates with that status."""
        out = [Grasp(self, r, all_contacts) for r in range(len(self))]
        if status is not None:
            out = [g for g in out if g.status == status]
        return out

    def open3d_point_cloud(self, frame="camera"):
        from . import o3d
        return o3d.point_cloud(self, frame=frame)


class DatasetObject:
    """One exported object: what the manifest says about it, and (read on first use) its label
    file's candidates, views and report."""

    def __init__(self, dataset, entry, path):
        self.dataset = dataset
        self.entry = entry
        self.id = _key(entry, "id", path, "objects[].")
        self.name = entry.get("name", self.id)
        self.source = entry.get("source", "")
        self.sha256 = entry.get("sha256", "")
        self.num_candidates = int(entry.get("candidates", 0))
        self.num_views = int(entry.get("views", 0))
        self.view_grasps = int(entry.get("view_grasps", 0))
        labels = _key(entry, "labels", path, f"objects[{self.id!r}].")
        self.label_path = _key(labels, "path", path, f"objects[{self.id!r}].labels.")

    def __repr__(self):
        return (f"DatasetObject(id={self.id!r}, candidates={self.num_candidates}, "
                f"views={self.num_views})")

    @property
    def labels(self):
        return self.dataset._labels(self)

    @property
    def loaded(self):
        return self.id in self.dataset._cache

    @property
    def candidates(self):
        return self.labels["candidates"]

    @property
    def report(self):
        """The object's report (scale, mesh statistics, mass, funnel, ...)."""
        return self.labels["object"]

    @property
    def funnel(self):
        return self.report.get("funnel", [])

    @property
    def views(self):
        lab = self.labels
        if "_views" not in lab:
            lab["_views"] = [View(self, v) for v in lab["views"]]
        return lab["_views"]

    def view(self, index):
        for v in self.views:
            if v.index == index:
                return v
        raise IndexError(f"{self.id}: no view {index}")

    def mesh_path(self):
        """The mesh file the object was exported from (its source), or an error for a built-in
        shape. A relative source is looked up from the current folder, then from the dataset's
        parent folder (where the export usually ran)."""
        if self.source.startswith("builtin:"):
            raise DatasetError(f"{self.id}: a built-in shape ({self.source}) has no mesh file")
        candidates = [self.source]
        if not os.path.isabs(self.source):
            candidates.append(os.path.join(os.path.dirname(os.path.abspath(self.dataset.root)),
                                           self.source))
        for c in candidates:
            if os.path.isfile(c):
                return c
        raise FileNotFoundError(f"{self.id}: its mesh {self.source!r} is not found (looked in "
                                f"{', '.join(candidates)})")

    def open3d_mesh(self):
        from . import o3d
        return o3d.mesh(self)


class Dataset:
    """An exported dataset. `objects` lists the manifest's objects (sorted by id); nothing but the
    manifest is read until an object's candidates or views are used."""

    def __init__(self, path, cache_size=16, verify=False):
        path = os.fspath(path)
        if os.path.isdir(path):
            self.root, manifest = path, os.path.join(path, "dataset.json")
        else:
            self.root, manifest = os.path.dirname(path) or ".", path
        self.manifest_path = manifest
        self.verify = verify
        m = _load_json(manifest)
        if not isinstance(m, dict) or m.get("format") != FORMAT:
            raise DatasetError(f"{manifest}: format is "
                               f"{m.get('format') if isinstance(m, dict) else None!r}, "
                               f"expected {FORMAT!r}")
        version = str(m.get("version", ""))
        if version.split(".")[0] != SUPPORTED_MAJOR:
            raise DatasetError(f"{manifest}: dataset version {version!r}; this reader reads "
                               f"{SUPPORTED_MAJOR}.x (1.x was the single-document layout)")
        if m.get("layout", "manifest") != "manifest":
            raise DatasetError(f"{manifest}: layout {m.get('layout')!r}: this reader reads the "
                               "manifest layout (an export folder), not export-json's document")
        self.manifest = m
        self.version = version
        self.complete = bool(m.get("complete", False))
        self.label_format = m.get("label_format", "json")
        self.config = m.get("config", {})
        self.camera = Camera(_key(m, "camera", manifest), manifest)
        grippers = _key(m, "grippers", manifest)
        if len(grippers) != 1:
            raise DatasetError(f"{manifest}: grippers holds {sorted(grippers)}, expected one type")
        self.gripper_type = next(iter(grippers))
        self.gripper = grippers[self.gripper_type]
        if verify and self.gripper_mesh_record:
            rec = self.gripper_mesh_record
            self._verify_file(os.path.join(self.root, rec["path"]), rec,
                              f"the {self.gripper_type} gripper's body")  # checked at open
        self.metrics = m.get("metrics", [])
        self.metric_names = [x["name"] for x in self.metrics]
        self.totals = m.get("totals", {})
        self.failures = m.get("failures", [])
        self.objects = [DatasetObject(self, e, manifest) for e in _key(m, "objects", manifest)]
        self._by_id = {o.id: o for o in self.objects}
        self._cache = collections.OrderedDict()
        self._cache_size = max(1, int(cache_size))

    def __repr__(self):
        return (f"Dataset({self.root!r}, objects={len(self.objects)}, "
                f"gripper={self.gripper_type!r})")

    def __len__(self):
        return len(self.objects)

    def __iter__(self):
        return iter(self.objects)

    def object(self, object_id):
        try:
            return self._by_id[object_id]
        except KeyError:
            raise KeyError(f"{self.manifest_path}: no object {object_id!r}") from None

    @property
    def gripper_mesh_record(self):
        """The gripper's body mesh (export.gripper_mesh) as the manifest records it: {path, size,
        sha256}, the path relative to the dataset folder; None for an export without it."""
        body = self.gripper.get("body") if isinstance(self.gripper, dict) else None
        return body.get("mesh") if isinstance(body, dict) else None

    @property
    def gripper_dimensions(self):
        """The gripper's dimensions: the manifest's numbers, completed from the config."""
        dims = {k: v for k, v in self.gripper.items() if isinstance(v, (int, float))}
        cfg = self.config.get("gripper", {}).get(self.gripper_type, {})
        for k, v in cfg.items():
            if isinstance(v, (int, float)) and not isinstance(v, bool):
                dims.setdefault(k, v)
        return dims

    def views(self):
        """Every view of every object, in object order (reads one label file at a time)."""
        for obj in self.objects:
            yield from obj.views

    def _labels(self, obj):
        lab = self._cache.get(obj.id)
        if lab is not None:
            self._cache.move_to_end(obj.id)
            return lab
        path = os.path.join(self.root, obj.label_path)
        if self.verify:
            self._verify_file(path, obj.entry["labels"], repr(obj.id))
        lab = read_labels(path)
        if lab.get("id") is not None and lab["id"] != obj.id:
            raise DatasetError(f"{path}: holds object {lab['id']!r}, the manifest lists it for "
                               f"{obj.id!r}")
        if lab.get("gripper") not in (None, self.gripper_type):
            raise DatasetError(f"{path}: gripper {lab['gripper']!r}, the manifest's is "
                               f"{self.gripper_type!r}")
        if self.verify:
            for rec in lab["files"]:
                self._verify_file(os.path.join(self.root, rec["path"]), rec, repr(obj.id))
        self._cache[obj.id] = lab
        while len(self._cache) > self._cache_size:
            self._cache.popitem(last=False)
        return lab

    @staticmethod
    def _verify_file(path, rec, owner):
        """`owner` says whose file it is in the messages (an object's quoted id)."""
        try:
            size = os.path.getsize(path)
        except OSError:
            raise FileNotFoundError(f"{path}: listed for {owner} but missing") from None
        if size != int(rec["size"]) or _sha256(path) != rec["sha256"]:
            raise DatasetError(f"{path}: size or SHA-256 differs from its record for "
                               f"{owner} (the file changed after the export)")


def open(path, cache_size=16, verify=False):  # noqa: A001 (the package's entry point)
    """Open a dataset: its folder or its dataset.json. Reads only the manifest. verify=True
    checks the gripper's body mesh at once, and each label file and image when it is read, against
    its recorded size and SHA-256."""
    return Dataset(path, cache_size=cache_size, verify=verify)


class ViewDataset:
    """A torch-style dataset over every view of a dataset (indexable, len; it needs no torch and
    works as the dataset of a torch.utils.data.DataLoader). Item i is a dict of numpy arrays:
    depth (H x W, m), K, T_world_camera, object_id, view, and the view's grasps in the camera
    frame: candidate (G rows into the object's candidate columns), candidate_id, T_camera_gripper (G x 4 x 4), contacts (G x C x 3), pixels (G x C x 2),
    visible (G x C), width (G, parallel jaw), metrics {name: G}. The length comes from the
    manifest's view counts, so it reads no label file."""

    def __init__(self, dataset, transform=None, points=False):
        self.dataset = dataset if isinstance(dataset, Dataset) else Dataset(dataset)
        self.transform = transform
        self.points = points
        counts = [o.num_views for o in self.dataset.objects]
        self._offsets = np.concatenate([[0], np.cumsum(counts, dtype=np.int64)])

    def __len__(self):
        return int(self._offsets[-1])

    def locate(self, index):
        """(object, position of the view in the object's views) of item index."""
        n = len(self)
        if index < 0:
            index += n
        if not 0 <= index < n:
            raise IndexError(f"index {index} out of range for {n} views")
        o = int(np.searchsorted(self._offsets, index, side="right") - 1)
        return self.dataset.objects[o], int(index - self._offsets[o])

    def __getitem__(self, index):
        obj, k = self.locate(int(index))
        view = obj.views[k]
        cand = obj.candidates
        ids = view.candidate_rows
        cam = view._camera_columns()
        item = {
            "object_id": obj.id,
            "view": view.index,
            "depth": view.depth(),
            "K": view.K.copy(),
            "T_world_camera": view.T_world_camera.copy(),
            "candidate": ids.copy(),
            "candidate_id": cand.ids[ids],
            "T_camera_gripper": cam["T_camera_gripper"].copy(),
            "contacts": cam["contacts"].copy(),
            "pixels": view._data["pixels"].copy(),
            "visible": view._data["visible"].copy(),
            "metrics": {k2: v[ids] for k2, v in cand.metrics.items()},
            "status": cand.status[ids],
        }
        if cand.width is not None:
            item["width"] = cand.width[ids]
        if self.points:
            item["points"] = view.points()
        return self.transform(item) if self.transform else item
