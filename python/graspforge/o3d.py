"""Open3D geometries of a dataset: an object's mesh, a grasp's gripper, a view's point cloud.

Open3D is optional and imported only here, when one of these functions is called.
"""

import numpy as np


def _open3d():
    try:
        import open3d
    except ImportError as e:
        raise ImportError(
            "graspforge's Open3D geometries need the open3d package (Debian 12: apt-get install "
            f"python3-open3d; pip: pip install open3d); importing it failed: {e}") from None
    return open3d


def _triangle_mesh(o3d, vertices, triangles, color):
    m = o3d.geometry.TriangleMesh(o3d.utility.Vector3dVector(np.asarray(vertices, float)),
                                  o3d.utility.Vector3iVector(np.asarray(triangles, np.int32)))
    m.compute_vertex_normals()
    if color is not None:
        m.paint_uniform_color(list(color))
    return m


def mesh(obj):
    """The object's mesh in the object (world) frame: its source file read by Open3D and scaled
    by the report's `scale`, as the exporter did."""
    o3d = _open3d()
    path = obj.mesh_path()
    m = o3d.io.read_triangle_mesh(path)
    if len(m.triangles) == 0:
        raise ValueError(f"{obj.id}: Open3D read no triangles from {path}")
    m.scale(float(obj.report.get("scale", 1.0)), center=np.zeros(3))
    m.compute_vertex_normals()
    return m


def gripper(grasp, frame="camera", color=(0.1, 0.6, 0.1)):
    """The gripper at a Grasp as a TriangleMesh (camera frame, or frame="object")."""
    o3d = _open3d()
    v, f = grasp.gripper_mesh(frame=frame)
    return _triangle_mesh(o3d, v, f, color)


def point_cloud(view, frame="camera"):
    """The view's depth returns as a PointCloud (camera frame, or frame="object")."""
    o3d = _open3d()
    p = view.points().reshape(-1, 3).astype(np.float64)
    p = p[p[:, 2] > 0]
    if frame == "object":
        T = view.T_world_camera
        p = p @ T[:3, :3].T + T[:3, 3]
    elif frame != "camera":
        raise ValueError(f"frame must be 'camera' or 'object', not {frame!r}")
    return o3d.geometry.PointCloud(o3d.utility.Vector3dVector(p))
