#!/usr/bin/env python3
"""Checks that a saunter binary runs on every CPU that runs its SAUNTER_ARCH.

The ensemble's kernels are compiled once per SIMD target with that target's extensions
(lib/CMakeLists.txt) and only called after the processor has been checked for them. An inline
function those files share with the rest of the program (a helper, a standard-library or Eigen
function) is emitted in each object, and the linker keeps one copy: if it kept a kernel's, code
compiled for SAUNTER_ARCH would run the kernel's instructions on any CPU. This disassembles the
binary and refuses any function that uses an extension wider than SAUNTER_ARCH's unless it belongs
to a kernel (its name carries the target's xsimd architecture) or only kernels call it (directly;
a function reached through a pointer alone counts as reached from outside).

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
# A kernel's functions carry its xsimd architecture in their mangled names (xsimd::avx512bw is
# ...8avx512bwE, xsimd::avx2 ...4avx2E inside fma3<...>), or are the factory make_ensemble_engine_<target>.
KERNEL = {"vex": re.compile(r"avx512|4avx2E|make_ensemble_engine_avx2"),
          "evex": re.compile(r"avx512")}
HEADER = re.compile(r"^([0-9a-f]+) <(.*)>:$", re.M)
CALL = re.compile(r"\t(?:call|jmp)\s+([0-9a-f]+) <")


def leaks(binary, level):
    """The functions of `binary` that use instructions beyond `level`, are no kernel's and are
    reached from outside the kernels."""
    # Mangled names: demangled, every call line repeats its target's long name (three times the text).
    text = subprocess.run(["objdump", "-d", "--no-show-raw-insn", "-M", "att", binary],
                          check=True, capture_output=True, text=True).stdout
    # Functions by address: local clones of different objects share a name (foo [clone .isra.0]).
    heads = [(m.start(), int(m.group(1), 16), m.group(2)) for m in HEADER.finditer(text)]
    starts = [h[0] for h in heads]
    name_at = {h[1]: h[2] for h in heads}
    def owner(offset):
        i = bisect.bisect_right(starts, offset) - 1
        return heads[i] if i >= 0 else None
    found = {}  # address -> kind
    checks = ([("evex", EVEX)] if level < 4 else []) + ([("vex", VEX)] if level < 3 else [])
    for kind, pattern in checks:
        for m in pattern.finditer(text):
            h = owner(m.start())
            if h and not KERNEL[kind].search(h[2]) and h[1] not in found:
                found[h[1]] = kind
    # A function only kernels call is the kernels' own (a helper the compiler cloned, an inline
    # function the linker kept from a kernel's object that nothing else calls): it runs only after
    # the dispatch. Anything else that reaches it directly, or a function nothing calls directly
    # (it may be reached through a pointer), is a leak.
    callers = {}
    for m in CALL.finditer(text):
        h = owner(m.start())
        target = int(m.group(1), 16)
        if h and h[1] != target and target in name_at:
            callers.setdefault(target, set()).add(h[1])
    def kernel_only(addr, kind, seen):
        if KERNEL[kind].search(name_at[addr]):
            return True
        if addr in seen:
            return True  # a cycle among the functions being checked
        seen.add(addr)
        who = callers.get(addr, set())
        return bool(who) and all(kernel_only(c, kind, seen) for c in who)
    bad = [a for a, k in found.items() if not kernel_only(a, k, set())]
    names = [name_at[a] for a in bad]
    if names and shutil.which("c++filt"):
        shown = subprocess.run(["c++filt"], input="\n".join(names), capture_output=True, text=True).stdout.splitlines()
    else:
        shown = names
    return [f"{binary}: {shown_name} uses {'AVX-512' if found[a] == 'evex' else 'AVX'} instructions outside the SIMD kernels"
            f" and is reached from outside them" for a, shown_name in zip(bad, shown)]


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
