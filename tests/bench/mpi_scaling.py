#!/usr/bin/env python3
"""Scaling of a sweep over MPI ranks, measured as a ratio within one run so that the load of the
machine weighs on both sides alike: the same command on 1 rank with 1 thread and on N ranks with 1
thread each, alternating, `--repeat` times; prints each time, the median ratio and the load average.

usage: mpi_scaling.py --saunter build/cli/saunter [--ranks 2] [--repeat 3] -- <saunter arguments>"""
import argparse
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import tempfile
import time


def timed(cmd, cwd) -> float:
    shutil.rmtree(cwd, ignore_errors=True)
    os.makedirs(cwd)
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True)
    t = time.perf_counter() - t0
    if r.returncode != 0:
        sys.exit(f"{' '.join(cmd)}: exit {r.returncode}\n{r.stderr}")
    return t


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--saunter", required=True)
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--ranks", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("args", nargs=argparse.REMAINDER)
    a = ap.parse_args()
    exe = str(pathlib.Path(a.saunter).resolve())
    args = [x for x in a.args if x != "--"] + ["--threads", "1"]
    mpi = [a.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(a.ranks), "--bind-to", "none", exe]
    work = pathlib.Path(tempfile.mkdtemp(prefix="mpi_scaling_"))
    one, many, loads = [], [], []
    for k in range(a.repeat):
        loads.append(os.getloadavg()[0])
        one.append(timed([exe] + args, work / "one"))
        many.append(timed(mpi + args, work / "many"))
        print(f"round {k + 1}: 1 rank x 1 thread {one[-1]:.2f} s, {a.ranks} ranks x 1 thread {many[-1]:.2f} s, "
              f"ratio {one[-1] / many[-1]:.2f} (load average {loads[-1]:.1f})", flush=True)
    ratios = [x / y for x, y in zip(one, many)]
    print(f"median: 1 rank {statistics.median(one):.2f} s, {a.ranks} ranks {statistics.median(many):.2f} s, "
          f"speed-up {statistics.median(ratios):.2f} (load average {min(loads):.1f}-{max(loads):.1f}, "
          f"{os.cpu_count()} cores)")
    shutil.rmtree(work, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
