"""The reader against real exports: every value is compared with the files read independently
(json, h5py, PIL), and the geometric conventions of docs/DATASET.md are checked."""

import hashlib
import json
import os
import shutil
import sys

import numpy as np
import pytest
from PIL import Image

import graspforge
from graspforge import dataset as gfd


def raw_labels(root, obj):
    """The label file read without the package: {views: [(T_world_camera, candidate ids,
    pixels, visible)], contacts, T_object_gripper, metrics, status}."""
    path = os.path.join(root, obj["labels"]["path"])
    if path.endswith(".json"):
        with open(path) as f:
            L = json.load(f)
        c = L["candidates"]
        views = [(np.array(v["T_world_camera"]), list(v["grasps"]["candidate"]),
                  v["grasps"]["pixels"], v["grasps"]["visible"], v.get("png"), v.get("exr"))
                 for v in L["views"]]
        metrics = {k: np.array([np.nan if x is None else x for x in col], float)
                   for k, col in c["metrics"].items()}
        return dict(views=views, contacts=np.array(c["contacts"]), ids=list(c["id"]),
                    T_object_gripper=np.array(c["T_object_gripper"]), metrics=metrics,
                    status=list(c["status"]), width=c.get("width"))
    import h5py
    with h5py.File(path, "r") as f:
        off = f["views/grasp_offsets"][()]
        views = []
        for v in range(len(f["views/index"])):
            a, b = off[v], off[v + 1]
            png = f["views/png"].asstr()[v] or None
            exr = f["views/exr"].asstr()[v] or None
            views.append((f["views/T_world_camera"][v], list(f["views/grasp_candidates"][a:b]),
                          f["views/grasp_pixels"][a:b], f["views/grasp_visible"][a:b].astype(bool),
                          png, exr))
        metrics = {k: f["grasps/qualities/" + k][()] for k in f["grasps/qualities"]}
        return dict(views=views, contacts=f["grasps/contacts"][()],
                    ids=[int(x) for x in f["grasps/ids"][()]],
                    T_object_gripper=f["grasps/transforms"][()], metrics=metrics,
                    status=list(f["grasps/status"].asstr()[()]),
                    width=f["grasps/widths"][()] if "grasps/widths" in f else None)


def manifest(root):
    with open(os.path.join(root, "dataset.json")) as f:
        return json.load(f)


def test_opens_folder_and_manifest_file(export):
    m = manifest(export)
    for path in (export, os.path.join(export, "dataset.json")):
        ds = graspforge.open(path)
        assert [o.id for o in ds.objects] == [o["id"] for o in m["objects"]]
        assert ds.gripper_type == m["config"]["gripper"]["type"]
        assert ds.metric_names == [x["name"] for x in m["metrics"]]
        assert np.array_equal(ds.camera.K, np.array(m["camera"]["K"]))
        assert ds.camera.depth_scale == m["camera"]["depth_scale"]
        assert ds.complete is True
        assert len(ds) == m["totals"]["objects"] == 3


def test_depth_in_metres_equals_png_times_depth_scale(export):
    ds = graspforge.open(export)
    checked = 0
    for obj in ds.objects:
        for view in obj.views:
            with Image.open(os.path.join(export, view.files["png"])) as im:
                assert im.mode in ("I;16", "I") and im.info.get("dpi") is None
                raw = np.array(im)  # Pillow 9 gives int32 for 16-bit grey
            assert raw.shape == (ds.camera.height, ds.camera.width)
            assert 0 <= raw.min() and raw.max() < 65536
            d = view.depth()
            assert d.dtype == np.float32 and d.shape == raw.shape
            np.testing.assert_array_equal(d, (raw * ds.camera.depth_scale).astype(np.float32))
            np.testing.assert_array_equal(view.depth_png(), raw)
            assert (raw > 0).sum() > 100  # the object is in the picture
            checked += 1
    assert checked == manifest(export)["totals"]["images"]


def test_exr_depth_agrees_with_png(exports):
    ds = graspforge.open(exports["parallel_jaw_hdf5"])
    scale = ds.camera.depth_scale
    for view in ds.views():
        png = view.depth(source="png")
        exr = view.depth(source="exr")
        assert exr.dtype == np.float32 and exr.shape == png.shape
        # Both hold 0 where there is no return; the PNG rounds to depth_scale.
        np.testing.assert_array_equal(exr > 0, png > 0)
        assert np.abs(exr.astype(float) - png.astype(float)).max() <= 0.5 * scale + 1e-6
        assert 0.05 < exr[exr > 0].min() < exr.max() < 3.0  # inside near .. far


def test_point_clouds_are_the_back_projected_depth(exports):
    ds = graspforge.open(exports["parallel_jaw_json"])
    view = ds.objects[1].views[2]
    exported = view.points()
    assert exported.shape == (ds.camera.height, ds.camera.width, 3)
    computed = ds.camera.backproject(view.depth(source="exr"))
    np.testing.assert_allclose(exported, computed, atol=1e-6)
    # Without an exported .npy, points() back-projects the depth image.
    vac = graspforge.open(exports["vacuum_json"]).objects[0].views[0]
    assert "points" not in vac.files
    p = vac.points()
    np.testing.assert_array_equal(p[..., 2], vac.depth())
    assert (p[vac.depth() == 0] == 0).all()


def test_grasps_match_the_label_files(export):
    ds = graspforge.open(export)
    m = manifest(export)
    total = 0
    for entry, obj in zip(m["objects"], ds.objects):
        raw = raw_labels(export, entry)
        assert len(obj.candidates) == entry["candidates"]
        np.testing.assert_array_equal(obj.candidates.contacts, raw["contacts"])
        assert list(obj.candidates.status) == raw["status"]
        for name, col in raw["metrics"].items():
            np.testing.assert_array_equal(obj.candidates.metrics[name], col)
        assert len(obj.views) == entry["views"]
        for view, (T_wc, ids, pixels, visible, png, exr) in zip(obj.views, raw["views"]):
            assert view.files.get("png") == png and view.files.get("exr") == exr
            np.testing.assert_array_equal(view.T_world_camera, T_wc)
            grasps = view.grasps(all_contacts=True)
            assert [g.candidate for g in grasps] == ids  # rows
            assert [g.candidate_id for g in grasps] == [raw["ids"][i] for i in ids]
            T_cw = np.linalg.inv(T_wc)
            for g, px, vis in zip(grasps, pixels, visible):
                i = g.candidate
                c = raw["contacts"][i]
                expect = (T_cw @ np.c_[c, np.ones(len(c))].T).T[:, :3]
                np.testing.assert_allclose(g.contacts, expect, atol=1e-12)
                np.testing.assert_allclose(g.T_camera_gripper, T_cw @ raw["T_object_gripper"][i],
                                           atol=1e-12)
                np.testing.assert_array_equal(g.pixels, np.array(px, float))
                np.testing.assert_array_equal(g.visible, np.array(vis, bool))
                for name, col in raw["metrics"].items():
                    assert g.metrics[name] == col[i] or (np.isnan(col[i]) and
                                                         np.isnan(g.metrics[name]))
                if raw["width"] is not None:
                    assert g.width == raw["width"][i]
                else:
                    assert g.width is None
            total += len(grasps)
    assert total == m["totals"]["view_grasps"] > 0


def test_json_and_hdf5_label_files_read_the_same(exports):
    a = graspforge.open(exports["parallel_jaw_json"])
    b = graspforge.open(exports["parallel_jaw_hdf5"])
    assert a.label_format == "json" and b.label_format == "hdf5"
    for oa, ob in zip(a.objects, b.objects):
        ca, cb = oa.candidates, ob.candidates
        for key in ("ids", "contacts", "normals", "center", "axis", "approach",
                    "T_object_gripper", "width", "free_approaches", "free_approach_offsets",
                    "reviewed"):
            np.testing.assert_array_equal(getattr(ca, key), getattr(cb, key), err_msg=key)
        assert list(ca.mode) == list(cb.mode) and list(ca.status) == list(cb.status)
        assert sorted(ca.metrics) == sorted(cb.metrics)
        for k in ca.metrics:
            np.testing.assert_array_equal(ca.metrics[k], cb.metrics[k])
        assert oa.report == ob.report
        for va, vb in zip(oa.views, ob.views):
            assert va.files == vb.files
            np.testing.assert_array_equal(va.candidate_rows, vb.candidate_rows)
            np.testing.assert_array_equal(va.candidate_ids, vb.candidate_ids)


def test_only_visible_contacts_unless_asked(export):
    ds = graspforge.open(export)
    C = {"parallel_jaw": 2, "vacuum": 1, "three_finger": 3}[ds.gripper_type]
    hidden = 0
    for view in ds.views():
        for g, ga in zip(view.grasps(), view.grasps(all_contacts=True)):
            assert g.visible.shape == (C,) and g.visible.any()
            np.testing.assert_array_equal(g.contact_index, np.flatnonzero(g.visible))
            assert g.contacts.shape == g.normals.shape == (g.visible.sum(), 3)
            assert g.pixels.shape == (g.visible.sum(), 2)
            assert ga.contacts.shape == (C, 3)
            np.testing.assert_array_equal(ga.contacts[g.visible], g.contacts)
            hidden += C - g.visible.sum()
    if C > 1:
        assert hidden > 0  # the demo shapes always hide some contacts: the filter was exercised


def test_visible_contacts_project_to_their_pixels_and_lie_on_the_depth(export):
    ds = graspforge.open(export)
    tol = ds.config["render"]["depth_tolerance"]
    n = 0
    for view in ds.views():
        depth = view.depth()
        for g in view.grasps():
            uv = ds.camera.project(g.contacts)
            # pixels are rounded to 1e-4 px, positions to 1e-7 m
            np.testing.assert_allclose(uv, g.pixels, atol=2e-3)
            uv2 = (ds.camera.K @ (g.contacts / g.contacts[:, 2:3]).T).T[:, :2]
            np.testing.assert_allclose(uv2, uv, atol=1e-9)
            for (u, v), p in zip(g.pixels, g.contacts):
                assert p[2] > 0
                assert abs(depth[int(v), int(u)] - p[2]) <= tol + ds.camera.depth_scale
                n += 1
    assert n > 0


def test_gripper_poses_follow_the_frame_conventions(export):
    ds = graspforge.open(export)
    for view in ds.objects[0].views[:2]:
        for g in view.grasps(all_contacts=True):
            T = g.T_camera_gripper
            R = T[:3, :3]
            np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-6)
            assert abs(np.linalg.det(R) - 1) < 1e-6
            np.testing.assert_allclose(T[:3, 3], g.center, atol=1e-6)
            np.testing.assert_allclose(R[:, 2], g.approach, atol=1e-6)
            if ds.gripper_type == "parallel_jaw":
                np.testing.assert_allclose(T[:3, 3], g.contacts.mean(axis=0), atol=1e-6)
                np.testing.assert_allclose(R[:, 0], g.axis, atol=1e-6)
                assert abs(np.linalg.norm(g.contacts[1] - g.contacts[0]) - g.width) < 1e-6
            elif ds.gripper_type == "vacuum":
                np.testing.assert_allclose(T[:3, 3], g.contacts[0], atol=1e-6)
                np.testing.assert_allclose(R[:, 2], -g.normals[0], atol=1e-6)
            else:
                np.testing.assert_allclose(T[:3, 3], g.contacts.mean(axis=0), atol=1e-6)
            np.testing.assert_allclose(view.T_world_camera @ T, g.T_object_gripper, atol=1e-9)


def test_vacuum_and_three_finger_load(exports):
    vac = graspforge.open(exports["vacuum_json"])
    assert vac.gripper_type == "vacuum" and "seal_quality" in vac.metric_names
    g = next(g for v in vac.views() for g in v.grasps())
    assert g.contacts.shape == (1, 3) and g.width is None and g.mode is None
    assert list(g.free_approaches) == [0]
    tf = graspforge.open(exports["three_finger_hdf5"])
    assert tf.gripper_type == "three_finger" and tf.label_format == "hdf5"
    assert tf.objects[0].candidates.contacts.shape[1:] == (3, 3)
    g = next(g for v in tf.views() for g in v.grasps(all_contacts=True))
    assert g.contacts.shape == (3, 3) and g.width is None
    # The contact plane's normal is the frame's z (up to sign): it is orthogonal to the triangle.
    n = np.cross(g.contacts[1] - g.contacts[0], g.contacts[2] - g.contacts[0])
    assert abs(abs(n @ g.T_camera_gripper[:3, 2]) - np.linalg.norm(n)) < 1e-6 * max(1.0,
                                                                                   np.linalg.norm(n))


def test_metrics_by_name_and_unknown_names(exports):
    ds = graspforge.open(exports["parallel_jaw_json"])
    obj = ds.objects[0]
    eps = obj.candidates.metric("epsilon")
    assert eps.shape == (len(obj.candidates),)
    with pytest.raises(KeyError, match="no metric 'nope'.*epsilon"):
        obj.candidates.metric("nope")
    g = obj.views[0].grasps()[0]
    assert g.metrics["epsilon"] == eps[g.candidate]
    with pytest.raises(KeyError, match="seal_quality"):
        g.metrics["seal_quality"]


def test_candidate_statuses(tmp_path, exports):
    root = tmp_path / "ds"
    shutil.copytree(exports["parallel_jaw_json"], root)
    ds0 = graspforge.open(root)
    entry = ds0.objects[0]
    path = root / entry.label_path
    L = json.loads(path.read_text())
    # Mark every other candidate pruned, as `graspforge prune` or the inspector's review would.
    L["candidates"]["status"] = ["pruned" if row % 2 else "kept"
                                 for row in range(len(L["candidates"]["id"]))]
    path.write_text(json.dumps(L))
    ds = graspforge.open(root)
    obj = ds.objects[0]
    assert list(obj.candidates.status[:4]) == ["kept", "pruned", "kept", "pruned"]
    view = obj.views[0]
    kept = view.grasps(status="kept")
    assert kept and all(g.candidate % 2 == 0 for g in kept)
    assert len(kept) + len(view.grasps(status="pruned")) == len(view.grasps())
    # The record no longer matches: verify=True says so, naming the file.
    with pytest.raises(graspforge.DatasetError, match=r"cube\.json: size or SHA-256"):
        graspforge.open(root, verify=True).object("cube").views


def test_verify_detects_a_changed_image(tmp_path, exports):
    root = tmp_path / "ds"
    shutil.copytree(exports["vacuum_json"], root)
    assert len(graspforge.open(root, verify=True).objects[2].views) == 3
    png = next((root / "depth" / "sphere").glob("*.png"))
    data = bytearray(png.read_bytes())
    data[-20] ^= 0xFF
    png.write_bytes(bytes(data))
    with pytest.raises(graspforge.DatasetError, match=str(png.name) + ": size or SHA-256"):
        graspforge.open(root, verify=True).object("sphere").views


def test_gripper_mesh_is_a_recorded_file(tmp_path, export):
    # The body mesh has a file record like the label files and images: its size and SHA-256 are
    # the file's, verify=True checks it when the dataset opens, and a changed or missing mesh is
    # named.
    root = tmp_path / "ds"
    shutil.copytree(export, root)
    ds = graspforge.open(root, verify=True)
    rec = ds.gripper_mesh_record
    assert rec == ds.gripper["body"]["mesh"]
    assert rec["path"] == f"gripper/{ds.gripper_type}.obj"
    mesh = root / rec["path"]
    data = bytearray(mesh.read_bytes())
    assert rec["size"] == len(data)
    assert rec["sha256"] == hashlib.sha256(data).hexdigest()
    # One digit changed, same size: only the digest can tell.
    i = data.index(b"\nv ") + 3
    while not chr(data[i]).isdigit():
        i += 1
    data[i] = ord("1") if data[i] != ord("1") else ord("2")
    mesh.write_bytes(bytes(data))
    assert len(graspforge.open(root).objects) == len(ds.objects)  # not read without verify
    with pytest.raises(graspforge.DatasetError,
                       match=rf"{ds.gripper_type}\.obj: size or SHA-256 differs from its record "
                             rf"for the {ds.gripper_type} gripper's body"):
        graspforge.open(root, verify=True)
    mesh.unlink()
    with pytest.raises(FileNotFoundError, match="gripper's body but missing"):
        graspforge.open(root, verify=True)


def test_view_dataset_protocol(exports):
    ds = graspforge.open(exports["parallel_jaw_json"])
    vd = graspforge.ViewDataset(ds)
    assert len(vd) == manifest(exports["parallel_jaw_json"])["totals"]["images"] == 9
    seen = []
    for i in range(len(vd)):
        item = vd[i]
        obj, k = vd.locate(i)
        view = obj.views[k]
        seen.append((item["object_id"], item["view"]))
        assert item["depth"].shape == (480, 640)
        np.testing.assert_array_equal(item["depth"], view.depth())
        grasps = view.grasps(all_contacts=True)
        assert list(item["candidate"]) == [g.candidate for g in grasps]
        np.testing.assert_allclose(item["T_camera_gripper"],
                                   np.array([g.T_camera_gripper for g in grasps]).reshape(-1, 4, 4))
        np.testing.assert_allclose(item["contacts"],
                                   np.array([g.contacts for g in grasps]).reshape(-1, 2, 3))
        assert item["width"].shape == item["metrics"]["epsilon"].shape == (len(grasps),)
    assert seen == [(o.id, v.index) for o in ds.objects for v in o.views]
    assert vd[-1]["object_id"] == vd[len(vd) - 1]["object_id"]
    with pytest.raises(IndexError):
        vd[len(vd)]
    with pytest.raises(IndexError):
        vd[-len(vd) - 1]
    # transform, points, and a path instead of a Dataset
    vd2 = graspforge.ViewDataset(exports["parallel_jaw_json"], transform=lambda d: d["view"],
                                 points=False)
    assert [vd2[i] for i in range(3)] == [0, 1, 2]
    assert graspforge.ViewDataset(ds, points=True)[0]["points"].shape == (480, 640, 3)
    assert "torch" not in sys.modules


def test_opening_a_huge_manifest_reads_no_label_file(tmp_path, exports, monkeypatch):
    m = manifest(exports["parallel_jaw_json"])
    template = m["objects"][0]
    objects = []
    for i in range(10000):
        e = dict(template)
        e["id"] = f"obj{i:05d}"
        e["labels"] = dict(template["labels"], path=f"labels/obj{i:05d}.json")
        objects.append(e)
    m["objects"] = objects
    (tmp_path / "dataset.json").write_text(json.dumps(m))
    calls = []
    monkeypatch.setattr(gfd, "read_labels", lambda p: calls.append(p))
    ds = graspforge.open(tmp_path)
    assert len(ds.objects) == 10000 and ds.object("obj09999").num_views == template["views"]
    assert sum(o.num_candidates for o in ds.objects) == 10000 * template["candidates"]
    vd = graspforge.ViewDataset(ds)
    assert len(vd) == 10000 * template["views"]
    assert vd.locate(len(vd) - 1)[0].id == "obj09999"
    assert not any(o.loaded for o in ds.objects)
    assert calls == []
    monkeypatch.undo()
    with pytest.raises(FileNotFoundError, match=r"labels/obj00007\.json: no such file"):
        ds.object("obj00007").candidates


def test_label_cache_is_bounded(exports):
    ds = graspforge.open(exports["vacuum_json"], cache_size=1)
    for obj in ds.objects:
        assert len(obj.views) == 3
    assert [o.loaded for o in ds.objects] == [False, False, True]


def test_bad_datasets_give_clear_errors(tmp_path, exports, monkeypatch):
    with pytest.raises(FileNotFoundError, match="dataset.json: no such file"):
        graspforge.open(tmp_path)
    (tmp_path / "dataset.json").write_text("{\"format\": \"something\"}")
    with pytest.raises(graspforge.DatasetError, match="format is 'something'"):
        graspforge.open(tmp_path)
    (tmp_path / "dataset.json").write_text("{not json")
    with pytest.raises(graspforge.DatasetError, match="not valid JSON"):
        graspforge.open(tmp_path)
    m = manifest(exports["vacuum_json"])
    m["version"] = "1.3"
    (tmp_path / "dataset.json").write_text(json.dumps(m))
    with pytest.raises(graspforge.DatasetError, match="version '1.3'"):
        graspforge.open(tmp_path)
    m["version"], m["layout"] = "2.0", "single-file"
    (tmp_path / "dataset.json").write_text(json.dumps(m))
    with pytest.raises(graspforge.DatasetError, match="export-json"):
        graspforge.open(tmp_path)
    del m["camera"]
    m["layout"] = "manifest"
    (tmp_path / "dataset.json").write_text(json.dumps(m))
    with pytest.raises(graspforge.DatasetError, match="missing key 'camera'"):
        graspforge.open(tmp_path)
    # A view without an EXR asked for its EXR.
    view = graspforge.open(exports["vacuum_json"]).objects[0].views[0]
    with pytest.raises(graspforge.DatasetError, match="wrote no 'exr' file"):
        view.depth(source="exr")
    # HDF5 label files without h5py.
    monkeypatch.setitem(sys.modules, "h5py", None)
    ds = graspforge.open(exports["three_finger_hdf5"])
    with pytest.raises(ImportError, match="python3-h5py"):
        ds.objects[0].candidates


def test_open3d_is_optional_and_says_how_to_get_it(exports, monkeypatch):
    monkeypatch.setitem(sys.modules, "open3d", None)
    ds = graspforge.open(exports["parallel_jaw_json"])
    view = ds.objects[0].views[0]
    assert "open3d" not in [m for m in sys.modules if sys.modules[m] is not None]
    for call in (view.open3d_point_cloud, lambda: view.grasps()[0].open3d_gripper()):
        with pytest.raises(ImportError, match="python3-open3d"):
            call()
    # The built-in demo shapes have no mesh file to read.
    with pytest.raises(graspforge.DatasetError, match="built-in shape"):
        ds.objects[0].mesh_path()


def read_obj(path):
    """{object name: vertices (N x 3)} and the triangles (1-based, global) of an OBJ file."""
    parts, faces, name = {}, [], None
    with open(path) as f:
        for line in f:
            t = line.split()
            if not t:
                continue
            if t[0] == "o":
                name = t[1]
                parts[name] = []
            elif t[0] == "v":
                parts[name].append([float(x) for x in t[1:4]])
            elif t[0] == "f":
                faces.append([int(x) for x in t[1:4]])
    return {k: np.array(v) for k, v in parts.items()}, np.array(faces)


def test_exported_gripper_body_sits_on_every_grasp(export):
    # The manifest's body record and gripper/<type>.obj describe the same parts; placed at a
    # candidate by body_parts (the record's at_candidate rule), every finger's pad face holds its
    # contact, and every part's box is where the record says.
    from graspforge import geometry
    ds = graspforge.open(export)
    body = ds.gripper["body"]
    parts, faces = read_obj(os.path.join(export, body["mesh"]["path"]))
    assert list(parts) == [p["role"] for p in body["parts"]]
    assert faces.min() == 1 and faces.max() == sum(len(v) for v in parts.values())
    for p in body["parts"]:
        T = np.array(p["T_gripper_part"])
        q = (parts[p["role"]] - T[:3, 3]) @ T[:3, :3]  # the OBJ's vertices in the part frame
        half = 0.5 * np.array(p["size"])
        if p["shape"] == "box":
            np.testing.assert_allclose(np.abs(q), np.broadcast_to(half, q.shape), atol=2e-7)
        else:
            assert np.abs(q[:, 2]).max() <= half[2] + 2e-7
            assert np.hypot(q[:, 0], q[:, 1]).max() <= p["size"][0] + 2e-7
    checked = 0
    for obj in ds.objects:
        cand = obj.candidates
        for i in range(min(len(cand), 15)):
            T_og = cand.T_object_gripper[i]
            T_go = np.linalg.inv(T_og)
            c = cand.contacts[i] @ T_go[:3, :3].T + T_go[:3, 3]
            mode = None if cand.mode is None else cand.mode[i]
            placed = geometry.body_parts(body, ds.gripper_type, ds.gripper_dimensions, c, mode)
            for p, (role, shape, size, T) in zip(body["parts"], placed):
                assert role == p["role"]
                if "contact" not in p:
                    continue
                # The contact in the finger's frame: on its box, on the face across its x axis
                # (the closing direction), mid-breadth.
                k = c[p["contact"]]
                local = (k - T[:3, 3]) @ T[:3, :3]
                assert abs(abs(local[0]) - 0.5 * size[0]) < 1e-6, (role, local, size)
                assert abs(local[1]) < 1e-6 and abs(local[2]) <= 0.5 * size[2] + 1e-9
                checked += 1
            v, f = geometry.body_mesh(body, ds.gripper_type, ds.gripper_dimensions, c, mode)
            assert f.max() < len(v) and len(v) > 8
    assert checked > 0 or ds.gripper_type == "vacuum"
    # The grasp's own mesh is that body (the exact one, not the approximate boxes).
    g = next(g for v in ds.views() for g in v.grasps())
    v, f = g.gripper_mesh(frame="object")
    T_go = np.linalg.inv(g.T_object_gripper)
    c = ds.object(g.view.object.id).candidates.contacts[g.candidate]
    c = c @ T_go[:3, :3].T + T_go[:3, 3]
    v2, f2 = geometry.body_mesh(body, ds.gripper_type, ds.gripper_dimensions, c, g.mode)
    np.testing.assert_allclose(v, v2 @ g.T_object_gripper[:3, :3].T + g.T_object_gripper[:3, 3],
                               atol=1e-12)
