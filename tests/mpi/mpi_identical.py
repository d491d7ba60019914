#!/usr/bin/env python3
"""The MPI promise, end to end: a sweep run by `mpirun -np N saunter ...` writes the files the
single-process run writes, byte for byte, for every N; and a run killed part way resumes with
--resume, on another N, to the same files. meta.json files record timing, threads and ranks and are
left out; so are the wall-clock columns of a learning study (see NORMALISE).

usage: mpi_identical.py CASE --saunter PATH --mpirun PATH --work DIR
CASE: bifurcation | bifurcation-lanes | basin | basin-rough | basin-cell | basin-gcm | basin-sweep | basin-sweep-cell | compare | evaluate | metastability | learning-study | train | resume |
      compare-resume | basin-sweep-resume | train-resume | lost-rank"""
import argparse
import json
import os
import pathlib
import shutil
import signal
import subprocess
import sys
import time

CASES = {
    "bifurcation": ["bifurcation", "--model", "simplest", "--slope-min", "0.009", "--slope-max", "0.0195",
                    "--slopes", "40", "--transient", "100", "--transient-max", "400", "--record", "16",
                    "--lyapunov-steps", "1100", "--out", "orbit.csv", "--summary", "summary.csv"],
    # The arc-foot walker from fixed starts: its slopes on SIMD lanes, in blocks of slopes.
    "bifurcation-lanes": ["bifurcation", "--slope-min", "0.092", "--slope-max", "0.17", "--slopes", "60", "--init", "a",
                          "--transient", "60", "--transient-max", "300", "--record", "16", "--out", "orbit.csv",
                          "--summary", "summary.csv"],
    "bifurcation-continue": ["bifurcation", "--model", "simplest", "--slope-min", "0.009", "--slope-max", "0.0195",
                             "--slopes", "40", "--mode", "continue", "--chunks", "5", "--transient", "100",
                             "--transient-max", "400", "--record", "16", "--lyapunov-steps", "1100",
                             "--out", "orbit.csv", "--summary", "summary.csv"],
    "basin": ["basin", "--init", "a", "--cells", "24", "--out", "basin.csv"],
    # Rough terrain: cell c on terrain stream c, whichever rank walks its row.
    "basin-rough": ["basin", "--init", "a", "--cells", "24", "--steps", "60", "--terrain", "normal:sd=0.01",
                    "--terrain-seed", "3", "--out", "basin.csv"],
    "compare": ["compare", "--controller", "passive", "--controller", "energy:k=0.5", "--slopes", "5",
                "--basin-cells", "6", "--basin-steps", "20", "--walk-steps", "30", "--effort-starts", "2",
                "--out", "compare.csv"],
    # One cell map: its rows of images over the ranks, the analysis on rank 0.
    "basin-cell": ["basin", "--method", "cell", "--init", "a", "--cells", "41", "--depth", "29", "--out", "basin.csv"],  # 1,189 rows: blocks of 2, the last of 1
    "basin-gcm": ["basin", "--method", "gcm", "--init", "a", "--cells", "10", "--depth", "3", "--samples", "3",
                  "--out", "basin.csv"],
    "basin-sweep": ["basin-sweep", "--slope-min", "0.07", "--slope-max", "0.1", "--slopes", "5", "--cells", "30",
                    "--out", "sweep.csv"],
    "basin-sweep-cell": ["basin-sweep", "--method", "cell", "--slope-min", "0.07", "--slope-max", "0.1", "--slopes", "4",
                         "--cells", "10", "--depth", "3", "--out", "sweep.csv"],
    "evaluate": ["evaluate", "--controller", "passive", "--slopes", "6", "--per-slope", "4", "--out", "eval.csv"],
    # Rough terrain: the Monte Carlo walks' blocks over the ranks, the chain on rank 0.
    "metastability": ["metastability", "--sd", "0.04,0.05", "--walks", "300", "--max-steps", "2000", "--cells", "6",
                      "--levels", "2", "--nodes", "8", "--out", "mfpt.csv"],
    "learning-study": ["learning-study", "--presets", "ddpg", "apex-2", "--seeds", "2", "--budget", "200-updates",
                       "--lockstep", "--warmup", "100", "--batch", "32", "--hidden", "16", "16", "--eval-every", "100",
                       "--eval-slopes", "3", "--eval-per-slope", "2", "--episode-steps", "30", "--threshold", "1.0",
                       "--out", "st"],
    # Ape-X across ranks: the learner on rank 0, 4 units on the others; the single-process lock-step run.
    "train": ["train", "--algo", "apex", "--actors", "apex-4", "--lockstep", "--budget", "300-updates", "--warmup", "100",
              "--batch", "32", "--hidden", "16", "16", "--eval-every", "100", "--eval-slopes", "3", "--eval-per-slope", "2",
              "--episode-steps", "30", "--seed", "5"],
}
# Commands whose outputs name their command line (a policy's training record): every run of the
# case gets the same flags, --threads included.
SAME_FLAGS = {"learning-study", "train"}
# Columns and keys that are wall-clock measurements, not results.
WALL_COLUMNS = {"wall_time", "time_to_threshold"}


def normalise(path: pathlib.Path) -> bytes:
    data = path.read_bytes()
    if path.suffix == ".csv" and (path.parent.name in ("st",) or path.name == "curve.csv"):
        lines = data.decode().splitlines()
        head = lines[0].split(",")
        keep = [i for i, h in enumerate(head) if h not in WALL_COLUMNS]
        return "\n".join(",".join(r.split(",")[i] for i in keep) for r in lines).encode()
    if path.suffix == ".json" and ("runs" in path.parts or path.name == "policy.json"):
        def drop(x):
            if isinstance(x, dict):
                # the checksum of a run record covers its wall times
                return {k: drop(v) for k, v in x.items()
                        if "wall" not in k and "time" not in k and "second" not in k and k != "checksum"}
            if isinstance(x, list):
                return [drop(v) for v in x]
            return x
        j = json.loads(data)
        if "curve" in j:
            j["curve"] = [row[1:] for row in j["curve"]]  # the first entry of a curve row is its wall time
        return json.dumps(drop(j), sort_keys=True).encode()
    return data


def outputs(d: pathlib.Path) -> dict:
    return {p.relative_to(d).as_posix(): p for p in sorted(d.rglob("*"))
            if p.is_file() and not p.name.endswith(".meta.json") and ".partial" not in p.name
            and not p.name.endswith(".ckpt") and not p.name.endswith(".lock")}


def same(ref: pathlib.Path, got: pathlib.Path, what: str) -> bool:
    a, b = outputs(ref), outputs(got)
    if a.keys() != b.keys():
        print(f"FAIL {what}: files {sorted(a)} != {sorted(b)}")
        return False
    ok = True
    for k in a:
        if normalise(a[k]) != normalise(b[k]):
            print(f"FAIL {what}: {k} differs from the single-process run")
            ok = False
    if ok:
        print(f"ok   {what}: {len(a)} files identical to the single-process run")
    return ok


def run(cmd, cwd, **kw):
    r = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, **kw)
    return r


def mpi(args, n):
    return [args.mpirun, "--allow-run-as-root", "--oversubscribe", "-np", str(n),
            "--mca", "btl", "self,vader,tcp", args.saunter]


def fresh(d: pathlib.Path) -> pathlib.Path:
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    return d


def sweep_case(args, name) -> bool:
    cmd = CASES[name]
    work = pathlib.Path(args.work) / name
    ref = fresh(work / "single")
    r = run([args.saunter] + cmd + ["--threads", "1"] if name not in SAME_FLAGS else [args.saunter] + cmd, ref)
    if r.returncode != 0:
        print(f"FAIL single-process run: exit {r.returncode}\n{r.stderr}")
        return False
    ok = True
    for n in (1, 2, 3):
        d = fresh(work / f"np{n}")
        threads = [] if name in SAME_FLAGS else ["--threads", "1" if n > 1 else "2"]
        r = run(mpi(args, n) + cmd + threads, d)
        if r.returncode != 0:
            print(f"FAIL mpirun -np {n}: exit {r.returncode}\n{r.stdout}\n{r.stderr}")
            ok = False
            continue
        ok = same(ref, d, f"mpirun -np {n} {name}") and ok
    return ok


def wait_for_rows(path: pathlib.Path, rows: int, proc, timeout=120.0) -> bool:
    t0 = time.time()
    while time.time() - t0 < timeout:
        if path.exists() and len(path.read_text().splitlines()) > rows:
            return True
        if proc.poll() is not None:
            return False
        time.sleep(0.05)
    return False


def ranks_in(d: pathlib.Path) -> list:
    """The pids of the processes working in d (the ranks of a job started there)."""
    pids = []
    for pid in os.listdir("/proc"):
        if pid.isdigit():
            try:
                if os.readlink(f"/proc/{pid}/cwd") == str(d):
                    pids.append(int(pid))
            except OSError:
                pass
    return pids


def kill_job(p, d: pathlib.Path):
    # mpirun and every rank, as a node failure or scancel would: SIGKILL, nothing can clean up.
    os.killpg(p.pid, signal.SIGKILL)
    for pid in ranks_in(d):
        try:
            os.kill(pid, signal.SIGKILL)
        except OSError:
            pass
    p.wait()
    t0 = time.time()
    while ranks_in(d) and time.time() - t0 < 30:
        time.sleep(0.05)


def resume_case(args) -> bool:
    # A bifurcation run on 2 ranks killed part way (the whole job, as a node failure or scancel
    # would), resumed on 3 ranks, then on 1: the files of the uninterrupted single-process run.
    cmd = CASES["bifurcation"][:]
    cmd[cmd.index("--slopes") + 1] = "400"
    work = pathlib.Path(args.work) / "resume"
    ref = fresh(work / "single")
    if run([args.saunter] + cmd, ref).returncode != 0:
        print("FAIL single-process run")
        return False
    ok = True
    for first, then in ((2, 3), (3, 1)):
        d = fresh(work / f"np{first}-np{then}")
        p = subprocess.Popen(mpi(args, first) + cmd + ["--threads", "1"], cwd=d, stdout=subprocess.PIPE,
                             stderr=subprocess.PIPE, start_new_session=True)
        if not wait_for_rows(d / "orbit.csv.partial.summary", 5, p):
            p.wait()
            print(f"FAIL the run on {first} ranks ended before it could be interrupted")
            ok = False
            continue
        kill_job(p, d)
        partial = len((d / "orbit.csv.partial.summary").read_text().splitlines()) - 1
        if (d / "orbit.csv").exists():
            print("FAIL the killed run wrote its output")
            ok = False
        r = run(mpi(args, then) + cmd + ["--threads", "1", "--resume"], d)
        if r.returncode != 0:
            print(f"FAIL resume on {then} ranks: exit {r.returncode}\n{r.stderr}")
            ok = False
            continue
        print(f"     killed on {first} ranks with {partial} slopes kept, resumed on {then}")
        ok = same(ref, d, f"resume np{first} -> np{then}") and ok
    return ok


def lost_rank_case(args) -> bool:
    # One rank killed: the job ends with one line naming a lost rank (rank 0's message, or
    # mpirun's), and resumes from rank 0's checkpoint.
    cmd = CASES["bifurcation"][:]
    cmd[cmd.index("--slopes") + 1] = "400"
    work = pathlib.Path(args.work) / "lost-rank"
    ref = fresh(work / "single")
    if run([args.saunter] + cmd, ref).returncode != 0:
        print("FAIL single-process run")
        return False
    d = fresh(work / "np3")
    p = subprocess.Popen(mpi(args, 3) + cmd + ["--threads", "1"], cwd=d, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, start_new_session=True)
    if not wait_for_rows(d / "orbit.csv.partial.summary", 5, p):
        print("FAIL the run ended before a rank could be killed")
        return False
    victim = None
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            env = pathlib.Path(f"/proc/{pid}/environ").read_bytes().split(b"\0")
            cwd = os.readlink(f"/proc/{pid}/cwd")
        except OSError:
            continue
        if cwd == str(d) and b"OMPI_COMM_WORLD_RANK=2" in env:
            victim = int(pid)
    if victim is None:
        print("FAIL rank 2 not found")
        return False
    os.kill(victim, signal.SIGKILL)
    try:
        out, err = p.communicate(timeout=120)
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        print("FAIL the job did not end after rank 2 was killed")
        return False
    ok = True
    if p.returncode == 0:
        print("FAIL the job with a lost rank exited 0")
        ok = False
    if "rank 2" not in err:
        print(f"FAIL no line names rank 2:\n{err}")
        ok = False
    else:
        line = next(l for l in err.splitlines() if "rank 2" in l)
        print(f"     lost rank reported: {line.strip()}")
    r = run(mpi(args, 2) + cmd + ["--threads", "1", "--resume"], d)
    if r.returncode != 0:
        print(f"FAIL resume after the lost rank: exit {r.returncode}\n{r.stderr}")
        return False
    return same(ref, d, "resume after a lost rank") and ok


def slope_resume_case(args, name, slopes, out) -> bool:
    # A sweep over slopes on 3 ranks killed once its checkpoint holds a slope, resumed on 2 ranks:
    # the other ranks never read the checkpoint, so a slope must travel as itself, not as its place
    # among the slopes left (which only rank 0 knows).
    cmd = CASES[name][:]
    cmd[cmd.index("--slopes") + 1] = str(slopes)
    work = pathlib.Path(args.work) / f"{name}-resume"
    ref = fresh(work / "single")
    if run([args.saunter] + cmd + ["--threads", "1"], ref).returncode != 0:
        print("FAIL single-process run")
        return False
    d = fresh(work / "np3-np2")
    p = subprocess.Popen(mpi(args, 3) + cmd + ["--threads", "1"], cwd=d, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, start_new_session=True)
    partial = d / (out + ".partial")
    t0 = time.time()
    def kept():  # a finished slope: the binary checkpoint exists once one is; a CSV one has rows
        if not partial.exists():
            return False
        return name == "compare" or len(partial.read_bytes().splitlines()) > 2
    while not kept() and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.01)
    if p.poll() is not None:
        print("FAIL the run on 3 ranks ended before it could be interrupted")
        return False
    kill_job(p, d)
    if (d / out).exists():
        print("FAIL the killed run wrote its output")
        return False
    r = run(mpi(args, 2) + cmd + ["--threads", "1", "--resume"], d)
    if r.returncode != 0:
        print(f"FAIL resume on 2 ranks: exit {r.returncode}\n{r.stderr}")
        return False
    meta = json.loads((d / (out[:-4] + ".meta.json")).read_text())
    resumed = meta.get("resumed_slopes", 0)
    print(f"     killed on 3 ranks with {resumed} slopes kept, resumed on 2")
    if resumed < 1:
        print("FAIL nothing was resumed")
        return False
    return same(ref, d, f"{name} resume np3 -> np2")

def train_resume_case(args) -> bool:
    # Ape-X on 3 ranks killed (the whole job) after a periodic checkpoint, resumed on 2: the
    # policy and curve of the uninterrupted single-process run. What the kill costs is the work
    # since that checkpoint.
    cmd = CASES["train"][:]
    cmd[cmd.index("--budget") + 1] = "4000-updates"
    cmd[cmd.index("--eval-every") + 1] = "1000"
    cmd += ["--checkpoint-every", "200"]
    work = pathlib.Path(args.work) / "train-resume"
    ref = fresh(work / "single")
    r = run([args.saunter] + cmd, ref)
    if r.returncode != 0:
        print(f"FAIL single-process run: exit {r.returncode}\n{r.stderr}")
        return False
    d = fresh(work / "np3-np2")
    p = subprocess.Popen(mpi(args, 3) + cmd, cwd=d, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         start_new_session=True)
    ckpt = d / "policy.json.ckpt"
    t0 = time.time()
    while not ckpt.exists() and p.poll() is None and time.time() - t0 < 120:
        time.sleep(0.01)
    if p.poll() is not None:
        print("FAIL the run on 3 ranks ended before it could be interrupted")
        return False
    kill_job(p, d)
    if (d / "policy.json").exists():
        print("FAIL the killed run wrote its policy")
        return False
    r = run(mpi(args, 2) + cmd + ["--resume"], d)
    if r.returncode != 0:
        print(f"FAIL resume on 2 ranks: exit {r.returncode}\n{r.stderr}")
        return False
    kept = json.loads((d / "curve.meta.json").read_text())
    if "resumed_by" not in kept:
        print("FAIL the curve does not say it was resumed")
        return False
    print("     killed on 3 ranks after a checkpoint, resumed on 2")
    return same(ref, d, "train resume np3 -> np2")


def main() -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("case")
    ap.add_argument("--saunter", required=True)
    ap.add_argument("--mpirun", required=True)
    ap.add_argument("--work", required=True)
    args = ap.parse_args()
    args.saunter = str(pathlib.Path(args.saunter).resolve())
    if args.case == "resume":
        ok = resume_case(args)
    elif args.case == "compare-resume":
        ok = slope_resume_case(args, "compare", 12, "compare.csv")
    elif args.case == "basin-sweep-resume":
        ok = slope_resume_case(args, "basin-sweep", 30, "sweep.csv")
    elif args.case == "train-resume":
        ok = train_resume_case(args)
    elif args.case == "lost-rank":
        ok = lost_rank_case(args)
    else:
        ok = sweep_case(args, args.case)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
