"""README's Python examples (python/examples/): they run, print what README shows, and README and
the Python chapter of the manual (docs/python.md) hold them verbatim (so they cannot drift)."""
import os
import re
import shutil
import subprocess
import sys

import pytest

from conftest import INSTALLED, PYDIR, REPO, nasa_path

EXAMPLES = os.path.join(PYDIR, "examples")


def _env():
    env = dict(os.environ)
    if not INSTALLED:  # the package of this checkout; installed: the venv's own
        env["PYTHONPATH"] = PYDIR + os.pathsep + env.get("PYTHONPATH", "")
    env["PYTHONDONTWRITEBYTECODE"] = "1"
    return env


# The documents that show the examples: the front page and the manual's Python chapter.
HOLDERS = ("README.md", os.path.join("docs", "python.md"))


def test_readme_holds_the_examples():
    for holder in HOLDERS:
        readme = open(os.path.join(REPO, holder), encoding="utf-8").read()
        for name in ("bluntfin.py", "test_golden.py"):
            text = open(os.path.join(EXAMPLES, name), encoding="utf-8").read().rstrip("\n")
            assert "```python\n" + text + "\n```" in readme, (holder, name)
    lines = open(os.path.join(EXAMPLES, "bluntfin.py")).read().rstrip("\n").split("\n")
    assert len(lines) <= 10


def test_bluntfin_example():
    nasa_path("bluntfinxyz.bin")
    env = _env()
    env.setdefault("CVR_DATA", os.path.join(REPO, "..", "shared", "data"))
    p = subprocess.run([sys.executable, os.path.join(EXAMPLES, "bluntfin.py")], cwd=REPO, env=env,
                       capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    m = re.match(r"blunt fin, incoherent vs oracle: rgb rmse (\d\.\d{6}), psnr ([\d.]+) dB \(37479 cells, ", p.stdout)
    assert m, p.stdout
    assert 0.0 < float(m.group(1)) < 0.01
    for holder in HOLDERS:  # README and docs/python.md show this run's numbers
        readme = open(os.path.join(REPO, holder), encoding="utf-8").read()
        assert "rgb rmse %s, psnr %s dB" % (m.group(1), m.group(2)) in readme, holder


def _pytest(args, cwd):
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider"] + args, cwd=cwd,
                          env=_env(), capture_output=True, text=True, timeout=300)


def test_golden_example():
    p = _pytest([os.path.join(EXAMPLES, "test_golden.py")], REPO)
    assert p.returncode == 0 and "1 passed" in p.stdout, p.stdout + p.stderr


def test_golden_example_first_run_writes_the_golden(tmp_path):
    """Where the golden file is missing, the first run writes the oracle there and skips; the
    second passes against it."""
    d = tmp_path / "python" / "examples"
    d.mkdir(parents=True)
    shutil.copy(os.path.join(EXAMPLES, "test_golden.py"), d)
    (tmp_path / "data" / "examples").mkdir(parents=True)
    golden = tmp_path / "data" / "examples" / "golden-ogrid.exr"
    p = _pytest([str(d / "test_golden.py")], str(tmp_path))
    assert p.returncode == 0 and "1 skipped" in p.stdout and golden.is_file(), p.stdout + p.stderr
    p = _pytest([str(d / "test_golden.py")], str(tmp_path))
    assert p.returncode == 0 and "1 passed" in p.stdout, p.stdout + p.stderr
    import cvr
    stored = cvr.read_image(os.path.join(REPO, "data", "examples", "golden-ogrid.exr"))
    written = cvr.read_image(golden)
    # the EXR the C example uses was written by the CLI from the same oracle: the same floats
    assert (stored == written).all()
