"""The package's type stubs (CTest python.stubs; python/make_stubs.py makes them at build time).
Usage: stubs_check.py BUILD_DIR

- every job function of the stub has exactly the runtime's keywords, in its order, with a type;
- Debian's mypy passes a script of correct calls (jobs, StepMap, Model, Policy, results) and
  fails each wrong call, naming the misspelled keyword or the keyword of the wrong type;
- mypy.stubtest finds the stubs and the runtime in agreement.

Exits 77 (skipped) if mypy is not installed for this interpreter (Debian: python3-mypy).
"""
import ast
import importlib.util
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

GOOD = '''
import pathlib
import numpy as np
import saunter

fp = saunter.fixed_point("arc-foot", slope=0.078, guess=[0.39, -1.7, -0.9])
state: np.ndarray = fp.gait.state
b = saunter.basin(init="a", cells=[20, 10], steps=5, threads=0, out=None)
counts = b.counts
d = saunter.bifurcation(slope_min=0.01, slope_max=np.float32(0.2), slopes=20, mode="continue", progress=saunter.print_progress)
s = saunter.simulate(saunter.Model("compass-gait"), steps=np.int64(10), trajectory=True)
e = saunter.evaluate(pathlib.Path("policy.json"), slopes=2, per_slope=1)
c = saunter.compare(controller=["passive", "torque:0.2"])
t: saunter.TrainResult = saunter.train(budget="10s", seed=2, on_row=lambda row: None)
p: saunter.Policy = t.policy
torque: float = p(np.zeros(3), 0.078)
text: str = b.report()
complete: bool = b.complete
m = saunter.Model("arc-foot")
names = m.section_names
sm = saunter.StepMap(m, rtol=1e-10, integrator="fast")
r = sm.step(np.zeros(3), 0.078, controller=lambda section, slope: 0.0)
g = sm.newton([0.39, -1.7, -0.9], 0.078)
radius: float = g.spectral_radius
f = saunter.floquet(np.eye(3))
where: pathlib.Path = saunter.data_dir()
saunter.tables_as = "dict"
cont = saunter.continue_(slope_min=0.01)
import pickle
stored: saunter.StoredResult = pickle.loads(pickle.dumps(b))
kind: str = stored.result_type
stored_counts = stored.counts
torques = p(np.zeros((4, 3)), np.full(4, 0.078))
batch = sm.map(np.zeros((2, 3)), [0.07, 0.08], threads=1)
same: bool = saunter.Model("arc-foot") == m
'''

# Each wrong call, the keyword its error must name, and the kind of mistake.
BAD = [
    ('saunter.basin(inti="a")', "inti", "misspelled keyword"),
    ('saunter.fixed_point(slope="0.078")', "slope", "str for a number"),
    ('saunter.simulate(steps=2.5)', "steps", "float for an integer"),
    ('saunter.bifurcation(mode="contine")', "mode", "not one of the choices"),
    ('saunter.basin("arc-foot", "a")', "basin", "a keyword-only option given positionally"),
    ('saunter.StepMap(m, rtoll=1e-10)', "rtoll", "misspelled keyword of a class"),
    ('saunter.Policy(path=3)', "path", "int for a path"),
]


def fail(msg):
    raise SystemExit(f"FAILED: {msg}")


def mypy(files, env, cache):
    cmd = [sys.executable, "-m", "mypy", "--no-error-summary", "--show-error-codes", "--cache-dir", cache,
           "--python-executable", sys.executable, *files]
    return subprocess.run(cmd, capture_output=True, text=True, env=env)


def check_job_signatures(package):
    import inspect
    import saunter
    import saunter._saunter as ext

    tree = ast.parse((package / "__init__.pyi").read_text())
    stubs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    for job in ext._options:
        if job not in stubs:
            fail(f"__init__.pyi: no stub for saunter.{job}")
        a = stubs[job].args
        stub = [(x.arg, "positional" if i < len(a.args) else "keyword") for i, x in enumerate(a.args + a.kwonlyargs)]
        runtime = [(p.name, "positional" if p.kind == p.POSITIONAL_OR_KEYWORD else "keyword")
                   for p in inspect.signature(getattr(saunter, job)).parameters.values()]
        if stub != runtime:
            fail(f"saunter.{job}: the stub's parameters {stub} are not the runtime's {runtime}")
        if any(x.annotation is None for x in a.args + a.kwonlyargs):
            fail(f"saunter.{job}: a keyword of the stub has no type")
    print(f"  {len(ext._options)} job functions: the stubs' keywords are the runtime's")


def pybind11_allowlist():
    """What stubtest reports of every pybind11 class and no stub can say, made from the runtime (so
    that an entry for a class that is gone fails as unused): the metaclass (pybind11_type, which has
    no importable module), and the `__init__(*args, **kwargs)` that raises TypeError in a class with
    no constructor (the stub gives none: such a class is not made by calling it)."""
    import saunter
    import saunter._saunter as ext

    lines = []
    for name, cls in sorted(vars(ext).items()):
        if not isinstance(cls, type) or type(cls).__name__ != "pybind11_type":
            continue
        paths = [f"saunter._saunter.{name}"] + ([f"saunter.{name}"] if getattr(saunter, name, None) is cls else [])
        for path in paths:
            lines.append(path)
            if type(cls.__dict__.get("__init__")).__name__ != "instancemethod":  # no py::init
                lines.append(f"{path}.__init__")
    return "\n".join(lines) + "\n"


def main():
    if importlib.util.find_spec("mypy") is None:
        print(f"skipped: mypy is not installed for {sys.executable} (Debian: python3-mypy)")
        sys.exit(77)
    build = Path(sys.argv[1]).resolve()
    package = build / "python" / "saunter"
    for f in ("__init__.pyi", "_saunter.pyi", "py.typed"):
        if not (package / f).exists():
            fail(f"{package / f}: missing (cmake --build {build} --target saunter_python_stubs)")
    sys.path.insert(0, str(build / "python"))
    check_job_signatures(package)

    env = {k: v for k, v in os.environ.items() if k not in ("MYPYPATH",)}
    env["PYTHONPATH"] = str(build / "python")
    env["MYPYPATH"] = str(build / "python")
    with tempfile.TemporaryDirectory(prefix="saunter-stubs-") as tmp:
        cache = os.path.join(tmp, "cache")
        good = os.path.join(tmp, "good.py")
        Path(good).write_text(GOOD)
        r = mypy([good], env, cache)
        if r.returncode != 0:
            fail(f"mypy rejects correct calls:\n{r.stdout}{r.stderr}")
        print("  mypy: the correct calls pass")
        for i, (call, name, what) in enumerate(BAD):
            bad = os.path.join(tmp, f"bad{i}.py")
            Path(bad).write_text(f"import saunter\nm = saunter.Model('arc-foot')\n{call}\n")
            r = mypy([bad], env, cache)
            errors = [line for line in r.stdout.splitlines() if ": error:" in line]
            if r.returncode == 0 or not errors:
                fail(f"mypy accepts {call} ({what})")
            if not any(f":3:" in e and re.search(rf'"{re.escape(name)}"|\b{re.escape(name)}\b', e) for e in errors):
                fail(f"mypy's error for {call} ({what}) does not name {name!r}:\n{r.stdout}")
            print(f"  mypy refuses {call}: {errors[0].split(': error: ', 1)[1]}")
        allowlist = os.path.join(tmp, "allowlist.txt")
        Path(allowlist).write_text(pybind11_allowlist())
        r = subprocess.run([sys.executable, "-m", "mypy.stubtest", "saunter", "--allowlist", allowlist],
                           capture_output=True, text=True, env=env, cwd=tmp)
        if r.returncode != 0:
            fail(f"stubtest: the stubs differ from the runtime:\n{r.stdout}{r.stderr}")
        print("  stubtest: the stubs match the runtime")


if __name__ == "__main__":
    main()
