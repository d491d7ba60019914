"""scripts/design_linear.py, the LQR design of the shipped linear controller
(data/controllers/arc-foot-lqr-0.078.json): the Riccati iteration against the scalar closed form,
and the shipped file against a fresh design and the step map's own linearisation."""
import importlib.util
import json
import math

import numpy as np

import saunter
from conftest import SOURCE_DIR

spec = importlib.util.spec_from_file_location("design_linear", SOURCE_DIR / "scripts" / "design_linear.py")
design = importlib.util.module_from_spec(spec)
spec.loader.exec_module(design)


def test_riccati_matches_the_scalar_closed_form():
    # x' = a x + b u, cost q x^2 + r u^2: p solves b^2 p^2 + (r - a^2 r - q b^2) p - q r = 0.
    for a, b, q, r in [(0.5, 1.0, 1.0, 1.0), (0.9, 0.3, 2.0, 0.1), (1.5, 1.0, 1.0, 1.0)]:
        c2, c1, c0 = b * b, r - a * a * r - q * b * b, -q * r
        p = (-c1 + math.sqrt(c1 * c1 - 4 * c2 * c0)) / (2 * c2)
        k = -a * b * p / (r + b * b * p)
        got = design.lqr_gain(np.array([[a]]), np.array([[b]]), np.array([[q]]), np.array([[r]]))
        assert abs(got[0, 0] - k) < 1e-10, (a, b, q, r, got, k)
        assert abs(a + b * k) < 1.0  # the closed loop is stable, even for the unstable a = 1.5


def test_the_shipped_controller_is_the_design_at_its_slope():
    shipped = json.loads((SOURCE_DIR / "data" / "controllers" / "arc-foot-lqr-0.078.json").read_text())
    gait = saunter.fixed_point(slope=0.078).gait
    assert np.allclose(shipped["s_star"], gait.state, atol=1e-9)
    j = saunter.StepMap("arc-foot").jacobian(gait.state, 0.078)
    a, b = np.asarray(j.dP_ds), np.asarray(j.dP_du).reshape(-1, 1)
    k = design.lqr_gain(a, b, np.eye(3), np.array([[1.0]]))
    assert np.allclose(shipped["K"], k.ravel(), rtol=1e-6, atol=1e-9)
    assert max(abs(np.linalg.eigvals(a + b @ k))) < 1.0
    assert shipped["u_max"] == 1.0 and shipped["u0"] == 0.0
