#!/usr/bin/env python3
"""The layering of docs/architecture.md, checked on every #include "saunter/<layer>/..." of the tree:
each folder may include only the layers below it (and itself). Prints every violation; exit 1 if any."""
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
# folder (as it appears under lib/include/saunter, lib/src, or at the top) -> the layers it may use
ALLOWED = {
    "util": {"util"},
    "model": {"util", "model"},
    "control": {"util", "model", "control"},
    "sim": {"util", "model", "control", "sim"},
    "io": {"util", "model", "control", "sim", "io"},
    "learn": {"util", "model", "control", "sim", "io", "learn"},
    "analysis": {"util", "model", "control", "sim", "io", "analysis"},
    "app": {"util", "model", "control", "sim", "io", "learn", "analysis", "app"},
    # MPI ranks for the util layer's distributed loops: knows no job
    "dist": {"util", "dist"},
    # the CLI: the application layer, plus help texts and the model catalogue from the core, and
    # the MPI ranks it runs a job on
    "cli": {"util", "io", "control", "app", "dist"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"saunter/([a-z_]+)/')


def layer_of(path: pathlib.Path) -> str | None:
    rel = path.relative_to(ROOT).parts
    if rel[0] == "lib" and len(rel) > 2:
        return rel[3] if rel[1] == "include" else rel[2]  # lib/include/saunter/<layer>, lib/src/<layer>
    if rel[0] in ("analysis", "app", "cli", "dist"):
        return rel[0]
    return None


def main() -> int:
    bad = []
    for path in sorted(ROOT.glob("**/*")):
        if path.suffix not in (".hpp", ".cpp", ".h") or not path.is_file():
            continue
        if any(p.startswith("build") or p.startswith(".") for p in path.relative_to(ROOT).parts):
            continue
        layer = layer_of(path)
        if layer not in ALLOWED:
            continue
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = INCLUDE.match(line)
            if m and m.group(1) not in ALLOWED[layer]:
                bad.append(f"{path.relative_to(ROOT)}:{n}: {layer} includes saunter/{m.group(1)}/ "
                           f"(allowed: {', '.join(sorted(ALLOWED[layer]))})")
    for b in bad:
        print(b)
    if not bad:
        print("layers: every include runs one way")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
