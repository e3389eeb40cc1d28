"""`pip install ./python` works offline (Debian's setuptools, no build isolation) and installs a
package that imports outside the source tree."""

import os
import shutil
import subprocess
import sys

from conftest import PACKAGE_DIR


def test_pip_installs_the_package_offline(tmp_path):
    src = tmp_path / "src"
    # A copy: pip builds in place and would leave build/ and *.egg-info in the source tree.
    shutil.copytree(PACKAGE_DIR, src, ignore=shutil.ignore_patterns("tests", "build", "*.egg-info",
                                                                    "__pycache__"))
    target = tmp_path / "site"
    env = dict(os.environ, PIP_NO_INDEX="1", PIP_DISABLE_PIP_VERSION_CHECK="1")
    r = subprocess.run([sys.executable, "-m", "pip", "install", "--no-build-isolation",
                        "--no-deps", "--no-index", "--target", str(target), str(src)],
                       capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stdout + r.stderr
    assert (target / "graspforge" / "dataset.py").is_file()
    assert list(target.glob("graspforge-*.dist-info"))
    r = subprocess.run([sys.executable, "-c", "import graspforge, sys; "
                        "print(graspforge.__file__); print(graspforge.__version__)"],
                       capture_output=True, text=True, cwd=tmp_path,
                       env=dict(os.environ, PYTHONPATH=str(target)))
    assert r.returncode == 0, r.stderr
    path, version = r.stdout.split()
    assert path == str(target / "graspforge" / "__init__.py") and version == "0.1.0"
