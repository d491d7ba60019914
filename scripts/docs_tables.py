#!/usr/bin/env python3
"""The numbers of docs/ that a command makes: each generated block of a doc is the output of a
saunter run rendered here, between the markers

    <!-- generated: NAME (scripts/docs_tables.py; do not edit, run it with --update) -->
    ...
    <!-- end generated: NAME -->

--check (the CTest docs_tables) runs each block's command and fails with a diff if the doc says
something else; --update writes what the run gave into the doc. So a number in such a block is
never older than the code that makes it.

usage: docs_tables.py SAUNTER_EXE [--check | --update] [NAME ...]
"""
import argparse
import csv
import difflib
import os
import pathlib
import re
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent

# name -> (doc, the command's arguments, renderer of its output folder)
COMPARE_ARGS = ["compare", "--controller", "passive", "--controller", "energy-best:umax=0.5",
                "--controller", "energy:k=2,ref=0.078",
                "--controller", "policy:data/policies/arc-foot-ddpg-per.json",
                "--slope-min", "0.04", "--slope-max", "0.16", "--slopes", "4", "--out", "compare.csv"]
LABELS = {"passive": "passive", "energy-best:umax=0.5": "energy-best (umax 0.5)",
          "energy:k=2,ref=0.078": "energy, k 2, ref 0.078",
          "policy:data/policies/arc-foot-ddpg-per.json": "shipped policy"}


def read_rows(path):
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def walk_text(row, which):
    outcome, steps = row["outcome_" + which], row["steps_" + which]
    return f"{which} in {steps}" if outcome == "converged" else f"{which}: {outcome.replace('_', ' ')}"


def cell(row):
    if row["assessment"] == "no gait":
        return "no gait"
    parts = [row["assessment"], f"radius {float(row['spectral_radius']):.3g}"]
    if row["basin_fraction"]:
        parts.append(f"basin {float(row['basin_fraction']):.2f}")
    parts += [walk_text(row, "a"), walk_text(row, "b")]
    return ", ".join(parts)


def span(values, fmt):
    if not values:
        return "none"
    lo, hi = fmt(min(values)), fmt(max(values))
    return lo if lo == hi else f"{lo}-{hi}"


def render_compare(folder):
    rows = read_rows(folder / "compare.csv")
    controllers = list(dict.fromkeys(r["controller"] for r in rows))
    slopes = list(dict.fromkeys(r["slope"] for r in rows))
    by = {(r["controller"], r["slope"]): r for r in rows}
    out = ["```sh", "saunter " + " ".join(COMPARE_ARGS), "```", "",
           "| slope | " + " | ".join(LABELS.get(c, c) for c in controllers) + " |",
           "|---" * (len(controllers) + 1) + "|"]
    for s in slopes:
        out.append(f"| {float(s):g} | " + " | ".join(cell(by[(c, s)]) for c in controllers) + " |")
    out.append("")
    out.append("Over the grid, per controller (stable rows; effort over every walk of the row):")
    out.append("")
    out.append("| controller | stable walking on the grid | spectral radius | basin share | walk_u_rms [N m] |")
    out.append("|---|---|---|---|---|")
    for c in controllers:
        stable = [by[(c, s)] for s in slopes if by[(c, s)]["assessment"] == "stable"]
        slope_span = span([float(r["slope"]) for r in stable], lambda v: f"{v:g}")
        rho = span([float(r["spectral_radius"]) for r in stable], lambda v: f"{v:.3g}")
        basin = span([float(r["basin_fraction"]) for r in stable if r["basin_fraction"]], lambda v: f"{v:.2f}")
        u = span([float(by[(c, s)]["walk_u_rms"]) for s in slopes if by[(c, s)]["walk_u_rms"]], lambda v: f"{v:.2g}")
        out.append(f"| {LABELS.get(c, c)} | {slope_span} | {rho} | {basin} | {u} |")
    return "\n".join(out) + "\n"


BLOCKS = {"compare": ("docs/compare.md", COMPARE_ARGS, render_compare)}
BEGIN = "<!-- generated: {} (scripts/docs_tables.py; do not edit, run it with --update) -->\n"
END = "<!-- end generated: {} -->\n"


def run_block(exe, name):
    _doc, args, render = BLOCKS[name]
    with tempfile.TemporaryDirectory(prefix="saunter-docs-") as tmp:
        folder = pathlib.Path(tmp)
        os.symlink(ROOT / "data", folder / "data")
        p = subprocess.run([os.path.abspath(exe), *args], cwd=folder, capture_output=True, text=True)
        if p.returncode != 0:
            sys.exit(f"docs_tables: saunter {' '.join(args)} exited {p.returncode}:\n{p.stderr}")
        return render(folder)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("exe")
    ap.add_argument("--update", action="store_true", help="write the runs' blocks into the docs")
    ap.add_argument("--check", action="store_true", help="fail if a doc's block differs from its run (default)")
    ap.add_argument("names", nargs="*", default=sorted(BLOCKS))
    a = ap.parse_args()
    failed = False
    for name in a.names:
        doc = ROOT / BLOCKS[name][0]
        text = doc.read_text()
        begin, end = BEGIN.format(name), END.format(name)
        m = re.search(re.escape(begin) + r"(.*?)" + re.escape(end), text, re.S)
        if not m:
            sys.exit(f"docs_tables: {doc} has no block '{name}' (markers {begin.strip()} ... {end.strip()})")
        made = run_block(a.exe, name)
        if made == m.group(1):
            print(f"docs_tables: {doc.relative_to(ROOT)} block '{name}' is what the run gives")
            continue
        if a.update:
            tmp = doc.with_suffix(doc.suffix + ".tmp")
            tmp.write_text(text[:m.start(1)] + made + text[m.end(1):])
            os.replace(tmp, doc)
            print(f"docs_tables: {doc.relative_to(ROOT)} block '{name}' updated")
        else:
            failed = True
            sys.stdout.writelines(difflib.unified_diff(m.group(1).splitlines(True), made.splitlines(True),
                                                       f"{doc.name} (the doc)", f"{doc.name} (the run)"))
            print(f"docs_tables: {doc.relative_to(ROOT)} block '{name}' differs from the run; "
                  f"python3 scripts/docs_tables.py EXE --update {name} writes it")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
