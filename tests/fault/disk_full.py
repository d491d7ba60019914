#!/usr/bin/env python3
"""Fault injection: every command on a full disk (docs/reliability.md, issue 31).

Each run of tests/golden/cases.txt (one small run of every command), and a quick study, is run with
its outputs on a small tmpfs that already holds an earlier set of the same files and has too
little room left for the new set: none, and half of what the set takes. It must

- exit 1 with exactly one line on stderr, `saunter: error: ...`, naming an output of the run, when
  the write itself fails (the disk check is told the disk is large: SAUNTER_DISK_LIMIT);
- exit 1 or refuse with exit 2 (its disk estimate) when the disk check sees the real free space;
- leave every earlier file byte for byte as it was, and no other file (no temporary, no half set).

Mounting needs root (or CAP_SYS_ADMIN); where it is refused the test is skipped (exit 77) with a
line saying why.
    disk_full.py SAUNTER_EXE SOURCE_DIR
"""
import os
import shlex
import shutil
import subprocess
import sys
import tempfile

SKIP = 77
# Free room left on the disk, as a fraction of what the run's files take.
FRACTIONS = (0.0, 0.5)
# The study, whose stages write sets of their own (the full-disk study once exited 2 naming a flag
# the user never gave), with its earlier report: on a disk with no room its first stage fails, so
# it is not first run on an ordinary disk (a minute) to learn its files.
EXTRA_CASES = [("study_quick", "study --quick --out q", ["q/report.md", "q/report.html"])]


def cases(src):
    out = []
    with open(os.path.join(src, "tests/golden/cases.txt"), encoding="utf-8") as f:
        for line in f:
            line = line.rstrip("\n")
            if not line or line.startswith("#"):
                continue
            name, args = line.split("\t", 1)
            args = args.replace("$SRC", src)
            if name.startswith("train_"):
                args += " --force"  # the earlier set holds a policy, which train replaces only when told
            out.append((name, args, None))
    return out + EXTRA_CASES


def snapshot(root):
    files = {}
    for d, _, names in os.walk(root):
        for n in names:
            p = os.path.join(d, n)
            with open(p, "rb") as f:
                files[os.path.relpath(p, root)] = f.read()
    return files


def run(exe, args, cwd, env):
    return subprocess.run([exe] + shlex.split(args), cwd=cwd, env=env, capture_output=True, text=True,
                          timeout=600, check=False)


def free_bytes(path):
    s = os.statvfs(path)
    return s.f_bavail * s.f_frsize


def fill_to(disk, room):
    """Leaves about `room` bytes free on the tmpfs `disk` (in its 4 kB blocks)."""
    with open(os.path.join(disk, "filler"), "wb") as f:
        chunk = b"\0" * 65536
        while free_bytes(disk) > room + len(chunk):
            f.write(chunk)
            f.flush()
        while free_bytes(disk) > room + 4096:
            f.write(b"\0" * 4096)
            f.flush()


def written_files(name, args, exe, base, known):
    """The files the run writes: `known`, or what it writes on an ordinary disk (run once)."""
    if known is not None:
        return {rel: b"" for rel in known}
    clean = os.path.join(base, "clean_" + name)
    if not os.path.isdir(clean):
        os.mkdir(clean)
        r = run(exe, args, clean, dict(os.environ))
        if r.returncode != 0:
            raise RuntimeError(f"{name} fails on an ordinary disk: {r.stderr.strip()}")
    return snapshot(clean)


def names_an_output(line, where, written):
    """Whether the message names a file of the run (as typed, or a file a stage of it writes)."""
    for tok in line.replace("'", " ").replace(",", " ").replace(":", " ").split():
        if tok in written or os.path.basename(tok) in {os.path.basename(w) for w in written}:
            return True
        if "." in os.path.basename(tok) and os.path.normpath(os.path.join(where, tok)).startswith(where + os.sep):
            return True
    return False


def finished_work(rel):
    """A file a stopped run may leave for a rerun to go on from: a checkpoint, the curve so far, a
    learning study's run record, a study stage's note that it began (so that the rerun starts it
    afresh)."""
    return ".partial" in rel or "/runs/" in "/" + rel or os.path.basename(rel) == "stage.started.json"


def rerun(exe, args, where, written):
    """'' if, with room again, the same command (with --resume where it asks) completes the set."""
    r = run(exe, args, where, dict(os.environ))
    if r.returncode == 2 and "--resume" in r.stderr:
        r = run(exe, args + " --resume", where, dict(os.environ))
    if r.returncode != 0:
        return f"the rerun with room exits {r.returncode}: {r.stderr.strip()[:300]}"
    left = sorted(set(snapshot(where)) - set(written))
    return f"the rerun with room leaves {left[:8]}" if left else ""


def check(name, args, exe, base, disk, fraction, real_check, known):
    """'' if the run on a full disk behaved, else what went wrong."""
    written = written_files(name, args, exe, base, known)
    if not written:
        return ""  # prints only (models --json)
    total = sum(len(b) for b in written.values())
    for entry in os.listdir(disk):
        p = os.path.join(disk, entry)
        shutil.rmtree(p) if os.path.isdir(p) else os.remove(p)
    where = os.path.join(disk, "run")
    os.mkdir(where)
    for rel in written:  # the earlier set: every file the run writes (not a study's run records), other bytes
        if finished_work(rel):
            continue
        p = os.path.join(where, rel)
        os.makedirs(os.path.dirname(p), exist_ok=True)
        with open(p, "wb") as f:
            f.write(b"earlier " + rel.encode() + b"\n")
    fill_to(disk, int(fraction * total))
    before = snapshot(where)
    env = dict(os.environ)
    if not real_check:
        env["SAUNTER_DISK_LIMIT"] = str(10**15)  # past the estimate, so the write itself fails
    r = run(exe, args, where, env)
    after = snapshot(where)
    # saunter's own lines: progress (every 10 s when stderr is not a terminal) and a learning
    # study's run notes are not about the failure.
    lines = [l for l in r.stderr.splitlines() if l.startswith("saunter:")]
    what = f"{name} with {fraction:.0%} of its {total} bytes free ({'real' if real_check else 'forced'} disk check)"
    os.remove(os.path.join(disk, "filler"))
    if r.returncode == 0:  # the new set fitted: it is whole, and nothing of the earlier one is left
        left = sorted(k for k in after if k not in written or after[k] == before.get(k))
        return f"{what}: exit 0 but the set is not the new one: {left[:8]}" if left else ""
    allowed = (1, 2) if real_check else (1,)
    if r.returncode not in allowed:
        return f"{what}: exit {r.returncode}, expected {allowed}; stderr: {r.stderr.strip()[:400]}"
    if len(lines) != 1 or not lines[0].startswith("saunter: error: ") or "internal error" in lines[0]:
        return f"{what}: stderr is not one 'saunter: error:' line: {r.stderr.strip()[:400]}"
    if r.returncode == 1 and not names_an_output(lines[0], where, written):
        return f"{what}: the message names no output of the run: {lines[0]}"
    changed = sorted(k for k in before if after.get(k) != before[k])
    if changed:
        return f"{what}: earlier files changed or removed: {changed[:8]}"
    extra = sorted(k for k in after if k not in before)
    if any(not finished_work(k) for k in extra):
        return f"{what}: files beside the earlier set that are not finished work: {extra[:8]}"
    if known is not None:
        return ""  # the study: a rerun is a whole study (a minute); its stages' own runs are rerun here
    why = rerun(exe, args, where, written)
    return f"{what}: {why}" if why else ""


def main():
    exe, src = os.path.abspath(sys.argv[1]), os.path.abspath(sys.argv[2])
    if os.geteuid() != 0:
        print("disk_full: skipped: mounting a tmpfs needs root")
        return SKIP
    base = tempfile.mkdtemp(prefix="saunter_disk_full_")
    disk = os.path.join(base, "disk")
    os.mkdir(disk)
    m = subprocess.run(["mount", "-t", "tmpfs", "-o", "size=128m", "tmpfs", disk], capture_output=True, text=True,
                       check=False)
    if m.returncode != 0:
        shutil.rmtree(base)
        print("disk_full: skipped: cannot mount a tmpfs here: " + m.stderr.strip())
        return SKIP
    failures = []
    try:
        for name, args, known in cases(src):
            for fraction in FRACTIONS if known is None else (0.0,):
                for real_check in (False, True):
                    if real_check and fraction > 0:
                        continue
                    why = check(name, args, exe, base, disk, fraction, real_check, known)
                    if why:
                        failures.append(why)
            print(f"disk_full: {name} done", flush=True)
    finally:
        subprocess.run(["umount", disk], check=False)
        shutil.rmtree(base, ignore_errors=True)
    for f in failures:
        print("FAIL " + f)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
