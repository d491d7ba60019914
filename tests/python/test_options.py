"""Bad options raise saunter.OptionError, a ValueError naming the keyword as the Python user wrote it
(not the C++ field: tol, not tolerance; slopes, not slope_count), before anything runs; nothing a
user passes crashes the interpreter."""
import os
import subprocess
import sys

import numpy as np
import pytest

import saunter


@pytest.mark.parametrize("call, option", [
    (lambda: saunter.basin(init="a", cells=0), "cells"),
    (lambda: saunter.basin(init="a", steps=0), "steps"),                    # field max_steps
    (lambda: saunter.basin(init="a", pixel=99), "pixel"),
    (lambda: saunter.basin(init="a", method="nearest"), "method"),
    (lambda: saunter.basin(init="a", axes="theta1,bogus"), "axes"),
    (lambda: saunter.basin(init="a", range1=(0.5, 0.1)), "range1"),
    (lambda: saunter.basin(init="zz"), "init"),
    (lambda: saunter.fixed_point(slope=0.078, tol=-1.0), "tol"),           # field tolerance
    (lambda: saunter.fixed_point(slope=0.078, period=0), "period"),
    (lambda: saunter.fixed_point(slope=float("nan")), "slope"),
    (lambda: saunter.fixed_point(slope=0.078, guess=[0.1, 0.2]), "guess"),
    (lambda: saunter.bifurcation(slope_min=0.1, slope_max=0.05, slopes=3), "slope_max"),
    (lambda: saunter.bifurcation(slope_min=0.05, slope_max=0.1, slopes=0), "slopes"),  # field slope_count
    (lambda: saunter.bifurcation(slope_min=0.05, slope_max=0.1, slopes=3, mode="backwards"), "mode"),
    (lambda: saunter.simulate(steps=-1), "steps"),
    (lambda: saunter.simulate(torque=0.1, controller="energy-best"), "torque"),
    (lambda: saunter.simulate(rtol=-1), "rtol"),
    (lambda: saunter.basin_sweep(init="a", slope_min=0.07, slope_max=0.08, slopes=0), "slopes"),
    (lambda: saunter.basin(init="a", resume=True), "resume"),
    (lambda: saunter.basin(init="a", cells="many"), "cells"),                 # wrong type
    (lambda: saunter.fixed_point(slope="steep"), "slope"),
    (lambda: saunter.basin(init="a", threads=-2), "threads"),
    (lambda: saunter.basin(init="a", progress=42), "progress"),
    (lambda: saunter.fixed_point(slope=0.078, seed=-1), "seed"),
    (lambda: saunter.basin(init="a", controller=lambda s, slope: 0.0), "controller"),
])
def test_bad_option_raises_value_error_naming_it(call, option):
    with pytest.raises(ValueError) as e:
        call()
    assert isinstance(e.value, saunter.OptionError), repr(e.value)
    assert e.value.option == option, str(e.value)
    assert str(e.value).startswith(option), str(e.value)


def test_other_options_in_a_reason_are_named_the_python_way():
    with pytest.raises(saunter.OptionError) as e:
        saunter.simulate(torque=0.1, controller="energy-best")
    assert "give torque or controller" in str(e.value)


def test_bad_input_that_is_not_an_option_is_a_value_error():
    with pytest.raises(ValueError, match="policy"):
        saunter.simulate(controller="policy:/nonexistent/policy.json")
    with pytest.raises(ValueError):
        saunter.Model("no-such-model")
    with pytest.raises(ValueError, match="section"):
        saunter.StepMap().step([0.1, 0.2], 0.078)  # the arc-foot section has three values
    with pytest.raises(ValueError):
        saunter.StepMap().step([np.nan, -1.0, 1.0], 0.078)


def test_unknown_keyword_is_a_type_error_with_a_suggestion():
    with pytest.raises(TypeError, match="slope_min"):
        saunter.bifurcation(slopemin=0.05, slope_max=0.1, slopes=3)
    with pytest.raises(TypeError):
        saunter.basin("arc-foot", "extra")


def test_none_keeps_the_default():
    r = saunter.simulate(init="a", steps=3, dt=None, controller=None)
    assert r.controller == "passive"


def test_a_file_that_cannot_be_written_is_an_os_error(tmp_path):
    r = saunter.basin(init="a", cells=4, steps=5, no_png=True, out=tmp_path / "sub" / "b.csv")
    # The folder becomes a file: writing again cannot create it.
    for p in (tmp_path / "sub").iterdir():
        p.unlink()
    (tmp_path / "sub").rmdir()
    (tmp_path / "sub").write_text("in the way")
    with pytest.raises(OSError):
        r.write()


def test_abuse_does_not_crash_the_interpreter():
    # Run in a child so that a crash shows as a signal, not as a dead test runner.
    code = r"""
import saunter, numpy as np
sm = saunter.StepMap()
for bad in ([], [1], "abc", None, [[1, 2, 3]], np.zeros((3, 3)), [1e308, -1e308, 1e308], object()):
    for f in (lambda: sm.step(bad, 0.078), lambda: sm.jacobian(bad, 0.078), lambda: sm.walk(bad, 0.078, 5),
              lambda: sm.newton(bad, 0.078), lambda: saunter.floquet(bad)):
        try:
            f()
        except (ValueError, TypeError, RuntimeError):
            pass
for kw in ({"cells": [0, 0, 0, 0]}, {"cells": 10**12}, {"range1": (1, 2, 3)}, {"dir1": "x"}, {"span1": -1},
           {"axes": 5}, {"init": [1, 2]}, {"steps": 10**20}, {"controller": 3}, {"model": 7}):
    try:
        saunter.basin(init=kw.pop("init", "a"), **kw)
    except (ValueError, TypeError, MemoryError):
        pass
print("survived")
"""
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, timeout=600)
    assert p.returncode == 0 and "survived" in p.stdout, (p.returncode, p.stdout, p.stderr)
