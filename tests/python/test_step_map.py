"""The lower level: models, the step map (one step, a batch, a walk, Jacobians, P^k), Newton and the
search, Floquet multipliers, controllers by spec and as Python functions, policies."""
import numpy as np
import pytest

import saunter
from conftest import SHIPPED_POLICY

GAIT = np.array([0.39946283421933887, -1.6331256938020737, 1.7518529674884624])  # docs/performance.md, slope 0.078
SLOPE = 0.078


def test_models_and_parameters(tmp_path):
    names = [m["name"] for m in saunter.models()]
    assert {"arc-foot", "compass-gait", "simplest", "rimless"} <= set(names)
    m = saunter.Model("arc-foot")
    assert m.section_names == ["theta1", "dtheta1", "dtheta2"] and m.section_dim == 3 and m.has_actuator
    s, slope, source = m.start("a")
    assert slope == pytest.approx(0.078) and s.shape == (3,)
    x = m.section_to_state(s, slope)
    np.testing.assert_allclose(m.state_to_section(x), s)
    assert m.invalid_start(s, slope) is None
    # Parameters from a TOML file.
    toml = tmp_path / "heavy.toml"
    toml.write_text('model = "arc-foot"\n')
    assert saunter.Model("arc-foot", params=toml).params == str(toml)
    assert saunter.Model("simplest").section_dim == 2


def test_one_step_maps_the_gait_to_itself():
    sm = saunter.StepMap("arc-foot")
    r = sm.step(GAIT, SLOPE)
    assert r.walked and r.fall_reason is None
    np.testing.assert_allclose(r.section, GAIT, atol=1e-9)
    assert r.step_period > 0 and r.step_length > 0 and r.energy_loss > 0


def test_jacobian_against_central_differences_and_floquet():
    sm = saunter.StepMap()
    j = sm.jacobian(GAIT, SLOPE)
    h = 1e-6
    fd = np.column_stack([(sm.step(GAIT + h * e, SLOPE).section - sm.step(GAIT - h * e, SLOPE).section) / (2 * h)
                          for e in np.eye(3)])
    np.testing.assert_allclose(j.dP_ds, fd, atol=1e-5)
    f = saunter.floquet(j.dP_ds)
    assert f.stable and f.leading_multiplier == "complex_pair"
    np.testing.assert_allclose(f.spectral_radius, 0.319, atol=1e-3)


def test_newton_search_and_the_job_agree():
    sm = saunter.StepMap()
    fp = sm.newton([0.39, -1.7, -0.9], SLOPE)
    assert fp.converged
    np.testing.assert_allclose(fp.state, GAIT, atol=1e-9)
    job = saunter.fixed_point(slope=SLOPE, guess=[0.39, -1.7, -0.9])
    np.testing.assert_array_equal(job.gait.state, fp.state)
    found = sm.search(SLOPE, starts=20)
    assert any(np.allclose(g.state, GAIT, atol=1e-8) for g in found)
    p2 = sm.periodic(GAIT, SLOPE, period=2)
    assert p2.walked and p2.points.shape == (2, 3)
    np.testing.assert_allclose(p2.dF_ds, fp.jacobian @ fp.jacobian, atol=1e-8)


def test_walk_and_batch():
    sm = saunter.StepMap()
    w = sm.walk(GAIT * [1.02, 1.0, 1.0], SLOPE, steps=60)
    assert not w.fell and w.steps_walked == 60 and w.sections.shape == (61, 3)
    assert w.converged_at is not None
    starts = np.array([GAIT, GAIT * [1.5, 1, 1], [0.1, -3.0, 0.0]])
    b = sm.map(starts, SLOPE, threads=2)
    assert b.section.shape == (3, 3) and b.walked[0]
    np.testing.assert_allclose(b.section[0], sm.step(GAIT, SLOPE).section)
    assert len(b.fall_reason) == 3


def test_python_torque_law_equals_the_same_spec():
    sm = saunter.StepMap()
    spec = sm.walk(GAIT, SLOPE, steps=20, controller="torque:0.05")
    law = sm.walk(GAIT, SLOPE, steps=20, controller=lambda s, slope: 0.05)
    np.testing.assert_array_equal(law.sections, spec.sections)
    # Its Jacobian includes the law's dependence on the step start (central differences of the law).
    k = np.array([0.3, 0.0, 0.0])
    fb = lambda s, slope, step: float(k @ (s - GAIT))  # noqa: E731
    j = sm.jacobian(GAIT, SLOPE, controller=fb)
    h = 1e-6
    fd = np.column_stack([(sm.step(GAIT + h * e, SLOPE, controller=fb).section
                           - sm.step(GAIT - h * e, SLOPE, controller=fb).section) / (2 * h) for e in np.eye(3)])
    np.testing.assert_allclose(j.dP_ds, fd, atol=1e-5)
    assert sm.newton(GAIT, SLOPE, controller=fb).converged


def test_python_torque_law_errors_come_back():
    sm = saunter.StepMap()

    def broken(s, slope):
        raise ZeroDivisionError("inside the law")

    with pytest.raises(ZeroDivisionError, match="inside the law"):
        sm.walk(GAIT, SLOPE, steps=5, controller=broken)
    with pytest.raises(TypeError):
        sm.step(GAIT, SLOPE, controller=lambda s, slope: "not a number")
    with pytest.raises(ZeroDivisionError):
        sm.map(np.array([GAIT] * 8), SLOPE, controller=broken, threads=2)
    with pytest.raises(ValueError, match="actuator"):
        saunter.StepMap("simplest").step([0.2, -0.2], 0.009, controller=lambda s, slope: 0.1)


def test_controllers_and_policies():
    c = saunter.Controller("energy:k=2,ref=0.078")
    assert "energy" in c.name
    pol = saunter.Policy(SHIPPED_POLICY)
    assert pol.model == "arc-foot" and pol.inputs == ["theta1", "dtheta1", "dtheta2", "slope"]
    u = pol(GAIT, SLOPE)
    assert abs(u) <= pol.u_max
    assert saunter.Controller(pol).step_torque(GAIT, SLOPE) == u
    assert saunter.Controller(f"policy:{SHIPPED_POLICY}").step_torque(GAIT, SLOPE) == u
    sm = saunter.StepMap()
    by_object = sm.walk(GAIT, SLOPE, steps=10, controller=pol)
    by_spec = sm.walk(GAIT, SLOPE, steps=10, controller=f"policy:{SHIPPED_POLICY}")
    np.testing.assert_array_equal(by_object.sections, by_spec.sections)
    # A policy as a Python function gives the same walk too (the per-step law is the same).
    by_function = sm.walk(GAIT, SLOPE, steps=10, controller=lambda s, slope: pol(s, slope))
    np.testing.assert_array_equal(by_function.sections, by_spec.sections)


def test_tables_are_data_frames_where_pandas_is_installed():
    pd = pytest.importorskip("pandas")
    r = saunter.simulate(init="a", steps=5)
    try:
        saunter.tables_as = "auto"
        frame = r.steps
    finally:
        saunter.tables_as = "dict"
    assert isinstance(frame, pd.DataFrame)
    columns = r.steps
    assert list(frame.columns) == list(columns)
    np.testing.assert_array_equal(frame["theta1"].to_numpy(), columns["theta1"])
