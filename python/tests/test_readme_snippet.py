"""The README's Python block, run as it is from a folder holding a real export in out/."""

import os
import re
import subprocess
import sys

import graspforge
from conftest import PACKAGE_DIR, SOURCE_DIR, run_export


def snippet():
    with open(os.path.join(SOURCE_DIR, "README.md"), encoding="utf-8") as f:
        text = f.read()
    m = re.search(r"<!-- python-snippet:begin -->\n```python\n(.*?)```\n<!-- python-snippet:end -->",
                  text, re.S)
    assert m, "README.md has no python-snippet block"
    return m.group(1)


def test_readme_snippet_prints_visible_contacts(tmp_path):
    code = snippet()
    assert "import graspforge" in code
    lines_of_code = [l for l in code.splitlines() if l.strip() and not l.startswith("import")]
    assert len(lines_of_code) <= 5
    (tmp_path / "snippet.py").write_text(code)
    run_export(tmp_path / "out", ["render.views=2"])
    r = subprocess.run([sys.executable, "snippet.py"], capture_output=True, text=True, cwd=tmp_path,
                       env=dict(os.environ, PYTHONPATH=PACKAGE_DIR))
    assert r.returncode == 0, r.stderr
    view = graspforge.open(tmp_path / "out").objects[0].views[0]
    cand = view.object.candidates
    expected = [(g.candidate, p[2]) for g in view.grasps() for p in g.contacts]
    lines = r.stdout.splitlines()
    # One line per visible contact: candidate id, width, epsilon, depth at its pixel, z.
    assert len(lines) == len(expected) >= 5
    tol = view.object.dataset.config["render"]["depth_tolerance"]
    for line, (i, z) in zip(lines, expected):
        f = line.split()
        assert len(f) == 5, line
        assert int(f[0]) == i
        assert float(f[1]) == cand.width[i]
        assert float(f[2]) == cand.metrics["epsilon"][i]
        assert abs(float(f[4]) - z) < 1e-6
        assert float(f[3]) > 0 and abs(float(f[3]) - float(f[4])) <= tol + 1e-4, line
