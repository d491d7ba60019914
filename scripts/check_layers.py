#!/usr/bin/env python3
"""The layering of docs/architecture.md, checked on the tree. Each folder may use only the layers
below it (and itself), in three ways:
  - every #include "saunter/<layer>/..." (or <saunter/<layer>/...>);
  - every relative #include ("../x.hpp", "detail/y.hpp": a file found beside the includer) must
    stay in a layer the folder may use, and a public header (include/) never includes from src/;
  - every saunter library a CMake target links (target_link_libraries in the CMakeLists.txt of
    each layer, of python/, fuzz/ and examples/).
Prints every violation; exit 1 if any."""
import os
import pathlib
import re
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
LIBRARY_LAYERS = {"util", "model", "control", "sim", "io", "learn", "analysis", "app"}
# folder (as it appears under lib/include/saunter, lib/src, or at the top) -> the layers it may use
# besides its own
ALLOWED = {
    "util": {"util"},
    "model": {"util", "model"},
    "control": {"util", "model", "control"},
    "sim": {"util", "model", "control", "sim"},
    "io": {"util", "model", "control", "sim", "io"},
    "learn": {"util", "model", "control", "sim", "io", "learn"},
    "analysis": {"util", "model", "control", "sim", "io", "analysis"},
    "app": LIBRARY_LAYERS,
    # MPI ranks for the util layer's distributed loops: knows no job
    "dist": {"util", "dist"},
    # the CLI: the application layer, plus help texts (the controller grammar's forms from analysis)
    # and the model catalogue from the core, and the MPI ranks it runs a job on
    "cli": {"util", "io", "control", "analysis", "app", "dist"},
    # the Python module (python/src), a front end beside the CLI: the application layer and below
    "python": LIBRARY_LAYERS,
    # the fuzz targets feed every parser of the libraries and the CLI's argument lists
    "fuzz": LIBRARY_LAYERS | {"cli"},
    # examples/consumer uses the installed package: the public headers of the libraries
    "examples": LIBRARY_LAYERS,
}
# CMake targets of ours -> the layers they hold (saunter::core is model, control, sim and io)
TARGETS = {
    "saunter_util": {"util"},
    "saunter_core": {"model", "control", "sim", "io"},
    "saunter_learn": {"learn"},
    "saunter_analysis": {"analysis"},
    "saunter_app": {"app"},
    "saunter_dist": {"dist"},
    "saunter_cli_objects": {"cli"},
    "saunter_python": {"python"},
    "saunter_fuzz_support": {"fuzz"},
}
# a linking target's layer: its own entry (saunter_core: the top of the core, io), else its folder's
TARGET_LAYER = {"saunter_core": "io", "saunter": "cli"}
SAUNTER_INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]saunter/([a-z_]+)/')
QUOTED_INCLUDE = re.compile(r'^\s*#\s*include\s*"([^"]+)"')
LINK = re.compile(r"\btarget_link_libraries\s*\(([^)]*)\)", re.S)


def layer_of(path: pathlib.Path) -> str | None:
    rel = path.relative_to(ROOT).parts
    if rel[0] == "lib" and len(rel) > 2:
        if rel[1] == "include":
            return rel[3] if len(rel) > 4 else None  # lib/include/saunter/<layer>/...
        return rel[2] if rel[1] == "src" and len(rel) > 3 else None  # lib/src/<layer>/...
    if rel[0] == "python":
        return "python" if len(rel) > 1 and rel[1] == "src" else None
    if rel[0] in ("analysis", "app", "cli", "dist", "fuzz", "examples"):
        return rel[0]
    return None


def skipped(rel: tuple[str, ...]) -> bool:
    # Build folders and hidden ones; a file's own name may start so (cli/build_target.cpp).
    return any(p.startswith("build") or p.startswith(".") for p in rel[:-1])


def check_includes(bad: list[str]) -> None:
    for path in sorted(ROOT.glob("**/*")):
        if path.suffix not in (".hpp", ".cpp", ".h") or not path.is_file():
            continue
        rel = path.relative_to(ROOT)
        if skipped(rel.parts):
            continue
        layer = layer_of(path)
        if layer not in ALLOWED:
            continue
        allowed = ALLOWED[layer] | {layer}
        public = "include" in rel.parts
        for n, line in enumerate(path.read_text(errors="replace").splitlines(), 1):
            m = SAUNTER_INCLUDE.match(line)
            if m:
                if m.group(1) not in allowed:
                    bad.append(f"{rel}:{n}: {layer} includes saunter/{m.group(1)}/ "
                               f"(allowed: {', '.join(sorted(allowed))})")
                continue
            m = QUOTED_INCLUDE.match(line)
            if not m:
                continue
            # A file beside the includer (the compiler looks there first), or one the path escapes to.
            target = pathlib.Path(os.path.normpath(path.parent / m.group(1)))
            if not target.is_file() and ".." not in pathlib.Path(m.group(1)).parts:
                continue  # found on an include path (CMake's), checked through the target's links
            try:
                target_rel = target.relative_to(ROOT)
            except ValueError:
                bad.append(f"{rel}:{n}: {layer} includes \"{m.group(1)}\", outside the tree")
                continue
            to = layer_of(target) if target_rel.parts and not skipped(target_rel.parts) else None
            if to is None or to not in allowed:
                bad.append(f"{rel}:{n}: {layer} includes \"{m.group(1)}\" ({target_rel}, layer {to or 'none'}; "
                           f"allowed: {', '.join(sorted(allowed))})")
            elif public and "src" in target_rel.parts:
                bad.append(f"{rel}:{n}: the public header includes \"{m.group(1)}\" ({target_rel}), a private one")


def check_links(bad: list[str]) -> None:
    for cmake in sorted(ROOT.glob("**/CMakeLists.txt")):
        rel = cmake.relative_to(ROOT)
        if skipped(rel.parts) or rel.parts[0] == "tests" or len(rel.parts) < 2:
            continue
        folder_layer = rel.parts[0] if rel.parts[0] in ALLOWED else None
        text = re.sub(r"#[^\n]*", "", cmake.read_text())
        for m in LINK.finditer(text):
            words = m.group(1).split()
            target, libs = words[0], words[1:]
            layer = TARGET_LAYER.get(target) or (next(iter(TARGETS[target])) if target in TARGETS else folder_layer)
            if layer is None:
                continue
            n = text.count("\n", 0, m.start()) + 1
            for lib in libs:
                name = lib.replace("saunter::", "saunter_")
                if name not in TARGETS:
                    continue  # a dependency of the outside world, or saunter_arch / saunter_warnings
                allowed = ALLOWED[layer] | {layer}
                if not TARGETS[name] <= allowed:
                    bad.append(f"{rel}:{n}: {target} ({layer}) links {lib} (allowed: {', '.join(sorted(allowed))})")


def main() -> int:
    bad: list[str] = []
    check_includes(bad)
    check_links(bad)
    for b in bad:
        print(b)
    if not bad:
        print("layers: every include and every link runs one way")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
