"""Late validation and poor messages found by the probe of issue 30: a bad third controller was
refused seconds into the run, a directory given as a file was reported as something else, a 2-D
state as "must be a real number", and a wrong argument type to a StepMap, Model or Controller method
as pybind11's dump of every parameter's type. Each message here names the argument and what was
given."""
import numpy as np
import pytest

import saunter
from conftest import SHIPPED_POLICY

A_START = [0.4, -1.6, 1.75]


# ---- refused before any work ---------------------------------------------------------------------

def test_compare_refuses_a_bad_third_controller_before_the_first_row():
    rows = []

    def progress(done, total, unit):
        if done > 0:
            rows.append(done)

    with pytest.raises(saunter.OptionError) as e:
        saunter.compare(controller=["passive", "torque:0.1", "pid:1"], slope_min=0.07, slope_max=0.08, slopes=2,
                        basin_cells=4, effort_starts=1, threads=1, progress=progress)
    assert e.value.option == "controller" and "'pid:1'" in str(e.value)
    assert rows == []  # the passive and torque rows of the first slope were not computed first


def test_metastability_refuses_a_bad_controller_before_it_resolves_the_start():
    # The start (here a bad one, which would be refused first) may take a gait search: the
    # controllers are checked before it.
    with pytest.raises(saunter.OptionError) as e:
        saunter.metastability(controller=["passive", "energy:k=2,bogus=1"], init="1,2", slope=0.05)
    assert e.value.option == "controller", str(e.value)


# ---- files that are directories --------------------------------------------------------------

def test_policy_save_to_a_directory_says_it_is_a_directory(tmp_path):
    pol = saunter.Policy(SHIPPED_POLICY)
    with pytest.raises(IsADirectoryError, match="is a directory; give a file name") as e:
        pol.save(tmp_path)
    assert e.value.filename == str(tmp_path)
    assert list(tmp_path.iterdir()) == [] and pol.path == str(SHIPPED_POLICY)


@pytest.mark.parametrize("call", [
    lambda d: saunter.Model("arc-foot", params=d),
    lambda d: saunter.StepMap("arc-foot", params=d),
    lambda d: saunter.fixed_point(params=d, slope=0.078),
])
def test_a_parameter_file_that_is_a_directory_says_so(call, tmp_path):
    with pytest.raises(ValueError, match=f"parameter file {tmp_path}: is a directory, not a TOML file") as e:
        call(tmp_path)
    assert "missing string key" not in str(e.value)


# ---- a state of the wrong shape --------------------------------------------------------------

@pytest.mark.parametrize("init", [np.array([A_START]), [A_START], np.array([A_START, A_START])])
def test_a_2d_start_is_refused_as_2d(init):
    with pytest.raises(saunter.OptionError) as e:
        saunter.simulate(init=init, slope=0.078, steps=2)
    assert e.value.option == "init"
    assert "one flat sequence of numbers (one state), not a sequence of sequences" in str(e.value)
    assert "real number" not in str(e.value)


def test_a_flat_start_of_any_kind_still_works():
    for init in (A_START, np.array(A_START), np.array(A_START, dtype=np.float32)[::1], tuple(A_START)):
        assert saunter.simulate(init=init, slope=0.078, steps=2).summary["steps_walked"] == 2


# ---- wrong argument types to methods --------------------------------------------------------------

SM = saunter.StepMap("arc-foot")
M = saunter.Model("arc-foot")
C = saunter.Controller("torque:0.1")

WRONG_TYPES = [
    (lambda: SM.step(A_START, "0.078"), r"StepMap.step(): slope must be a number, got str '0.078'"),
    (lambda: SM.step(A_START, 0.078, step_index=1.5), r"StepMap.step(): step_index must be an integer, got float 1.5"),
    (lambda: SM.jacobian(A_START, None), r"StepMap.jacobian(): slope must be a number, got NoneType None"),
    (lambda: SM.periodic(A_START, 0.078, period="2"), r"StepMap.periodic(): period must be an integer, got str '2'"),
    (lambda: SM.walk(A_START, 0.078, steps=10.0), r"StepMap.walk(): steps must be an integer, got float 10.0"),
    (lambda: SM.walk(A_START, 0.078, convergence_tol="x"), r"StepMap.walk(): convergence_tol must be a number"),
    (lambda: SM.newton(A_START, True), r"StepMap.newton(): slope must be a number, got bool True"),
    (lambda: SM.newton(A_START, 0.078, max_iterations=[3]), r"StepMap.newton(): max_iterations must be an integer"),
    (lambda: SM.search([0.078]), r"StepMap.search(): slope must be a number, got list [0.078]"),
    (lambda: SM.search(0.078, seed=1.0), r"StepMap.search(): seed must be an integer"),
    (lambda: SM.map([A_START], 0.078, threads="2"), r"StepMap.map(): threads must be an integer, got str '2'"),
    (lambda: SM.map([A_START], "x"), r"StepMap.map(): slope must be a number or a 1-D array of slopes, got str"),
    (lambda: saunter.StepMap(3), r"StepMap(): model must be a model name or a saunter.Model, got int 3"),
    (lambda: saunter.StepMap("arc-foot", rtol="1e-9"), r"StepMap(): rtol must be a number, got str '1e-9'"),
    (lambda: saunter.StepMap("arc-foot", integrator=1), r"StepMap(): integrator must be a str, got int 1"),
    (lambda: saunter.StepMap("arc-foot", params=b"x.toml"), r"StepMap(): params must be a str, not bytes"),
    (lambda: saunter.Model(1), r"Model(): name must be a str, got int 1"),
    (lambda: saunter.Model("arc-foot", params=2.0), r"Model(): params must be a str or os.PathLike, got float 2.0"),
    (lambda: M.start(init=["a"]), r"Model.start(): init must be a str, got list ['a']"),
    (lambda: M.start("a", slope="0.1"), r"Model.start(): slope must be a number, got str '0.1'"),
    (lambda: M.energy(np.zeros(6), "0"), r"Model.energy(): slope must be a number, got str '0'"),
    (lambda: M.invalid_start(A_START, 1j), r"Model.invalid_start(): slope: must be real numbers, not complex"),
    (lambda: M.section_to_state(A_START, [0.1, 0.2]), r"Model.section_to_state(): slope must be a number"),
    (lambda: M.plausible_section_box(None), r"Model.plausible_section_box(): slope must be a number"),
    (lambda: saunter.Controller("passive", slope="0.1"), r"Controller(): slope must be a number, got str '0.1'"),
    (lambda: saunter.Controller("passive", model=M.parameters), r"Controller(): model must be a model name"),
    (lambda: C.step_torque(A_START, 0.078, step="0"), r"Controller.step_torque(): step must be an integer"),
]


@pytest.mark.parametrize("call, message", WRONG_TYPES, ids=[m.split(":")[0] for _c, m in WRONG_TYPES])
def test_a_wrong_argument_type_names_the_method_and_the_argument(call, message):
    with pytest.raises(TypeError) as e:
        call()
    assert str(e.value).startswith(message), str(e.value)
    assert "incompatible function arguments" not in str(e.value)


def test_numbers_of_every_kind_are_still_taken():
    # What pybind11 took: ints for floats, NumPy scalars and 0-d arrays, objects with __index__.
    r = SM.step(A_START, np.float64(0.078))
    assert r.walked and r.section.tolist() == SM.step(A_START, 0.078).section.tolist()
    assert SM.walk(A_START, np.array(0.078), steps=np.int64(3)).steps_walked == 3
    assert SM.periodic(A_START, 0.078, period=np.int16(2)).walked
    assert saunter.StepMap("arc-foot", rtol=1 / 10**9, t_max=3).model == M
    assert M.energy(M.section_to_state(A_START, 0), 0) == M.energy(M.section_to_state(A_START, 0.0), 0.0)


def test_an_integer_out_of_range_is_a_value_error():
    with pytest.raises(ValueError, match=r"^StepMap.periodic\(\): period: 10000000000 is out of range"):
        SM.periodic(A_START, 0.078, period=10**10)
    with pytest.raises(ValueError, match=r"^StepMap.search\(\): seed: -1 is out of range \[0, "):
        SM.search(0.078, seed=-1)


def test_signatures_still_show_the_argument_types():
    # help() and the type stubs read pybind11's signatures: the arguments taken as they are (to name
    # them in the TypeError) keep their types there.
    assert "slope: float, controller: handle = 'passive', step_index: int = 0" in SM.step.__doc__
    assert "rtol: float = 1e-10, integrator: str = 'fast', t_max: Optional[float] = None" in saunter.StepMap.__init__.__doc__
    assert "name: Optional[str] = None, params: Optional[os.PathLike] = None" in saunter.Model.__init__.__doc__
    assert "seed: int = 1" in SM.search.__doc__ and "slope: Optional[float] = None" in M.start.__doc__
