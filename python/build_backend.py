"""The PEP 517 build backend of saunter (pyproject.toml: backend-path = ["python"]).

A wheel is the Python package as CMake builds it (<build>/python/saunter/: the .py files, the
extension _saunter.*.so, the generated .pyi stubs and py.typed) plus the shipped data (data/) at
saunter/share/saunter/, where the extension's lookup (app/shipped_data.hpp: the first share/saunter
beside or above the binary) finds it wherever the wheel is installed. It needs only the standard
library: the build is CMake's, so that `python3 -m build --wheel --no-isolation` and `pip install
--no-build-isolation .` work offline with Debian's python3-build and python3-pip.

The build folder: config setting `build-dir` (`python3 -m build -C build-dir=DIR`, `pip install
--config-settings build-dir=DIR`) or $SAUNTER_BUILD_DIR, else build-wheel/ of the checkout. An
existing, configured folder is reused as it is (CI points the wheel at its Release build, so nothing
is compiled twice); a folder without a CMakeCache.txt is configured for the module alone.
"""

import base64
import hashlib
import importlib.machinery
import os
import re
import shutil
import subprocess
import sys
import sysconfig
import tarfile
import tomllib
import zipfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET = "saunter_python_stubs"  # the extension and the package beside it, with the stubs made from it
# [project] keys this backend writes into the metadata; any other is refused rather than dropped.
PROJECT_KEYS = {"name", "description", "readme", "requires-python", "license", "dependencies", "dynamic",
                "authors", "classifiers", "urls", "keywords"}


class BuildError(RuntimeError):
    pass


def _project():
    with open(ROOT / "pyproject.toml", "rb") as f:
        project = tomllib.load(f)["project"]
    unknown = sorted(set(project) - PROJECT_KEYS)
    if unknown:
        raise BuildError(f"pyproject.toml [project]: {', '.join(unknown)}: not supported by python/build_backend.py")
    if project.get("dynamic") != ["version"]:
        raise BuildError("pyproject.toml [project]: dynamic must be [\"version\"] (the version is CMakeLists.txt's)")
    return project


def version():
    """project(saunter VERSION x.y.z) of CMakeLists.txt: the one place the version is defined."""
    text = (ROOT / "CMakeLists.txt").read_text()
    m = re.search(r"^\s*project\s*\(\s*saunter\s+VERSION\s+([0-9][0-9A-Za-z.]*)", text, re.M)
    if not m:
        raise BuildError(f"{ROOT / 'CMakeLists.txt'}: no project(saunter VERSION ...)")
    return m.group(1)


def _tag():
    """cp311-cp311-linux_x86_64: the interpreter the extension is built for, this platform."""
    impl = f"cp{sys.version_info.major}{sys.version_info.minor}"
    if sys.implementation.name != "cpython":
        raise BuildError(f"{sys.implementation.name}: saunter's extension is built for CPython only")
    plat = re.sub(r"[-.]", "_", sysconfig.get_platform())
    return f"{impl}-{impl}-{plat}"


def _metadata():
    p = _project()
    lines = ["Metadata-Version: 2.1", f"Name: {p['name']}", f"Version: {version()}"]
    if "description" in p:
        lines.append(f"Summary: {p['description']}")
    if "requires-python" in p:
        lines.append(f"Requires-Python: {p['requires-python']}")
    if "license" in p:
        lines.append(f"License: {p['license'].get('text', p['license'].get('file', ''))}")
    for a in p.get("authors", []):
        lines.append(f"Author: {a['name']}" if "name" in a else f"Author-email: {a['email']}")
    if p.get("keywords"):
        lines.append(f"Keywords: {','.join(p['keywords'])}")
    for c in p.get("classifiers", []):
        lines.append(f"Classifier: {c}")
    for label, url in p.get("urls", {}).items():
        lines.append(f"Project-URL: {label}, {url}")
    for d in p.get("dependencies", []):
        lines.append(f"Requires-Dist: {d}")
    body = ""
    if "readme" in p:
        readme = p["readme"] if isinstance(p["readme"], str) else p["readme"]["file"]
        lines.append("Description-Content-Type: text/markdown")
        body = "\n" + (ROOT / readme).read_text()
    return "\n".join(lines) + "\n" + body


def _wheel_file():
    return f"Wheel-Version: 1.0\nGenerator: saunter build_backend\nRoot-Is-Purelib: false\nTag: {_tag()}\n"


def _dist_info():
    return f"saunter-{version()}.dist-info"


def _build_dir(config_settings):
    given = (config_settings or {}).get("build-dir") or os.environ.get("SAUNTER_BUILD_DIR")
    return (ROOT / given).resolve() if given else ROOT / "build-wheel"


def _run(cmd):
    print("saunter build_backend:", " ".join(str(c) for c in cmd), file=sys.stderr, flush=True)
    r = subprocess.run([str(c) for c in cmd], stdout=sys.stderr)
    if r.returncode != 0:
        raise BuildError(f"failed ({r.returncode}): {' '.join(str(c) for c in cmd)}")


def _build(build_dir):
    """The package folder <build>/python/saunter, built (a no-op when it is up to date)."""
    cmake = shutil.which("cmake")
    if not cmake:
        raise BuildError("cmake not found on PATH (Debian: apt-get install cmake; scripts/setup.sh installs it)")
    if not (build_dir / "CMakeCache.txt").exists():
        # The module alone: no tests, benchmarks or MPI driver; this interpreter's headers and ABI.
        _run([cmake, "-S", ROOT, "-B", build_dir, "-DCMAKE_BUILD_TYPE=Release", "-DSAUNTER_BUILD_PYTHON=ON",
              "-DSAUNTER_BUILD_TESTS=OFF", "-DSAUNTER_BUILD_BENCHMARKS=OFF", "-DSAUNTER_WITH_MPI=OFF",
              f"-DPython_EXECUTABLE={sys.executable}"])
    cache = (build_dir / "CMakeCache.txt").read_text(errors="replace")
    if not re.search(r"^SAUNTER_BUILD_PYTHON:BOOL=(ON|TRUE|1)$", cache, re.M):
        raise BuildError(f"{build_dir}: configured without the Python module (SAUNTER_BUILD_PYTHON=OFF; "
                         "pybind11-dev and python3-dev missing?)")
    _run([cmake, "--build", build_dir, "--target", TARGET, "-j", str(os.cpu_count() or 1)])
    package = build_dir / "python" / "saunter"
    suffix = importlib.machinery.EXTENSION_SUFFIXES[0]
    if not (package / f"_saunter{suffix}").exists():
        built = ", ".join(sorted(p.name for p in package.glob("_saunter*"))) or "none"
        raise BuildError(f"{build_dir}: no _saunter{suffix} for this Python {sys.version.split()[0]} "
                         f"(built: {built}); configure it with -DPython_EXECUTABLE={sys.executable}")
    return package, suffix


def _package_files(package, suffix):
    """(name in the wheel, file) for the package and the shipped data."""
    files = []
    sources = ROOT / "python" / "saunter"
    # The .py files of the source package (a file removed from it may linger in the build folder).
    for src in sorted(sources.glob("*.py")) + [sources / "py.typed"]:
        built = package / src.name
        if not built.exists():
            raise BuildError(f"{built}: missing from the build (cmake --build {package.parent.parent} --target {TARGET})")
        files.append((f"saunter/{src.name}", built))
    stubs = sorted(package.glob("*.pyi"))
    if not stubs:
        raise BuildError(f"{package}: no .pyi stubs (made by python/make_stubs.py at build time)")
    files += [(f"saunter/{p.name}", p) for p in stubs]
    files.append((f"saunter/_saunter{suffix}", package / f"_saunter{suffix}"))
    data = ROOT / "data"
    for p in sorted(data.rglob("*")):
        if p.is_file():
            files.append((f"saunter/share/saunter/{p.relative_to(data).as_posix()}", p))
    return files


def _zip_time():
    # Reproducible entries: SOURCE_DATE_EPOCH when set, else the zip format's first date.
    epoch = os.environ.get("SOURCE_DATE_EPOCH")
    if epoch:
        import time
        return time.gmtime(max(int(epoch), 315532800))[:6]
    return (1980, 1, 1, 0, 0, 0)


def _add(zf, name, data, record, executable=False):
    info = zipfile.ZipInfo(name, date_time=_zip_time())
    info.external_attr = (0o755 if executable else 0o644) << 16
    info.compress_type = zipfile.ZIP_DEFLATED
    zf.writestr(info, data)
    digest = base64.urlsafe_b64encode(hashlib.sha256(data).digest()).rstrip(b"=").decode()
    record.append(f"{name},sha256={digest},{len(data)}")


# ---- PEP 517 hooks ------------------------------------------------------------------------------

def get_requires_for_build_wheel(config_settings=None):
    return []  # CMake, a compiler and pybind11 are system tools (scripts/setup.sh), not Python packages


def get_requires_for_build_sdist(config_settings=None):
    return []


def prepare_metadata_for_build_wheel(metadata_directory, config_settings=None):
    d = Path(metadata_directory) / _dist_info()
    d.mkdir(parents=True, exist_ok=True)
    (d / "METADATA").write_text(_metadata())
    (d / "WHEEL").write_text(_wheel_file())
    return d.name


def build_wheel(wheel_directory, config_settings=None, metadata_directory=None):
    package, suffix = _build(_build_dir(config_settings))
    name = f"saunter-{version()}-{_tag()}.whl"
    out = Path(wheel_directory) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    record = []
    tmp = out.with_name(out.name + ".tmp")
    with zipfile.ZipFile(tmp, "w") as zf:
        for arcname, path in _package_files(package, suffix):
            _add(zf, arcname, path.read_bytes(), record, executable=path.suffix == ".so")
        info = _dist_info()
        _add(zf, f"{info}/METADATA", _metadata().encode(), record)
        _add(zf, f"{info}/WHEEL", _wheel_file().encode(), record)
        _add(zf, f"{info}/top_level.txt", b"saunter\n", record)
        record.append(f"{info}/RECORD,,")
        _add_record = zipfile.ZipInfo(f"{info}/RECORD", date_time=_zip_time())
        _add_record.external_attr = 0o644 << 16
        zf.writestr(_add_record, "\n".join(record) + "\n", zipfile.ZIP_DEFLATED)
    tmp.replace(out)  # never a half-written wheel under the final name
    return name


def build_sdist(sdist_directory, config_settings=None):
    """The files git tracks, under saunter-<version>/, with PKG-INFO."""
    try:
        listed = subprocess.run(["git", "-C", str(ROOT), "ls-files", "-z"], capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError) as e:
        raise BuildError(f"{ROOT}: an sdist is made from a git checkout (git ls-files failed: {e})") from None
    base = f"saunter-{version()}"
    name = f"{base}.tar.gz"
    out = Path(sdist_directory) / name
    out.parent.mkdir(parents=True, exist_ok=True)
    with tarfile.open(out, "w:gz", format=tarfile.PAX_FORMAT) as tf:
        for rel in sorted(f for f in listed.decode().split("\0") if f):
            path = ROOT / rel
            if path.is_file() or path.is_symlink():
                tf.add(path, arcname=f"{base}/{rel}", recursive=False)
        pkg_info = _metadata().encode()
        ti = tarfile.TarInfo(f"{base}/PKG-INFO")
        ti.size = len(pkg_info)
        import io
        tf.addfile(ti, io.BytesIO(pkg_info))
    return name
