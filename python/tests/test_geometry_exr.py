"""The EXR reader on files written here byte by byte, and the gripper meshes' shape."""

import struct
import zlib

import numpy as np
import pytest

import graspforge
from graspforge import geometry


def attr(name, typ, value):
    return name.encode() + b"\0" + typ.encode() + b"\0" + struct.pack("<i", len(value)) + value


def write_exr(path, planes, compression=0, tiled=False):
    """A scan-line EXR of the given {name: H x W float32/float16} planes (compression 0 = NONE,
    3 = ZIP, 4 = PIZ for the error path), following the OpenEXR file layout."""
    names = sorted(planes)
    h, w = planes[names[0]].shape
    chlist = b""
    for n in names:
        ptype = 1 if planes[n].dtype == np.float16 else 2
        chlist += n.encode() + b"\0" + struct.pack("<iB3xii", ptype, 0, 1, 1)
    chlist += b"\0"
    header = (attr("channels", "chlist", chlist) + attr("compression", "compression",
                                                        bytes([compression])) +
              attr("dataWindow", "box2i", struct.pack("<iiii", 0, 0, w - 1, h - 1)) +
              attr("displayWindow", "box2i", struct.pack("<iiii", 0, 0, w - 1, h - 1)) +
              attr("lineOrder", "lineOrder", b"\0") +
              attr("pixelAspectRatio", "float", struct.pack("<f", 1)) +
              attr("screenWindowCenter", "v2f", struct.pack("<ff", 0, 0)) +
              attr("screenWindowWidth", "float", struct.pack("<f", 1)) + b"\0")
    lines = 16 if compression == 3 else 1
    chunks = []
    for y0 in range(0, h, lines):
        raw = b"".join(planes[n][y].astype(planes[n].dtype.newbyteorder("<")).tobytes()
                       for y in range(y0, min(h, y0 + lines)) for n in names)
        if compression == 3:
            b = np.frombuffer(raw, np.uint8)
            t = np.concatenate([b[0::2], b[1::2]]).astype(np.int64)
            d = t.copy()
            d[1:] = (t[1:] - t[:-1] + 128) & 0xFF
            packed = zlib.compress(d.astype(np.uint8).tobytes())
            raw = packed if len(packed) < len(raw) else raw  # as OpenEXR: raw when not smaller
        chunks.append(struct.pack("<ii", y0, len(raw)) + raw)
    version = 2 | (0x200 if tiled else 0)
    start = 8 + len(header) + 8 * len(chunks)
    offsets, pos = [], start
    for c in chunks:
        offsets.append(pos)
        pos += len(c)
    with open(path, "wb") as f:
        f.write(struct.pack("<iI", 20000630, version) + header)
        f.write(struct.pack(f"<{len(offsets)}Q", *offsets))
        f.write(b"".join(chunks))


@pytest.mark.parametrize("compression", [0, 3])
def test_exr_reader_decodes_what_was_written(tmp_path, compression):
    rng = np.random.default_rng(7)
    # Depth-like values (a few hundred distinct ones) compress, so the ZIP path is taken.
    z = np.round(rng.uniform(0.1, 2.0, size=(37, 23)), 2).astype(np.float32)
    z[3:9, 4:7] = 0
    g = np.round(rng.uniform(-1, 1, size=(37, 23)), 1).astype(np.float16)
    path = tmp_path / "a.exr"
    write_exr(path, {"Z": z, "G": g}, compression=compression)
    planes = graspforge.read_exr(path)
    np.testing.assert_array_equal(planes["Z"], z)
    np.testing.assert_array_equal(planes["G"], g)
    np.testing.assert_array_equal(graspforge.read_exr_channel(path), z)
    with pytest.raises(graspforge.ExrError, match=r"no 'Y' channel \(it has \['G', 'Z'\]\)"):
        graspforge.read_exr_channel(path, "Y")


def test_exr_reader_refuses_what_it_cannot_read(tmp_path):
    z = np.ones((4, 4), np.float32)
    write_exr(tmp_path / "piz.exr", {"Z": z}, compression=4)
    with pytest.raises(graspforge.ExrError, match="compression PIZ.*Debian 12 packages no Python"):
        graspforge.read_exr(tmp_path / "piz.exr")
    write_exr(tmp_path / "tiled.exr", {"Z": z}, tiled=True)
    with pytest.raises(graspforge.ExrError, match="tiled"):
        graspforge.read_exr(tmp_path / "tiled.exr")
    (tmp_path / "no.exr").write_bytes(b"\x89PNG\r\n\x1a\n")
    with pytest.raises(graspforge.ExrError, match="not an OpenEXR file"):
        graspforge.read_exr(tmp_path / "no.exr")
    good = tmp_path / "cut.exr"
    write_exr(good, {"Z": z}, compression=3)
    data = good.read_bytes()
    good.write_bytes(data[:-5])
    with pytest.raises(graspforge.ExrError, match="cut.exr"):
        graspforge.read_exr(good)


def closed(faces):
    """Every edge of a closed, consistently oriented mesh appears once in each direction."""
    edges = {}
    for f in faces:
        for a, b in ((f[0], f[1]), (f[1], f[2]), (f[2], f[0])):
            edges[(a, b)] = edges.get((a, b), 0) + 1
    return all(n == 1 and edges.get((b, a)) == 1 for (a, b), n in edges.items())


def signed_volume(v, f):
    a, b, c = v[f[:, 0]], v[f[:, 1]], v[f[:, 2]]
    return float(np.einsum("ij,ij->i", a, np.cross(b, c)).sum() / 6)


def test_box_and_prism_are_closed_outward_solids():
    v, f = geometry.box((0, 0, 0), (1, 2, 3))
    assert closed(f) and abs(signed_volume(v, f) - 6) < 1e-12
    v, f = geometry.prism(1.0, 0.0, 2.0, sides=64)
    assert closed(f)
    assert abs(signed_volume(v, f) - 2 * 64 / 2 * np.sin(2 * np.pi / 64)) < 1e-9


def test_parallel_jaw_gripper_mesh_wraps_its_contacts():
    T = np.eye(4)
    T[:3, 3] = [0.1, 0.2, 0.3]
    contacts = np.array([[0.07, 0.2, 0.3], [0.13, 0.2, 0.3]])  # width 0.06 along x
    v, f = geometry.gripper_mesh("parallel_jaw", {"finger_length": 0.05}, contacts, T)
    local = v  # the gripper frame
    assert closed(f[:12]) and f.max() < len(v)
    # The fingers' inner faces touch the contacts; the body lies on the -z side of the TCP.
    inner = sorted(set(np.round(local[:16, 0], 9)))
    assert -0.03 in inner and 0.03 in inner
    assert local[:, 2].max() <= 0.0025 + 1e-12 and local[:, 2].min() < -0.05
    v2, _ = geometry.gripper_mesh("parallel_jaw", {"finger_length": 0.05}, contacts, T,
                                  mode="expand")
    assert np.abs(v2[:16, 0]).max() <= 0.03 + 1e-12  # expand: fingers inside the pair
    with pytest.raises(ValueError, match="unknown gripper type"):
        geometry.gripper_mesh("octopus", {}, contacts, T)


def test_vacuum_and_three_finger_gripper_meshes():
    v, f = geometry.gripper_mesh("vacuum", {"cup_radius": 0.02, "approach_length": 0.1},
                                 np.zeros((1, 3)), np.eye(4))
    r = np.linalg.norm(v[:, :2], axis=1)
    assert abs(r.max() - 0.02) < 1e-12 and v[:, 2].max() == 0 and abs(v[:, 2].min() + 0.12) < 1e-12
    c = np.array([[0.03, 0, 0], [-0.015, 0.026, 0], [-0.015, -0.026, 0]])
    v, f = geometry.gripper_mesh("three_finger", {"finger_length": 0.06}, c, np.eye(4))
    # one finger box (8 vertices) just outside each contact
    for k in range(3):
        centre = v[8 * k:8 * k + 8, :2].mean(axis=0)
        radial = c[k, :2] / np.linalg.norm(c[k, :2])
        assert abs(centre @ radial - (np.linalg.norm(c[k, :2]) + 0.003)) < 1e-9
