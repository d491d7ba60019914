"""Models, step maps, fixed points, policies and job results pickle and deep-copy (issue 30), so that
multiprocessing, joblib and caches work: each round trip gives an object with the same answers, bit
for bit, and a multiprocessing Pool maps a StepMap and a Model across processes."""
import copy
import multiprocessing
import pickle

import numpy as np
import pytest

import saunter
from conftest import SHIPPED_POLICY, SOURCE_DIR

A_START = [0.4, -1.6, 1.75]


def round_trip(x):
    return pickle.loads(pickle.dumps(x))


def same_step(a, b):
    """Two step results are the same to the last bit."""
    for k, v in vars(a).items():
        w = getattr(b, k)
        if isinstance(v, np.ndarray):
            np.testing.assert_array_equal(v, w)
        else:
            assert v == w, k


# ---- models and step maps ------------------------------------------------------------------------

@pytest.mark.parametrize("make", [lambda: saunter.Model("arc-foot"), lambda: saunter.Model("rimless"),
                                  lambda: saunter.Model(params=SOURCE_DIR / "data" / "models" / "arc_foot.toml")])
def test_a_model_pickles_and_copies_to_an_equal_model(make):
    m = make()
    for c in (round_trip(m), copy.deepcopy(m), copy.copy(m)):
        assert c == m and hash(c) == hash(m) and repr(c) == repr(m)
        assert c.parameters == m.parameters and c.section_names == m.section_names and c.params == m.params


def test_a_model_keeps_its_pickled_parameters_when_its_file_changes(tmp_path):
    f = tmp_path / "heavy.toml"
    f.write_text('model = "arc-foot"\n[parameters]\nm2 = 2.5\nJ1 = 0.0123456789012345\n')
    m = saunter.Model("arc-foot", params=f)
    data = pickle.dumps(m)
    f.write_text('model = "arc-foot"\n[parameters]\nm2 = 9.0\n')
    c = pickle.loads(data)
    assert c.parameters["m2"] == 2.5 and c.parameters["J1"] == 0.0123456789012345
    assert c == m and c != saunter.Model("arc-foot", params=f)
    f.unlink()
    assert pickle.loads(data) == m  # the file gone: the values are in the pickle
    s, k = A_START, 0.078
    same_step(saunter.StepMap(m).step(s, k), saunter.StepMap(pickle.loads(data)).step(s, k))


def test_a_step_map_pickles_and_copies_to_a_map_of_its_own():
    sm = saunter.StepMap("arc-foot", rtol=1e-9, integrator="sundials", t_max=3.0)
    for c in (round_trip(sm), copy.deepcopy(sm)):
        assert c is not sm and repr(c) == repr(sm) and c.model == sm.model
        same_step(sm.step(A_START, 0.078), c.step(A_START, 0.078))
        np.testing.assert_array_equal(sm.jacobian(A_START, 0.078).dP_ds, c.jacobian(A_START, 0.078).dP_ds)


def test_a_fixed_point_pickles_with_every_field():
    fp = saunter.StepMap("arc-foot").newton(A_START, 0.078)
    c = round_trip(fp)
    assert repr(c) == repr(fp)
    for k, v in fp.as_dict().items():
        np.testing.assert_array_equal(np.asarray(c.as_dict()[k]), np.asarray(v), err_msg=k)
    assert c.names == fp.names and c.dslope.tolist() == fp.dslope.tolist()


# ---- policies ------------------------------------------------------------------------------------

def test_a_policy_pickles_and_copies_to_the_same_actions_bit_for_bit():
    pol = saunter.Policy(SHIPPED_POLICY)
    rng = np.random.default_rng(3)
    states = np.array(A_START) + rng.normal(0, 0.05, size=(50, 3))
    slopes = rng.uniform(0.02, 0.15, size=50)
    for c in (round_trip(pol), copy.deepcopy(pol)):
        assert c == pol and c.path == pol.path and c.to_json() == pol.to_json()
        for s, k in zip(states, slopes):
            assert c(s, k) == pol(s, k)
    with pytest.raises(TypeError):
        hash(pol)  # equal by weights: explicitly unhashable


def test_a_trained_policy_without_a_file_pickles(tmp_path):
    pol = saunter.train(budget="200-updates", eval_every=200, warmup=100, eval_slopes=2, eval_per_slope=1).policy
    c = round_trip(pol)
    assert c.path is None and c(A_START, 0.078) == pol(A_START, 0.078)
    c.save(tmp_path / "p.json")
    assert saunter.Policy(tmp_path / "p.json")(A_START, 0.078) == pol(A_START, 0.078)


# ---- job results ---------------------------------------------------------------------------------

JOBS = {
    "simulate": lambda: saunter.simulate(init="a", steps=5, trajectory=True),
    "fixed_point": lambda: saunter.fixed_point(slope=0.078),
    "continuation": lambda: saunter.continuation(slope_min=0.05, slope_max=0.08, max_period=1),
    "bifurcation": lambda: saunter.bifurcation(slope_min=0.05, slope_max=0.1, slopes=3, transient=20, record=4),
    "basin": lambda: saunter.basin(init="a", cells=12, steps=20),
    "basin_sweep": lambda: saunter.basin_sweep(init="a", cells=6, steps=15, slope_min=0.07, slope_max=0.08, slopes=2),
    "compare": lambda: saunter.compare(controller=["passive"], slope_min=0.07, slope_max=0.08, slopes=1,
                                       basin_cells=4, effort_starts=1),
    "evaluate": lambda: saunter.evaluate(str(SHIPPED_POLICY), slopes=2, per_slope=1, steps=20),
    "train": lambda: saunter.train(budget="200-updates", eval_every=200, warmup=100, eval_slopes=2, eval_per_slope=1),
}


def equal_values(a, b, where):
    if isinstance(a, dict):
        assert isinstance(b, dict) and list(a) == list(b), where
        for k in a:
            equal_values(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, (list, tuple)):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b)):
            equal_values(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif hasattr(a, "__dict__") and type(a).__name__ == "SimpleNamespace":
        equal_values(vars(a), vars(b), where)
    elif isinstance(a, saunter.FixedPoint):
        assert repr(a) == repr(b), where
    elif isinstance(a, saunter.Policy):
        assert a == b, where
    elif isinstance(a, float) and np.isnan(a):
        assert np.isnan(b), where
    else:
        assert a == b, where


@pytest.mark.parametrize("job", sorted(JOBS))
def test_a_result_pickles_to_the_same_tables_and_fields(job):
    r = JOBS[job]()
    c = round_trip(r)
    assert isinstance(c, saunter.StoredResult) and c.result_type == type(r).__name__
    names = saunter._result_properties(type(r))
    assert names and set(names) <= set(vars(c))
    for name in names:
        equal_values(getattr(r, name), getattr(c, name), name)
    assert c.json() == r.json() and c.report() == r.report() and str(c) == str(r) and repr(c) == repr(r)
    assert c._repr_html_() == r._repr_html_()
    assert round_trip(c).json() == r.json()  # a stored result pickles too
    assert copy.deepcopy(r) is r and copy.copy(r) is r  # read-only: a copy is the result itself


def test_a_stored_basin_gives_the_images_and_the_sequence_of_the_original():
    b = saunter.basin(init="a", cells=10, steps=20)
    c = round_trip(b)
    for pixel in (1, 3):
        np.testing.assert_array_equal(c.image(pixel), b.image(pixel))
    f = saunter.fixed_point(slope=0.078)
    g = round_trip(f)
    assert len(g) == len(f) and [repr(x) for x in g] == [repr(x) for x in f] and repr(g[0]) == repr(f[0])
    with pytest.raises(saunter.OptionError, match="^out: "):
        c.write()


# ---- across processes ----------------------------------------------------------------------------

def step_from(task):
    sm, section, slope = task
    return sm.step(section, slope).section


def gait_of(task):
    model, slope = task
    return saunter.fixed_point(model, slope=slope)


def test_a_pool_maps_a_step_map_and_a_model_across_processes():
    sm = saunter.StepMap("arc-foot")
    slopes = [0.06, 0.07, 0.078, 0.09]
    # fork: the tasks and the results still go through pickle between the processes.
    with multiprocessing.get_context("fork").Pool(2) as pool:
        sections = pool.map(step_from, [(sm, A_START, k) for k in slopes])
        gaits = pool.map(gait_of, [(saunter.Model("arc-foot"), k) for k in slopes[:2]])
    for k, s in zip(slopes, sections):
        np.testing.assert_array_equal(s, sm.step(A_START, k).section)
    for k, g in zip(slopes, gaits):
        assert g.result_type == "FixedPointResult"
        np.testing.assert_array_equal(g.table["theta1"], saunter.fixed_point(slope=k).table["theta1"])
