#!/usr/bin/env python3
"""Runs docs/plotting.md: every ```sh block (each line a `saunter ...` command) in a fresh folder
with data/ linked in, then every ```python block there with a Python that has pandas and
matplotlib (Agg backend). Exit 0 if all ran, 1 if one failed, 77 (skipped, for CTest) at once if no
Python here has pandas and matplotlib (Debian: python3-pandas, python3-matplotlib).

usage: check_plotting_docs.py SAUNTER_EXE [DOC] [--pictures DIR] [--keep DIR]
  --pictures DIR  copy the figures the doc shows (plotting/NAME.png) from the run into DIR: how the
                  pictures under docs/plotting/ are made
  --keep DIR      run in DIR (created, kept afterwards) instead of a temporary folder
"""
import argparse
import os
import pathlib
import re
import shlex
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SKIPPED = 77


def blocks(text, language):
    return [m.group(1) for m in re.finditer(r"^```" + language + r"\n(.*?)^```", text, re.S | re.M)]


def commands(block):
    """The commands of a sh block, continuation lines joined, comments dropped."""
    out = []
    for line in re.sub(r"\\\n\s*", " ", block).splitlines():
        words = shlex.split(line, comments=True)
        if words:
            out.append(words)
    return out


def python_with_pandas():
    """The first Python that imports pandas and matplotlib: this one, Debian's, or python3 on PATH."""
    candidates = [sys.executable, "/usr/bin/python3", shutil.which("python3")]
    for py in dict.fromkeys(c for c in candidates if c):
        probe = subprocess.run([py, "-c", "import pandas, matplotlib"], capture_output=True)
        if probe.returncode == 0:
            return py
    return None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("saunter")
    ap.add_argument("doc", nargs="?", default=str(ROOT / "docs" / "plotting.md"))
    ap.add_argument("--pictures")
    ap.add_argument("--keep")
    a = ap.parse_args()
    a.saunter = str(pathlib.Path(a.saunter).resolve())  # the commands run in another folder
    text = pathlib.Path(a.doc).read_text()
    have_gnuplot = shutil.which("gnuplot") is not None
    if a.pictures and not have_gnuplot:
        print("--pictures needs gnuplot", file=sys.stderr)
        return 1
    py = python_with_pandas()
    snippets = blocks(text, "python")
    if py is None and not a.pictures:
        print(f"skipped: no Python here has pandas and matplotlib ({len(snippets)} snippets not run)")
        return SKIPPED

    if a.keep:
        pathlib.Path(a.keep).mkdir(parents=True, exist_ok=False)
    with tempfile.TemporaryDirectory(prefix="saunter_plotting_docs_") as tmp:
        work = pathlib.Path(a.keep or tmp)
        (work / "data").symlink_to(ROOT / "data")
        for block in blocks(text, "sh"):
            for words in commands(block):
                if words[0] != "saunter":
                    print(f"not a saunter command in a sh block: {' '.join(words)}", file=sys.stderr)
                    return 1
                if words[1] == "plot" and not have_gnuplot:
                    print(f"skipped (no gnuplot): {' '.join(words)}")
                    continue
                run = subprocess.run([a.saunter] + words[1:], cwd=work, capture_output=True, text=True)
                if run.returncode != 0:
                    print(f"failed ({run.returncode}): {' '.join(words)}\n{run.stderr}", file=sys.stderr)
                    return 1
                print(f"ran: {' '.join(words)}")

        if a.pictures:
            dest = pathlib.Path(a.pictures)
            dest.mkdir(parents=True, exist_ok=True)
            for name in sorted(set(re.findall(r"\]\(plotting/([\w.-]+\.png)\)", text))):
                if not (work / name).is_file():
                    print(f"the doc shows plotting/{name}, which no command made", file=sys.stderr)
                    return 1
                shutil.copyfile(work / name, dest / name)
                print(f"copied {name}")

        if py is None:
            print(f"pictures made; no Python here has pandas and matplotlib ({len(snippets)} snippets not run)")
            return SKIPPED
        env = dict(os.environ, MPLBACKEND="Agg")
        for i, snippet in enumerate(snippets, 1):
            before = set(work.iterdir())
            script = work / f"snippet_{i}.py"
            script.write_text(snippet)
            run = subprocess.run([py, script.name], cwd=work, capture_output=True, text=True, env=env, timeout=300)
            if run.returncode != 0:
                print(f"snippet {i} failed:\n{snippet}\n{run.stderr}", file=sys.stderr)
                return 1
            made = sorted(p.name for p in set(work.iterdir()) - before - {script})
            if not made:
                print(f"snippet {i} wrote no figure:\n{snippet}", file=sys.stderr)
                return 1
            print(f"snippet {i}: wrote {', '.join(made)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
