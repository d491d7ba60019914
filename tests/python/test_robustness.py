"""Crashes, hangs and silent garbage found by a probe of hostile and odd calls (issue 30): each case
here crashed the interpreter, hung, ignored Ctrl-C or returned garbage before its fix. Calls that
could crash run in a child process, so that a regression fails this test instead of killing pytest."""
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import saunter


def run_child(code, timeout=300):
    """Runs `code` in a fresh interpreter with this one's environment; returns the completed process."""
    return subprocess.run([sys.executable, "-c", textwrap.dedent(code)], capture_output=True, text=True,
                          env=os.environ, timeout=timeout)


def stop_at_first_report(done, total, unit):
    # What Ctrl-C does, at a point that does not depend on timing: the first report of progress.
    if done > 0:
        raise KeyboardInterrupt()


# ---- an interrupted basin --------------------------------------------------------------------

def test_json_of_an_interrupted_direct_basin_does_not_crash():
    # The partial result's json() read the attractors' cell counts, which were never counted.
    p = run_child("""
        import saunter
        def stop(done, total, unit):
            if done > 0:
                raise KeyboardInterrupt()
        try:
            saunter.basin(init='a', cells=300, steps=50, threads=1, progress=stop)
        except KeyboardInterrupt as e:
            j = e.result.json()
            print("json", j["counts"]["total"], j["counts"]["unfinished"], len(j["attractors"]))
    """)
    assert p.returncode == 0, (p.returncode, p.stderr)
    words = p.stdout.split()
    assert words[0] == "json", p.stdout
    assert int(words[1]) == 300 * 300 and 0 < int(words[2]) < 300 * 300, p.stdout


def test_unfinished_cells_of_an_interrupted_basin_are_labelled_unfinished():
    with pytest.raises(KeyboardInterrupt) as info:
        saunter.basin(init="a", cells=300, steps=50, threads=1, progress=stop_at_first_report)
    r = info.value.result
    assert not r.complete
    unfinished = saunter.CELL_LABELS.index("unfinished")
    label = r.label
    json_counts = r.json()["counts"]
    finished_rows = [i for i in range(label.shape[0]) if (label[i] != unfinished).all()]
    assert finished_rows and len(finished_rows) < label.shape[0]
    # Every cell of a row not finished is unfinished, and the counts add up.
    assert ((label == unfinished).sum(axis=1) % label.shape[1] == 0).all()
    c = r.counts
    assert c["total"] == label.size
    assert c["unfinished"] == (label == unfinished).sum() > 0
    assert c["converged"] + c["walking"] + c["fell"] + c["invalid"] + c["outside"] + c["unfinished"] == c["total"]
    assert c["converged"] == (label == 0).sum() and c["walking"] == (label == 1).sum()
    assert sum(c["per_attractor"]) == c["converged"] and len(c["per_attractor"]) == len(r.attractors)
    assert json_counts["unfinished"] == c["unfinished"]
    assert "unfinished" in repr(r) and f"{label.size} cells" in repr(r)
    assert set(r.cells["label"][label.ravel() == unfinished]) == {"unfinished"}


def test_interrupted_cell_mapping_labels_every_cell_unfinished():
    with pytest.raises(KeyboardInterrupt) as info:
        saunter.basin(init="a", method="cell", cells=[400, 400], steps=50, threads=1, progress=stop_at_first_report)
    r = info.value.result
    assert not r.complete
    assert (r.label == saunter.CELL_LABELS.index("unfinished")).all()
    assert r.counts["unfinished"] == r.label.size
    r.json()


def test_a_complete_basin_has_no_unfinished_cells():
    r = saunter.basin(init="a", cells=20, steps=30)
    assert r.counts["unfinished"] == 0
    assert "unfinished" not in r.json()["counts"]  # the --json document of before


# ---- a torque law that calls its own step map ------------------------------------------------

A_START = [0.4, -1.6, 1.75]


def test_a_torque_law_calling_its_own_step_map_raises_instead_of_hanging():
    # In a child with a timeout: before the fix the call waited for itself forever.
    p = run_child("""
        import saunter
        sm = saunter.StepMap("arc-foot")
        def law(section, slope):
            sm.step(section, slope)
            return 0.0
        # On the calling thread (step, a short walk) and on worker threads (a long walk, map).
        for call in (lambda: sm.step(%r, 0.078, controller=law),
                     lambda: sm.walk(%r, 0.078, steps=3, controller=law),
                     lambda: sm.walk(%r, 0.078, steps=300, controller=law),
                     lambda: sm.map([%r], 0.078, controller=law, threads=1)):
            try:
                call()
                print("no error")
            except RuntimeError as e:
                print("RuntimeError", "StepMap.step" in str(e) and "torque law" in str(e))
        print(sm.step(%r, 0.078).walked)   # the map still works afterwards
    """ % ((A_START,) * 5), timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.split("\n")[:5] == ["RuntimeError True"] * 4 + ["True"], p.stdout


def test_a_torque_law_may_use_another_step_map():
    sm, other = saunter.StepMap("arc-foot"), saunter.StepMap("arc-foot")

    def law(section, slope):
        other.step(section, slope)
        return 0.0

    assert sm.step(A_START, 0.078, controller=law).walked


# ---- Ctrl-C stops the long calls of a step map -------------------------------------------------

def interrupted_after(call, delay=0.5):
    """Runs `call` (text, with sm a StepMap) in a child that sends itself SIGINT after `delay` s, as
    Ctrl-C in a terminal does; returns (what happened, seconds it took, the exception's text)."""
    p = run_child("""
        import os, signal, threading, time, saunter
        sm = saunter.StepMap("arc-foot")
        threading.Timer(%r, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            %s
            print("finished", time.monotonic() - t0)
        except KeyboardInterrupt as e:
            print("interrupted", time.monotonic() - t0, str(e).replace(" ", "_"))
            r = getattr(e, "result", None)
            if r is not None and hasattr(r, "steps_walked"):
                print("partial", r.steps_walked, len(r.sections))
    """ % (delay, call), timeout=600)
    assert p.returncode == 0, p.stderr
    return p.stdout.split()


def test_ctrl_c_stops_a_long_walk_and_gives_the_steps_walked():
    out = interrupted_after("sm.walk([0.4, -1.6, 1.75], 0.078, steps=3_000_000)")
    assert out[0] == "interrupted", out
    assert float(out[1]) < 5, "the walk did not stop soon after Ctrl-C"
    assert "StepMap.walk_was_stopped" in out[2]
    assert out[3] == "partial" and 0 < int(out[4]) < 3_000_000 and int(out[5]) == int(out[4]) + 1


def test_ctrl_c_stops_a_long_periodic_map():
    out = interrupted_after("sm.periodic([0.4, -1.6, 1.75], 0.078, period=10**8)")
    assert out[0] == "interrupted" and float(out[1]) < 5, out


def test_ctrl_c_stops_newton_at_a_long_period():
    out = interrupted_after("sm.newton([0.4, -1.6, 1.75], 0.078, period=10**7)")
    assert out[0] == "interrupted" and float(out[1]) < 5, out


def test_a_short_walk_and_a_python_law_in_it_work_as_before():
    sm = saunter.StepMap("arc-foot")
    w = sm.walk(A_START, 0.078, steps=20)
    calls = []

    def law(section, slope):
        calls.append(1)
        return 0.0

    wl = sm.walk(A_START, 0.078, steps=20, controller=law)
    assert len(calls) == 20 and np.allclose(w.sections, wl.sections, rtol=0, atol=1e-12)
    with pytest.raises(ZeroDivisionError):
        sm.walk(A_START, 0.078, steps=5, controller=lambda s, slope: 1 / 0)


# ---- plot: Ctrl-C while gnuplot runs, no child left behind, the message of a failed figure -----

FAKE_GNUPLOT = """#!/bin/sh
# Answers saunter's probe of the terminal; then records its pid and waits (as a slow gnuplot).
case "$*" in *"set terminal"*) exit 0 ;; esac
echo $$ > "%s"
exec sleep 120
"""


@pytest.fixture
def slow_gnuplot(tmp_path, monkeypatch):
    pidfile = tmp_path / "gnuplot.pid"
    exe = tmp_path / "slow-gnuplot"
    exe.write_text(FAKE_GNUPLOT % pidfile)
    exe.chmod(0o755)
    monkeypatch.setenv("SAUNTER_GNUPLOT", str(exe))
    saunter.simulate(init="a", steps=5, out=str(tmp_path / "steps.csv"))
    return tmp_path / "steps.csv", pidfile


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie is gone for our purpose (its parent has not reaped it yet).
    with open(f"/proc/{pid}/stat") as f:
        return f.read().split(")")[-1].split()[0] != "Z"


def wait_for(predicate, seconds):
    import time
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        if predicate():
            return True
        time.sleep(0.05)
    return predicate()


def test_ctrl_c_stops_plot_while_gnuplot_runs_and_kills_it(slow_gnuplot):
    csv, pidfile = slow_gnuplot
    p = run_child(f"""
        import os, signal, threading, time, saunter
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            saunter.plot({str(csv)!r})
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", time.monotonic() - t0)
    """, timeout=120)
    assert p.returncode == 0, p.stderr
    out = p.stdout.split()
    assert out[0] == "interrupted" and float(out[1]) < 5, p.stdout
    pid = int(pidfile.read_text())
    assert wait_for(lambda: not alive(pid), 5), "gnuplot was left running"
    assert not any(".tmp." in f.name for f in csv.parent.iterdir()), list(csv.parent.iterdir())
    assert not (csv.parent / "steps.png").exists()


def test_a_killed_python_leaves_no_gnuplot_behind(slow_gnuplot):
    csv, pidfile = slow_gnuplot
    child = subprocess.Popen([sys.executable, "-c", f"import saunter; saunter.plot({str(csv)!r})"], env=os.environ)
    try:
        assert wait_for(lambda: pidfile.exists() and pidfile.read_text().strip(), 60), "gnuplot did not start"
        pid = int(pidfile.read_text())
        assert alive(pid)
        child.kill()
        child.wait(timeout=30)
        assert wait_for(lambda: not alive(pid), 5), "gnuplot outlived the Python that started it"
    finally:
        if child.poll() is None:
            child.kill()


def test_a_failed_figure_is_an_oserror_that_says_why(tmp_path, monkeypatch):
    exe = tmp_path / "bad-gnuplot"
    exe.write_text('#!/bin/sh\ncase "$*" in *"set terminal"*) exit 0 ;; esac\necho "no ink left" >&2\nexit 1\n')
    exe.chmod(0o755)
    monkeypatch.setenv("SAUNTER_GNUPLOT", str(exe))
    saunter.simulate(init="a", steps=5, out=str(tmp_path / "steps.csv"))
    with pytest.raises(OSError) as info:
        saunter.plot(str(tmp_path / "steps.csv"))
    e = info.value
    assert "None" not in str(e) and "no ink left" in str(e), str(e)
    assert e.filename == str(tmp_path / "steps.png")


# ---- silent garbage: refused with the keyword and what is allowed -------------------------------

@pytest.mark.parametrize("bad", [np.full((3, 3), np.nan), np.eye(3) * np.inf])
def test_floquet_of_a_matrix_with_nan_or_inf_is_refused(bad):
    with pytest.raises(ValueError, match="^J: must be finite"):
        saunter.floquet(bad)


def test_complex_input_is_refused_not_cut_to_its_real_part():
    with pytest.raises(TypeError, match="^J: must be real numbers, not complex"):
        saunter.floquet(np.eye(3) * 1j)
    sm = saunter.StepMap("arc-foot")
    for state in (np.array(A_START) + 0j, [0.4 + 1e-3j, -1.6, 1.75]):
        with pytest.raises(TypeError, match="^section: must be real numbers"):
            sm.step(state, 0.078)
    with pytest.raises(TypeError, match="^starts: must be real"):
        sm.map(np.array([A_START]) * (1 + 0j), 0.078)
    assert saunter.floquet(np.eye(3) * 0.5).stable  # real input as before


def test_bytes_and_nul_in_a_path_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # where a regression would write "115,98,46,99,115,118"
    with pytest.raises(saunter.OptionError, match="^out b'sb.csv': must be a str or os.PathLike") as info:
        saunter.simulate(init="a", steps=3, out=b"sb.csv")
    assert info.value.option == "out"
    with pytest.raises(saunter.OptionError, match="out .*: must not contain a NUL character"):
        saunter.simulate(init="a", steps=3, out=str(tmp_path / "a\x00b.csv"))
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("slope", [float("nan"), float("inf"), 3.0, -1.6])
def test_step_map_refuses_the_slopes_the_jobs_refuse(slope):
    sm = saunter.StepMap("arc-foot")
    for call in (lambda: sm.step(A_START, slope), lambda: sm.walk(A_START, slope),
                 lambda: sm.map([A_START], slope), lambda: sm.newton(A_START, slope)):
        with pytest.raises(saunter.OptionError, match=r"^slope .*: must be finite with \|slope\| < pi/2"):
            call()


def test_simulate_refuses_a_convergence_tolerance_the_basin_refuses():
    for tol in (2, 1.0, 0, -1e-3):
        with pytest.raises(saunter.OptionError, match=r"^convergence_tol .*: must be in \(0, 1\)"):
            saunter.simulate(init="a", steps=3, convergence_tol=tol)
    with pytest.raises(saunter.OptionError, match="^convergence_tol"):
        saunter.StepMap("arc-foot").walk(A_START, 0.078, convergence_tol=2)
    assert saunter.simulate(init="a", steps=3, convergence_tol=1e-6).complete


def test_tables_as_takes_only_what_it_knows():
    with pytest.raises(ValueError, match="^tables_as 'polars': must be one of 'auto', 'dict', 'pandas'"):
        saunter.tables_as = "polars"
    assert saunter.tables_as == "dict"
    saunter.tables_as = "dict"


def test_a_policy_refuses_a_nan_observation():
    from conftest import SHIPPED_POLICY
    pol = saunter.Policy(SHIPPED_POLICY)
    assert np.isfinite(pol(A_START, 0.078))
    with pytest.raises(ValueError, match="^section: must be finite"):
        pol([np.nan, -1.6, 1.75], 0.078)
    with pytest.raises(ValueError, match="^slope: must be finite"):
        pol(A_START, float("nan"))


# ---- errors that name the keyword ----------------------------------------------------------------

@pytest.mark.parametrize("kw, option, reason", [
    (dict(batch=0), "batch", "must be in [1, 65536]"),
    (dict(gamma=2), "gamma", "must be in (0, 1)"),
    (dict(replay_capacity=0), "replay_capacity", "must be in [1, 2^40]"),
    (dict(eval_every=0), "eval_every", "must be >= 1"),
    (dict(hidden=[]), "hidden", "needs at least one hidden layer"),
    (dict(train_slope_min=0.1, train_slope_max=0.05), "train_slope_min", "must be <= train_slope_max"),
])
def test_train_errors_name_the_python_keyword(kw, option, reason):
    with pytest.raises(saunter.OptionError) as info:
        saunter.train(**kw)
    assert info.value.option == option and str(info.value).startswith(option + " "), str(info.value)
    assert reason in str(info.value)
