#!/usr/bin/env python3
"""Checks that a saunter binary runs on every CPU that runs its SAUNTER_ARCH.

The ensemble's kernels are compiled once per SIMD target with that target's extensions
(lib/CMakeLists.txt) and only called after the processor has been checked for them. An inline
function those files share with the rest of the program (a helper, a standard-library or Eigen
function) is emitted in each object, and the linker keeps one copy: if it kept a kernel's, code
compiled for SAUNTER_ARCH would run the kernel's instructions on any CPU. This disassembles the
binary and refuses any function that uses an extension wider than SAUNTER_ARCH's unless it belongs
to a kernel (its name carries the target's xsimd architecture).

usage: check_simd_dispatch.py BINARY... --arch SAUNTER_ARCH
"""
import argparse
import bisect
import re
import shutil
import subprocess
import sys

# What each -march level may use outside the kernels.
LEVELS = {"x86-64": 1, "x86-64-v2": 2, "x86-64-v3": 3, "x86-64-v4": 4}
# AVX-512: its registers, mask registers and broadcasts. AVX: ymm registers or a VEX mnemonic (the
# instruction text follows a tab in objdump's lines).
EVEX = re.compile(r"%zmm|%k[1-7]\b|%[xy]mm(?:1[6-9]|2[0-9]|3[01])\b|\{1to")
VEX = re.compile(r"%ymm|\tv[a-z0-9]+ ")
KERNEL = {"vex": re.compile(r"xsimd::(?:fma3<xsimd::avx2>|avx512)|make_ensemble_engine_(?:avx2|avx512)"),
          "evex": re.compile(r"xsimd::avx512|make_ensemble_engine_avx512")}
HEADER = re.compile(r"^[0-9a-f]+ <(.*)>:$", re.M)


def leaks(binary, level):
    """The functions of `binary` that use instructions beyond `level` and are no kernel's."""
    text = subprocess.run(["objdump", "-d", "-C", "--no-show-raw-insn", "-M", "att", binary],
                          check=True, capture_output=True, text=True).stdout
    heads = [(m.start(), m.group(1)) for m in HEADER.finditer(text)]
    starts = [h[0] for h in heads]
    found = {}
    checks = ([("evex", EVEX)] if level < 4 else []) + ([("vex", VEX)] if level < 3 else [])
    for kind, pattern in checks:
        for m in pattern.finditer(text):
            i = bisect.bisect_right(starts, m.start()) - 1
            if i < 0:
                continue
            name = heads[i][1]
            if not KERNEL[kind].search(name) and name not in found:
                found[name] = kind
    return [f"{binary}: {name} uses {'AVX-512' if k == 'evex' else 'AVX'} instructions outside the SIMD kernels"
            for name, k in found.items()]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("binaries", nargs="+")
    ap.add_argument("--arch", required=True, help="the build's SAUNTER_ARCH (x86-64, x86-64-v2/v3/v4, native, or empty)")
    a = ap.parse_args()
    if a.arch not in LEVELS:
        print(f"check_simd_dispatch: SAUNTER_ARCH {a.arch!r} is not an x86-64 level; nothing to check")
        return 0
    if not shutil.which("objdump"):
        print("check_simd_dispatch: objdump (binutils) not found", file=sys.stderr)
        return 2
    level = LEVELS[a.arch]
    problems, count = [], 0
    for b in a.binaries:
        problems += leaks(b, level)
        count += 1
    for p in problems[:40]:
        print(p)
    if problems:
        print(f"check_simd_dispatch: {len(problems)} function(s) would run a kernel's instructions outside it")
        return 1
    print(f"check_simd_dispatch: {count} binaries, no instruction beyond {a.arch} outside the SIMD kernels")
    return 0


if __name__ == "__main__":
    sys.exit(main())
