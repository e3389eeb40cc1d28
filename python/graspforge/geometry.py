"""Simple gripper models as triangle meshes (numpy arrays), for drawing grasps.

The shapes follow the gripper frames of docs/DATASET.md ("Gripper frames"): the origin at the
tool centre point, +z the approach (the gripper's body on the -z side), x the closing axis of the
parallel jaw. `gripper_mesh` builds boxes and prisms sized from the dataset's gripper dimensions, for
exports without a body record; `body_mesh` rebuilds the exact body an export describes (the
manifest's `grippers.<type>.body`: the boxes its selection swept and its physics simulated).
"""

import numpy as np


def box(lo, hi):
    """An axis-aligned box from corner lo to corner hi: (8 x 3 vertices, 12 x 3 triangles),
    faces wound counter-clockwise seen from outside."""
    lo, hi = np.asarray(lo, float), np.asarray(hi, float)
    v = np.array([[x, y, z] for z in (lo[2], hi[2]) for y in (lo[1], hi[1]) for x in (lo[0], hi[0])])
    f = np.array([[0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
                  [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5]])
    return v, f


def prism(radius, z0, z1, sides=24, center=(0.0, 0.0)):
    """A regular prism (a cylinder's polygon approximation) around the z axis from z0 to z1."""
    t = 2 * np.pi * np.arange(sides) / sides
    ring = np.stack([center[0] + radius * np.cos(t), center[1] + radius * np.sin(t)], axis=1)
    v = np.concatenate([np.column_stack([ring, np.full(sides, z0)]),
                        np.column_stack([ring, np.full(sides, z1)]),
                        [[center[0], center[1], z0], [center[0], center[1], z1]]])
    f = []
    for i in range(sides):
        j = (i + 1) % sides
        f += [[i, j, sides + j], [i, sides + j, sides + i],
              [2 * sides, j, i], [2 * sides + 1, sides + i, sides + j]]
    return v, np.array(f)


def merge(parts):
    """Concatenate (vertices, triangles) pairs into one mesh."""
    vs, fs, n = [], [], 0
    for v, f in parts:
        vs.append(v)
        fs.append(f + n)
        n += len(v)
    return np.concatenate(vs), np.concatenate(fs)


def gripper_mesh(gripper_type, dims, contacts_object, T_object_gripper, mode=None):
    """The gripper at one grasp, in the gripper frame: (vertices V x 3, triangles F x 3).

    gripper_type and dims come from the manifest (`grippers.<type>` and the config);
    contacts_object are the candidate's contacts (C x 3, object frame), T_object_gripper its pose.
    """
    T_go = np.linalg.inv(np.asarray(T_object_gripper, float))
    c = np.asarray(contacts_object, float) @ T_go[:3, :3].T + T_go[:3, 3]  # gripper frame
    if gripper_type == "parallel_jaw":
        length = float(dims.get("finger_length", dims.get("jaw_depth", 0.05)))
        t = max(0.1 * length, 1e-3)  # finger thickness
        b = 2 * t  # finger breadth along y
        half = 0.5 * float(np.linalg.norm(c[1] - c[0])) if len(c) == 2 else 0.5 * dims["max_width"]
        if mode == "expand":
            fingers = [(-half, -half + t), (half - t, half)]
        else:
            fingers = [(-half - t, -half), (half, half + t)]
        outer = half + t
        parts = [box((x0, -b / 2, -length), (x1, b / 2, t / 2)) for x0, x1 in fingers]
        parts.append(box((-outer, -b / 2, -length - t), (outer, b / 2, -length)))  # palm
        parts.append(box((-t / 2, -t / 2, -2 * length - t), (t / 2, t / 2, -length - t)))
        return merge(parts)
    if gripper_type == "vacuum":
        r = float(dims.get("cup_radius", 0.01))
        shaft = float(dims.get("approach_length", 0.1))
        return merge([prism(r, -r, 0.0), prism(r / 3, -r - shaft, -r)])
    if gripper_type == "three_finger":
        length = float(dims.get("finger_length", 0.06))
        t = max(0.1 * length, 1e-3)
        parts, reach = [], t
        for p in c:
            radial = p[:2] / (np.linalg.norm(p[:2]) or 1.0)
            q = p[:2] + radial * t / 2  # the finger's centre, just outside its contact
            parts.append(box((q[0] - t / 2, q[1] - t / 2, -length), (q[0] + t / 2, q[1] + t / 2,
                                                                      t / 2)))
            reach = max(reach, float(np.linalg.norm(q)) + t / 2)
        parts.append(prism(reach, -length - t, -length))  # palm
        parts.append(prism(t / 2, -2 * length - t, -length - t))
        return merge(parts)
    raise ValueError(f"unknown gripper type {gripper_type!r}")


def _part_mesh(shape, size, T, sides=32):
    """One body part (docs/DATASET.md, "The gripper's body") placed by the 4 x 4 T."""
    size = np.asarray(size, float)
    if shape == "box":
        v, f = box(-0.5 * size, 0.5 * size)
    else:
        v, f = prism(size[0], -0.5 * size[2], 0.5 * size[2], sides=sides)
    T = np.asarray(T, float)
    return v @ T[:3, :3].T + T[:3, 3], f


def _frame_from_z(origin, z, x_hint):
    """The right-handed frame with z exactly along z and x the part of x_hint orthogonal to it."""
    z = np.asarray(z, float) / np.linalg.norm(z)
    x = np.asarray(x_hint, float) - np.dot(x_hint, z) * z
    x /= np.linalg.norm(x)
    T = np.eye(4)
    T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3] = x, np.cross(z, x), z, origin
    return T


def body_parts(body, gripper_type, dims=None, contacts_gripper=None, mode=None):
    """The parts of an export's exact gripper body (the manifest's `grippers.<type>.body`, the
    boxes the selection swept and the physics simulated) as a list of (role, shape, size,
    T_gripper_part) in the gripper frame: the open hand without contacts, or the hand at a
    candidate whose contacts are given in the gripper frame (C x 3), placed by the record's
    `at_candidate` rule (docs/DATASET.md, "The gripper's body")."""
    dims = dims or {}
    c = None if contacts_gripper is None else np.asarray(contacts_gripper, float)
    reach_out = None
    if c is not None and gripper_type == "three_finger":
        reach_out = max(float(np.linalg.norm(q[:2])) for q in c)
    out = []
    for p in body["parts"]:
        T = np.asarray(p["T_gripper_part"], float).copy()
        size = np.asarray(p["size"], float).copy()
        if c is not None and "contact" in p:
            q = c[int(p["contact"])]
            if gripper_type == "three_finger":
                r = np.array([q[0], q[1], 0.0])
                r /= np.linalg.norm(r)
                reach = float(dims.get("finger_reach", 0.005))
                centre = q + r * (0.5 * size[0]) + np.array([0, 0, reach - 0.5 * size[2]])
                T = _frame_from_z(centre, [0, 0, 1], -r)
            else:
                d = np.asarray(p["closing"], float)
                s = float(np.dot(q - np.asarray(p["pad"], float), d))
                if mode == "expand":
                    s += size[0]
                T[:3, 3] += s * d
        elif reach_out is not None and p["role"] == "palm":
            size[0] = size[1] = reach_out + float(dims.get("finger_thickness", size[2]))
        out.append((p["role"], p["shape"], size, T))
    return out


def body_mesh(body, gripper_type, dims=None, contacts_gripper=None, mode=None):
    """body_parts as one mesh: (vertices V x 3, triangles F x 3) in the gripper frame, each part a
    closed outward solid, in record order."""
    return merge([_part_mesh(shape, size, T)
                  for _, shape, size, T in body_parts(body, gripper_type, dims, contacts_gripper,
                                                      mode)])
