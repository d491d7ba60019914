"""The acceptance of issue 17: the one-liner prints the passive gait at slope 0.078 and its multipliers."""
import os
import re
import subprocess
import sys


def test_one_liner_prints_the_gait_and_its_multipliers():
    p = subprocess.run(
        [sys.executable, "-c", "import saunter; print(saunter.fixed_point('arc-foot', slope=0.078))"],
        capture_output=True, text=True, env=os.environ, timeout=600)
    assert p.returncode == 0, p.stderr
    out = p.stdout
    assert re.search(r"theta1=0\.39946\d*", out), out
    assert "multipliers" in out
    # The consumer example's numbers (docs/library.md): 0.116262 +- 0.297063i, -0.024421 (the report
    # prints eight digits: 0.11626172+0.2970629i).
    assert re.search(r"0\.11626\d*\+0\.29706\d*i", out) and re.search(r"-0\.02442\d*", out), out
    assert "stable" in out


def test_result_object_holds_the_numbers():
    import numpy as np
    import saunter

    r = saunter.fixed_point("arc-foot", slope=0.078, guess=[0.39, -1.7, -0.9])
    assert r.from_guess and len(r) == 1
    gait = r.gait
    assert gait.converged and gait.stable
    np.testing.assert_allclose(gait.state[0], 0.399463, atol=1e-6)
    mu = gait.multipliers
    assert mu.dtype == complex and mu.shape == (3,)
    np.testing.assert_allclose(sorted(abs(mu)), sorted(abs(np.array([0.116262 + 0.297063j, 0.116262 - 0.297063j, -0.024421]))),
                               atol=1e-6)
    np.testing.assert_allclose(gait.spectral_radius, abs(mu).max())
    assert gait.jacobian.shape == (3, 3)
    # The Jacobian's eigenvalues are the multipliers.
    np.testing.assert_allclose(sorted(abs(np.linalg.eigvals(gait.jacobian))), sorted(abs(mu)), atol=1e-12)
    assert "theta1=0.39946" in repr(gait)
