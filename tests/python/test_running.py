"""How jobs run from Python: the GIL is released (other Python threads run meanwhile), progress comes
through the callback on the calling thread, Ctrl-C stops a job through RunContext::stop and raises
KeyboardInterrupt with what was kept, and an exception in the callback stops the job too."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import saunter


def test_progress_callback_on_the_calling_thread():
    calls = []
    caller = threading.get_ident()

    def progress(done, total, unit):
        calls.append((done, total, unit, threading.get_ident()))

    saunter.basin(init="a", cells=30, steps=30, threads=2, progress=progress)
    assert calls, "no progress reported"
    assert all(c[3] == caller for c in calls)
    assert calls[-1][:3] == (900, 900, "cells")
    dones = [c[0] for c in calls]
    assert dones == sorted(dones)


def test_the_gil_is_released_while_a_job_runs():
    ticks = []
    stop = threading.Event()

    def ticker():
        while not stop.is_set():
            ticks.append(time.monotonic())
            time.sleep(0.01)

    t = threading.Thread(target=ticker)
    t.start()
    start = time.monotonic()
    saunter.basin(init="a", cells=60, steps=50, threads=1)
    elapsed = time.monotonic() - start
    stop.set()
    t.join()
    during = [x for x in ticks if start < x < start + elapsed]
    assert elapsed < 0.3 or len(during) >= 5, (elapsed, len(during))


def test_an_exception_in_the_progress_callback_stops_the_job():
    class Enough(Exception):
        pass

    def progress(done, total, unit):
        if done > 0:
            raise Enough()

    with pytest.raises(Enough):
        saunter.basin(init="a", cells=120, steps=50, threads=1, progress=progress)


def test_ctrl_c_stops_a_job_and_keeps_its_checkpoint(tmp_path):
    # A child process sends itself SIGINT while a long basin runs, as Ctrl-C in a terminal does.
    code = textwrap.dedent(f"""
        import os, signal, threading, time, saunter
        out = {str(tmp_path / 'b.csv')!r}
        threading.Timer(1.0, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        t0 = time.monotonic()
        try:
            saunter.basin(init="a", cells=400, steps=50, threads=1, out=out)
            print("finished")
        except KeyboardInterrupt as e:
            r = e.result
            print("interrupted", round(time.monotonic() - t0, 1), r.complete, os.path.exists(out + ".partial"))
            print("note", e)
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, timeout=600)
    assert p.returncode == 0, p.stderr
    first = p.stdout.splitlines()[0].split()
    assert first[0] == "interrupted", p.stdout
    assert float(first[1]) < 30, "the job did not stop soon after Ctrl-C"
    assert first[2] == "False" and first[3] == "True", p.stdout
    assert "resume=True" in p.stdout


def test_resume_after_an_interruption(tmp_path):
    out = tmp_path / "b.csv"

    class Stop(Exception):
        pass

    def stop_early(done, total, unit):
        if done > 0:
            raise Stop()

    # Big enough to be running at the first progress report (a tenth of a second in).
    opts = dict(init="a", cells=150, steps=30, threads=1)
    with pytest.raises(Stop):
        saunter.basin(**opts, out=out, progress=stop_early)
    assert os.path.exists(str(out) + ".partial")
    resumed = saunter.basin(**opts, out=out, resume=True)
    fresh = saunter.basin(**opts)
    assert resumed.complete
    assert (resumed.attractor == fresh.attractor).all() and (resumed.label == fresh.label).all()


def test_fixed_point_search_stops_on_ctrl_c():
    code = textwrap.dedent("""
        import os, signal, threading, saunter
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        try:
            saunter.fixed_point(slope=0.078, starts=100000)
        except KeyboardInterrupt as e:
            print("interrupted", e.result.starts_done < 100000)
    """)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, timeout=600)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "interrupted True", p.stdout
