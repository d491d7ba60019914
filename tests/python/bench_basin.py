#!/usr/bin/env python3
"""Benchmark of the Python module against the CLI (docs/performance.md, "Python bindings").

1. The same direct basin map (default: 200 x 200 cells through Table 3 state a at slope 0.078, 50
   steps per cell) from `saunter basin` and from saunter.basin(): wall time of each, alternating,
   best of --repeat. The CLI is timed as a process (start-up and its files included, --no-png); the
   Python call as the call (no files: out is not given).
2. A per-step torque law as a Python function against the same law as a spec: steps per second of
   a walk with controller="torque:0.05" and with lambda s, slope: 0.05 (equal walks), and of
   StepMap.map over a grid of starts on --threads threads.

    PYTHONPATH=build/python python3 tests/python/bench_basin.py --exe build/cli/saunter [--cells 200]
"""
import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

import saunter


def children_cpu():
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--exe", default=os.environ.get("SAUNTER_EXE", "build/cli/saunter"))
    ap.add_argument("--cells", type=int, default=200)
    ap.add_argument("--steps", type=int, default=50)
    ap.add_argument("--threads", type=int, default=0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--walk-steps", type=int, default=20000)
    a = ap.parse_args()

    times = {"CLI": [], "Python": [], "Python, out=": []}
    cpu = {k: [] for k in times}  # CPU seconds (user + system, all threads): less sensitive to other load
    opts = dict(init="a", cells=a.cells, steps=a.steps, threads=a.threads)
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "b.csv")
        cmd = [a.exe, "basin", "--init", "a", "--cells", str(a.cells), "--steps", str(a.steps), "--threads",
               str(a.threads), "--no-png", "--out", out]
        for _ in range(a.repeat):  # alternating, so that a change of the machine's load hits all three
            c0, t0 = children_cpu(), time.perf_counter()
            subprocess.run(cmd, check=True, capture_output=True)
            times["CLI"].append(time.perf_counter() - t0)
            cpu["CLI"].append(children_cpu() - c0)
            c0, t0 = time.process_time(), time.perf_counter()
            r = saunter.basin(**opts)
            times["Python"].append(time.perf_counter() - t0)
            cpu["Python"].append(time.process_time() - c0)
            c0, t0 = time.process_time(), time.perf_counter()
            saunter.basin(**opts, no_png=True, out=out)
            times["Python, out="].append(time.perf_counter() - t0)
            cpu["Python, out="].append(time.process_time() - c0)
    cli = min(times["CLI"])
    print(f"basin {a.cells}x{a.cells}, {a.steps} steps, threads {a.threads}, best of {a.repeat}:")
    cli_cpu = min(cpu["CLI"])
    for name, ts in times.items():
        print(f"  {name:13s} wall {min(ts):6.2f} s ({min(ts) / cli:.3f} of the CLI; runs "
              f"{', '.join(f'{t:.2f}' for t in ts)}), CPU {min(cpu[name]):6.2f} s ({min(cpu[name]) / cli_cpu:.3f})")
    print(f"  the map itself (BasinResult.elapsed_seconds) {r.elapsed_seconds:.2f} s; "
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

    # One step from each of N starts on all threads: the law's calls take the GIL in turn.
    g = np.linspace(0.8, 1.2, int(np.sqrt(a.walk_steps)))
    starts = np.array([gait * [x, y, 1.0] for x in g for y in g])
    for name, ctl in (("spec torque:0.05", "torque:0.05"), ("Python function", lambda s, slope: 0.05)):
        t0 = time.perf_counter()
        b = sm.map(starts, 0.078, controller=ctl, threads=a.threads)
        dt = time.perf_counter() - t0
        rates["map " + name] = len(starts) / dt
        print(f"map, {name}, threads {a.threads}: {len(starts)} starts ({int(b.walked.sum())} walked) in {dt:.2f} s = "
              f"{len(starts) / dt:,.0f} steps/s")
    print(f"Python function / spec: {rates['map Python function'] / rates['map spec torque:0.05']:.2f} of the speed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
