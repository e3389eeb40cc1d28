"""Fixtures: real exports made by the built graspforge binary (GRASPFORGE_APP) into a temporary
folder, once per test session: parallel jaw with JSON and with HDF5 labels (EXR depth and point
clouds too), vacuum (JSON) and three finger (HDF5), each on the three demo shapes."""

import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
PACKAGE_DIR = os.path.dirname(HERE)
sys.path.insert(0, PACKAGE_DIR)  # the source tree's package, not an installed one
SOURCE_DIR = os.path.dirname(PACKAGE_DIR)

COMMON = ["render.views=3", "selection.max_candidates=40", "sampling.count=400"]
EXPORTS = {
    "parallel_jaw_json": ["gripper.type=parallel_jaw", "export.labels=json", "export.exr=true",
                          "export.points=true"],
    "parallel_jaw_hdf5": ["gripper.type=parallel_jaw", "export.labels=hdf5", "export.exr=true",
                          "export.points=true"],
    "vacuum_json": ["gripper.type=vacuum", "export.labels=json"],
    "three_finger_hdf5": ["gripper.type=three_finger", "export.labels=hdf5"],
}


def app():
    path = os.environ.get("GRASPFORGE_APP")
    if not path or not os.access(path, os.X_OK):
        raise RuntimeError("set GRASPFORGE_APP to the built graspforge binary (CTest does)")
    return path


def run_export(out, settings):
    cmd = [app(), "--headless", "--output", str(out), "--quiet", "--jobs", "2"]
    for s in COMMON + settings:
        cmd += ["--set", s]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} exited {r.returncode}: {r.stderr}")
    return out


@pytest.fixture(scope="session")
def exports(tmp_path_factory):
    base = tmp_path_factory.mktemp("exports")
    return {name: str(run_export(base / name, s)) for name, s in EXPORTS.items()}


@pytest.fixture(scope="session", params=sorted(EXPORTS))
def export(request, exports):
    return exports[request.param]
