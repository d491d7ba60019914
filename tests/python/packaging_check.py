"""The Python package as users install it (CTest install.wheel, install.pip_checkout; docs/python.md,
"Install"). Usage: packaging_check.py wheel|checkout SOURCE_DIR BUILD_DIR

  wheel     python3 -m build --wheel --no-isolation -C build-dir=BUILD_DIR: the wheel's name, tag and
            contents (the package, its stubs and py.typed, the shipped data, a RECORD that matches);
            then pip install --no-index --no-deps of it into a fresh venv (--system-site-packages:
            NumPy is Debian's), and a job run from a folder outside both trees, with the shipped data
            found inside the installed package; a bad build folder is a one-line error naming it;
            the sdist's contents.
  checkout  pip install --no-build-isolation --no-index SOURCE_DIR into another fresh venv
            (SAUNTER_BUILD_DIR=BUILD_DIR), the same run, and pip uninstall leaving nothing behind.

Both reuse BUILD_DIR as it is (the test run's configured build): nothing is compiled again, which
the check asserts from the files' times. Exits 77 (skipped) if python3-venv or python3-build is
missing (scripts/setup.sh installs them).
"""
import base64
import hashlib
import importlib.util
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import zipfile
from pathlib import Path


def fail(msg):
    raise SystemExit(f"FAILED: {msg}")


def run(cmd, env=None, cwd=None, ok=True):
    r = subprocess.run([str(c) for c in cmd], env=env, cwd=cwd, capture_output=True, text=True)
    if ok and r.returncode != 0:
        fail(f"{' '.join(str(c) for c in cmd)} exited {r.returncode}:\n{r.stdout}\n{r.stderr}")
    return r


def clean_env(**extra):
    """The environment without anything that points into the trees or at the shipped data."""
    env = {k: v for k, v in os.environ.items()
           if k not in ("PYTHONPATH", "SAUNTER_DATA_DIR", "SAUNTER_BUILD_DIR", "SAUNTER_EXE", "VIRTUAL_ENV",
                        "PYTHONHOME", "PIP_CONFIG_FILE")}
    env.update(extra)
    return env


def cmake_version(source):
    m = re.search(r"^\s*project\s*\(\s*saunter\s+VERSION\s+(\S+?)[\s)]", (source / "CMakeLists.txt").read_text(), re.M)
    if not m:
        fail("CMakeLists.txt: no project(saunter VERSION ...)")
    return m.group(1)


def built_files(build):
    """The build's package files with their times: a rebuild would change them."""
    package = build / "python" / "saunter"
    files = sorted(package.glob("_saunter*.so")) + sorted(package.glob("*.pyi"))
    if not any(p.suffix == ".so" for p in files) or len(files) < 3:
        fail(f"{package}: no built extension and stubs (cmake --build {build} --target saunter_python_stubs)")
    return {p: p.stat().st_mtime_ns for p in files}


def make_venv(where):
    run([sys.executable, "-m", "venv", "--system-site-packages", where])
    py = Path(where) / "bin" / "python"
    if not py.exists():
        fail(f"{where}: venv has no bin/python")
    return py


# What a user runs after the install, from a folder outside both trees: the module is the venv's,
# the shipped data is found inside the installed package (app/shipped_data.hpp), a policy from it
# drives a job, and study's default policy is found the same way.
USER_JOB = r"""
import os, sys
import saunter
venv, version = sys.argv[1], sys.argv[2]
assert saunter.__file__.startswith(venv), ("not the venv's saunter", saunter.__file__)
assert saunter.__version__ == version, (saunter.__version__, version)
package = os.path.dirname(saunter.__file__)
data = saunter.data_dir()
assert os.path.samefile(data, os.path.join(package, "share", "saunter")), (data, package)
for f in ("__init__.pyi", "_saunter.pyi", "py.typed"):
    assert os.path.exists(os.path.join(package, f)), f
r = saunter.evaluate(os.path.join(data, "policies", "arc-foot-ddpg-per.json"), slopes=2, per_slope=1, steps=20, no_table3=True)
assert r.cases is not None and len(r.cases["slope"]) == 2, r
fp = saunter.fixed_point(slope=0.078, guess="0.39,-1.7,-0.9")
assert abs(fp.gait.state[0] - 0.399463) < 1e-6, fp
print("ok", saunter.__file__, data, r.success_rate)
"""


def check_user_job(py, venv, version):
    outside = tempfile.mkdtemp(prefix="saunter-user-")
    try:
        r = run([py, "-c", USER_JOB, os.path.realpath(venv), version], env=clean_env(), cwd=outside)
        if not r.stdout.startswith("ok "):
            fail(f"the user's job printed {r.stdout!r}")
        print("  " + r.stdout.strip())
    finally:
        shutil.rmtree(outside, ignore_errors=True)


def check_wheel_contents(wheel, version):
    with zipfile.ZipFile(wheel) as z:
        names = set(z.namelist())
        info = f"saunter-{version}.dist-info"
        for want in ("saunter/__init__.py", "saunter/__init__.pyi", "saunter/_saunter.pyi", "saunter/py.typed",
                     "saunter/share/saunter/policies/arc-foot-ddpg-per.json", "saunter/share/saunter/models/arc_foot.toml",
                     "saunter/share/saunter/initial_states.csv", f"{info}/METADATA", f"{info}/WHEEL", f"{info}/RECORD"):
            if want not in names:
                fail(f"{wheel.name}: no {want}")
        if not any(re.fullmatch(r"saunter/_saunter\.cpython-\d+-.*\.so", n) for n in names):
            fail(f"{wheel.name}: no extension saunter/_saunter.cpython-*.so")
        stray = [n for n in names if not n.startswith(("saunter/", info + "/")) or "__pycache__" in n]
        if stray:
            fail(f"{wheel.name}: files outside the package: {stray}")
        meta = z.read(f"{info}/METADATA").decode()
        for line in ("Name: saunter", f"Version: {version}", "Requires-Dist: numpy"):
            if line not in meta.splitlines():
                fail(f"{wheel.name} METADATA: no line {line!r}")
        # Every file is in RECORD with its hash and size (pip checks them too, when it installs).
        recorded = {}
        for row in z.read(f"{info}/RECORD").decode().splitlines():
            name, digest, size = row.rsplit(",", 2)
            recorded[name] = (digest, size)
        if set(recorded) != names:
            fail(f"{wheel.name} RECORD lists {sorted(set(recorded) ^ names)} differently from the archive")
        for name in names - {f"{info}/RECORD"}:
            data = z.read(name)
            digest = "sha256=" + base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
            if recorded[name] != (digest, str(len(data))):
                fail(f"{wheel.name} RECORD: {name} does not match its hash or size")
    print(f"  {wheel.name}: {len(names)} files, RECORD matches")


def check_sdist(source, out, version):
    """The sdist: the tracked files under saunter-<version>/ with PKG-INFO (what builds the wheel
    elsewhere; building it here would compile everything again, so only its contents are checked)."""
    import tarfile
    run([sys.executable, "-m", "build", "--sdist", "--no-isolation", "--outdir", out, source], env=clean_env())
    sdists = list(Path(out).glob("*.tar.gz"))
    if [p.name for p in sdists] != [f"saunter-{version}.tar.gz"]:
        fail(f"{out}: want saunter-{version}.tar.gz, have {[p.name for p in sdists]}")
    with tarfile.open(sdists[0]) as tf:
        names = set(tf.getnames())
        base = f"saunter-{version}"
        for want in ("pyproject.toml", "CMakeLists.txt", "python/build_backend.py", "python/make_stubs.py",
                     "python/saunter/__init__.py", "data/policies/arc-foot-ddpg-per.json", "PKG-INFO"):
            if f"{base}/{want}" not in names:
                fail(f"{sdists[0].name}: no {want}")
        if f"Version: {version}" not in tf.extractfile(f"{base}/PKG-INFO").read().decode().splitlines():
            fail(f"{sdists[0].name}: PKG-INFO has no Version: {version}")
        if any(n.startswith(f"{base}/build/") for n in names):
            fail(f"{sdists[0].name}: holds the build folder")
    print(f"  {sdists[0].name}: {len(names)} files")


def check_bad_build_dir(source, out):
    """A build folder configured without the module is refused in one line naming it."""
    fake = Path(tempfile.mkdtemp(prefix="saunter-nopython-"))
    try:
        (fake / "CMakeCache.txt").write_text("SAUNTER_BUILD_PYTHON:BOOL=OFF\n")
        r = run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", out,
                 f"--config-setting=build-dir={fake}", source], env=clean_env(), ok=False)
        text = r.stdout + r.stderr
        if r.returncode == 0:
            fail("a build folder without the Python module made a wheel")
        if not re.search(rf"BuildError: {re.escape(str(fake))}: configured without the Python module", text):
            fail(f"the refusal does not name the build folder {fake}:\n{text}")
        if list(Path(out).glob("*.whl")):
            fail(f"a refused build left a wheel in {out}")
    finally:
        shutil.rmtree(fake, ignore_errors=True)
    print("  a build folder without the module: refused, naming it")


def main():
    mode, source, build = sys.argv[1], Path(sys.argv[2]).resolve(), Path(sys.argv[3]).resolve()
    # A venv's pip comes from ensurepip (python3-venv); the wheel is built by python3-build.
    missing = [m for m in ("venv", "ensurepip") + (("build",) if mode == "wheel" else ())
               if importlib.util.find_spec(m) is None]
    if missing:
        print(f"skipped: {', '.join(missing)} not installed for {sys.executable} (Debian: python3-venv python3-build)")
        sys.exit(77)
    version = cmake_version(source)
    before = built_files(build)
    had_own_build = (source / "build-wheel").exists()  # the backend's folder when none is named
    tmp = Path(tempfile.mkdtemp(prefix=f"saunter-{mode}-"))
    try:
        t0 = time.monotonic()
        if mode == "wheel":
            dist = tmp / "dist"
            run([sys.executable, "-m", "build", "--wheel", "--no-isolation", "--outdir", dist,
                 f"--config-setting=build-dir={build}", source], env=clean_env())
            wheels = list(dist.glob("*.whl"))
            tag = f"cp{sys.version_info.major}{sys.version_info.minor}"
            if len(wheels) != 1 or not re.fullmatch(rf"saunter-{re.escape(version)}-{tag}-{tag}-linux_\w+\.whl", wheels[0].name):
                fail(f"{dist}: want one saunter-{version}-{tag}-{tag}-linux_*.whl, have {[w.name for w in wheels]}")
            print(f"  built {wheels[0].name} in {time.monotonic() - t0:.1f} s")
            check_wheel_contents(wheels[0], version)
            venv = tmp / "venv"
            py = make_venv(venv)
            run([py, "-m", "pip", "install", "--no-index", "--no-deps", wheels[0]], env=clean_env())
            check_user_job(py, venv, version)
            check_bad_build_dir(source, tmp / "refused")
            check_sdist(source, tmp / "sdist", version)
        elif mode == "checkout":
            venv = tmp / "venv"
            py = make_venv(venv)
            # pip builds in the checkout (in-tree); the backend reuses the build named here.
            run([py, "-m", "pip", "install", "--no-build-isolation", "--no-index", source],
                env=clean_env(SAUNTER_BUILD_DIR=str(build)), cwd=tmp)
            print(f"  pip install of the checkout in {time.monotonic() - t0:.1f} s")
            check_user_job(py, venv, version)
            site = run([py, "-c", "import saunter, os; print(os.path.dirname(saunter.__file__))"],
                       env=clean_env(), cwd=tmp).stdout.strip()
            run([py, "-m", "pip", "uninstall", "-y", "saunter"], env=clean_env(), cwd=tmp)
            if os.path.exists(site):
                left = [str(p.relative_to(site)) for p in Path(site).rglob("*")]
                fail(f"pip uninstall left {site} behind: {left[:10]}")
            print("  pip uninstall removed every file")
        else:
            fail(f"mode {mode!r}: must be wheel or checkout")
        after = built_files(build)
        if after != before:
            fail(f"the package build recompiled the test run's build: {[p.name for p in after if after[p] != before.get(p)]}")
        if not had_own_build and (source / "build-wheel").exists():
            fail(f"the backend configured {source / 'build-wheel'} instead of reusing {build}")
        print("  nothing in the build was compiled again")
    finally:
        shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
