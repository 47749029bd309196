"""The I6 coefficient table in src/view/segment_integral.c is exactly what its generator,
tools/gen_segment_series.py, prints (exact rationals rounded once; the degree cuts beside it)."""
import os
import subprocess
import sys

import pytest

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
GEN = os.path.join(REPO, "tools", "gen_segment_series.py")
SRC = os.path.join(REPO, "src", "view", "segment_integral.c")


def test_i6_table_is_the_generators_output():
    if not (os.path.isfile(GEN) and os.path.isfile(SRC)):
        pytest.skip("not a source checkout")
    r = subprocess.run([sys.executable, GEN, "--check", SRC], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stderr


def test_the_check_can_fail(tmp_path):
    if not (os.path.isfile(GEN) and os.path.isfile(SRC)):
        pytest.skip("not a source checkout")
    with open(SRC, encoding="utf-8") as f:
        text = f.read()
    bad = tmp_path / "segment_integral.c"
    bad.write_text(text.replace("-0.06666666666666667,", "-0.06666666666666668,", 1), encoding="utf-8")
    r = subprocess.run([sys.executable, GEN, "--check", str(bad)], capture_output=True, text=True, timeout=60)
    assert r.returncode == 1 and "differs" in r.stderr
