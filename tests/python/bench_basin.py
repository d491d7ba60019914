#!/usr/bin/env python3
"""Benchmark of the Python module against the CLI (docs/performance.md, "Python bindings").

1. The same direct basin map (default: 200 x 200 cells through Table 3 state a at slope 0.078, 50
   steps per cell) from `saunter basin` and from saunter.basin(): wall time of each, alternating,
   best of --repeat. The CLI is timed as a process (start-up and its files included, --no-png); the
   Python call as the call (no files: out is not given).
2. A per-step torque law as a Python function against the same law as a spec: steps per second of
   a walk with controller="torque:0.05" and with lambda s, slope: 0.05 (equal walks).

    PYTHONPATH=build/python python3 tests/python/bench_basin.py --exe build/cli/saunter [--cells 200]
"""
import argparse
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import saunter


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=os.environ.get("SAUNTER_EXE", "build/cli/saunter"))
    ap.add_argument("--cells", type=int, default=200)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--walk-steps", type=int, default=20000)
    a = ap.parse_args()

    cli_times, py_times = [], []
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [a.exe, "basin", "--init", "a", "--cells", str(a.cells), "--steps", str(a.steps), "--threads",
               str(a.threads), "--no-png", "--out", os.path.join(tmp, "b.csv")]
        for _ in range(a.repeat):
            t0 = time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            cli_times.append(time.perf_counter() - t0)
            os.remove(os.path.join(tmp, "b.csv"))
            t0 = time.perf_counter()
            r = saunter.basin(init="a", cells=a.cells, steps=a.steps, threads=a.threads)
            py_times.append(time.perf_counter() - t0)
    print(f"basin {a.cells}x{a.cells}, {a.steps} steps, threads {a.threads}: "
          f"CLI {min(cli_times):.2f} s (runs {', '.join(f'{t:.2f}' for t in cli_times)}), "
          f"Python {min(py_times):.2f} s (runs {', '.join(f'{t:.2f}' for t in py_times)}), "
          f"Python/CLI {min(py_times) / min(cli_times):.3f}; map itself {r.elapsed_seconds:.2f} s; "
          f"{r.counts['converged']} of {r.counts['total']} cells converge")

    sm = saunter.StepMap()
    gait = np.array([0.39946283421933887, -1.6331256938020737, 1.7518529674884624])
    rates = {}
    for name, ctl in (("spec torque:0.05", "torque:0.05"), ("Python function", lambda s, slope: 0.05)):
        t0 = time.perf_counter()
        w = sm.walk(gait, 0.078, steps=a.walk_steps, controller=ctl)
        dt = time.perf_counter() - t0
        rates[name] = w.steps_walked / dt
        print(f"walk, {name}: {w.steps_walked} steps in {dt:.2f} s = {rates[name]:,.0f} steps/s")
    print(f"Python function / spec: {rates['Python function'] / rates['spec torque:0.05']:.2f} of the speed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
