"""examples/python/paper_figures.py runs (small) and draws its figures, where matplotlib is installed."""
import os
import subprocess
import sys

import pytest

from conftest import SOURCE_DIR


def test_paper_figures(tmp_path):
    pytest.importorskip("matplotlib")
    script = SOURCE_DIR / "examples" / "python" / "paper_figures.py"
    p = subprocess.run([sys.executable, str(script), "--out", str(tmp_path), "--slopes", "12", "--transient", "40",
                        "--record", "16", "--cells", "12", "--steps", "30", "--threads", "2"],
                       capture_output=True, text=True, env=os.environ, timeout=900)
    assert p.returncode == 0, p.stdout + p.stderr
    for name in ("bifurcation.png", "basins.png"):
        f = tmp_path / name
        assert f.exists() and f.stat().st_size > 1000, name
        assert f.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "basin passive" in p.stdout and "basin policy" in p.stdout
