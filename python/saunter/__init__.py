"""saunter: gait stability of passive and quasi-passive biped walkers (docs/python.md).

One function per command of the ``saunter`` CLI, with the CLI's options as keyword arguments
(``--slope-min`` is ``slope_min``), returning the numbers as NumPy arrays and plain Python objects:

    >>> import saunter
    >>> print(saunter.fixed_point("arc-foot", slope=0.078))       # the gait and its Floquet multipliers
    >>> b = saunter.basin(init="a", cells=100)                     # b.attractor: 100 x 100 ids
    >>> d = saunter.bifurcation(slope_min=0.01, slope_max=0.2, slopes=200)

Below the jobs: saunter.Model, saunter.StepMap (one step, a batch, a walk, Jacobians, Newton),
saunter.Controller (specs, or a Python function as a per-step torque law), saunter.Policy.
Jobs write files only when given ``out=`` (then exactly the CLI's files). Bad options raise
saunter.OptionError (a ValueError) naming the keyword; Ctrl-C stops a job the way it stops the
CLI (KeyboardInterrupt, with what was kept).
"""

import copy as _copy
import errno as _errno
import functools as _functools
import html as _html
import inspect as _inspect
import os as _os
import sys as _sys
import types as _types

from . import _saunter
from ._saunter import (  # noqa: F401  (the public names)
    CELL_LABELS,
    BasinResult,
    BasinSweepResult,
    BifurcationResult,
    CompareResult,
    ContinueResult,
    Controller,
    DesignMapResult,
    EvaluateResult,
    FixedPoint,
    FixedPointResult,
    JobResult,
    LearningStudyResult,
    MetastabilityResult,
    Model,
    NumericalFailure,
    OptionError,
    PlotResult,
    StudyResult,
    SimulateResult,
    StepMap,
    TrainResult,
    data_dir,
    floquet,
    models,
)

__version__ = _saunter.__version__

#: How tables (columns of the CSVs, e.g. BasinResult.cells, BifurcationResult.summary) are given:
#: "auto" (a pandas DataFrame if pandas can be imported, else a dict of NumPy arrays), "dict" or
#: "pandas".
tables_as = "auto"
_TABLE_TYPES = ("auto", "dict", "pandas")


class _Module(_types.ModuleType):
    # Refuses a tables_as that _table would not know when it is set, not at the first table.
    def __setattr__(self, name, value):
        if name == "tables_as" and value not in _TABLE_TYPES:
            raise ValueError(f"tables_as {value!r}: must be one of 'auto', 'dict', 'pandas'")
        super().__setattr__(name, value)


_sys.modules[__name__].__class__ = _Module


def _table(columns):
    """A dict of equally long NumPy columns as the table type chosen by `tables_as`."""
    if tables_as == "dict":
        return columns
    try:
        import pandas
    except ImportError:
        if tables_as == "pandas":
            raise
        return columns
    return pandas.DataFrame(columns)


# ---- results: pickling, copying, display in a notebook -----------------------------------------

def _result_properties(cls):
    """The public attributes of a result class (its read-only properties), base class first."""
    names = []
    for c in reversed(cls.__mro__):
        for name, value in vars(c).items():
            if isinstance(value, property) and not name.startswith("_") and name not in names:
                names.append(name)
    return names


def _stored_state(result):
    """What a pickled result keeps: every attribute's value (tables, arrays, records) and the texts."""
    values = {name: getattr(result, name) for name in _result_properties(type(result))}
    extra = {}
    if hasattr(result, "__len__"):
        extra["items"] = list(result)
    if hasattr(result, "image"):
        try:
            extra["image"] = result.image()
        except ValueError:  # a map of 3 axes has no image
            extra["image"] = None
    return {"type": type(result).__name__, "values": values, "json": result.json(), "report": result.report(),
            "str": str(result), "repr": repr(result), **extra}


class StoredResult:
    """A job's result read back from a pickle (pickle.loads, multiprocessing, joblib, a cache): the
    attributes of the original (``result_type``, e.g. "BasinResult") with the values they had, and
    its json(), report(), print() and repr. Nothing of the C++ result is kept, so it cannot write()
    the job's files again (run the job with out= for those)."""

    def __init__(self, state):
        self._state = state
        self.result_type = state["type"]
        for name, value in state["values"].items():
            setattr(self, name, value)

    def __getattr__(self, name):
        # Only for names the original did not have (the others are set in __init__).
        if name.startswith("_"):
            raise AttributeError(name)
        raise AttributeError(f"a stored {self.result_type} has no attribute {name!r}; it has "
                             f"{', '.join(sorted(self._state['values']))}")

    def json(self):
        return _copy.deepcopy(self._state["json"])

    def report(self):
        return self._state["report"]

    def write(self):
        raise OptionError(f"out: a {self.result_type} read back from a pickle has no files to write; "
                          "run the job with out=... for them")

    def image(self, pixel=1):
        """The basin image as the original's image(pixel) gives it (each cell pixel x pixel)."""
        if "image" not in self._state:
            raise AttributeError(f"a {self.result_type} has no image()")
        img = self._state["image"]
        if img is None:
            raise ValueError("a basin image needs a map with 1 or 2 axes, this one has 3")
        if not isinstance(pixel, int) or pixel < 1:
            raise OptionError(f"pixel {pixel!r}: must be an integer >= 1")
        import numpy
        return numpy.repeat(numpy.repeat(img, pixel, axis=0), pixel, axis=1)

    def __len__(self):
        return len(self._state["items"])

    def __getitem__(self, i):
        return self._state["items"][i]

    def __iter__(self):
        return iter(self._state["items"])

    def __str__(self):
        return self._state["str"]

    def __repr__(self):
        return self._state["repr"]

    def __reduce__(self):
        return (StoredResult, (self._state,))

    def _repr_html_(self):
        return _result_html(self)


def _restore_result(state):
    return StoredResult(state)


def _reduce_result(self):
    return (_restore_result, (_stored_state(self),))


def _is_table(value):
    if type(value).__name__ == "DataFrame":
        return True
    if not isinstance(value, dict) or not value:
        return False
    lengths = {getattr(v, "shape", (None,))[0] if getattr(v, "ndim", 0) == 1 else None for v in value.values()}
    return len(lengths) == 1 and None not in lengths


def _cell_text(v):
    if isinstance(v, float) or type(v).__name__.startswith("float"):
        return "" if v != v else f"{v:.6g}"
    return str(v)


def _table_html(name, table, max_rows=10):
    """One table as an HTML table, escaped: its first and last rows when it has more than max_rows."""
    columns = list(table.columns) if type(table).__name__ == "DataFrame" else list(table)
    data = {c: list(table[c]) for c in columns}
    n = len(data[columns[0]]) if columns else 0
    rows = list(range(n)) if n <= max_rows else list(range(max_rows // 2)) + [None] + list(range(n - max_rows // 2, n))
    e = _html.escape
    out = [f"<details open><summary><code>{e(name)}</code>: {n} rows x {len(columns)} columns</summary>",
           "<table><thead><tr>" + "".join(f"<th>{e(str(c))}</th>" for c in columns) + "</tr></thead><tbody>"]
    for i in rows:
        cells = ["..."] * len(columns) if i is None else [_cell_text(data[c][i]) for c in columns]
        out.append("<tr>" + "".join(f"<td>{e(t)}</td>" for t in cells) + "</tr>")
    out.append("</tbody></table></details>")
    return "\n".join(out)


def _result_html(result):
    """A result as Jupyter shows it: its repr, then each of its tables."""
    names = (list(result._state["values"]) if isinstance(result, StoredResult)
             else _result_properties(type(result)))
    parts = [f"<pre>{_html.escape(repr(result))}</pre>"]
    for name in names:
        value = getattr(result, name)
        if _is_table(value):
            parts.append(_table_html(name, value))
    return "<div>" + "\n".join(parts) + "</div>"


# Pickled, a job's result is a StoredResult with the same values (a copy is the result itself:
# JobResult.__copy__ in python/src/results.cpp).
JobResult.__reduce__ = _reduce_result
JobResult._repr_html_ = _result_html


class Policy:
    """A hip-torque policy file (docs/policy-format.md): at each heel strike it maps the section
    state and the slope to the torque held over the step. Usable wherever a controller is:
    ``controller=saunter.Policy(path)`` (jobs use its file), and ``policy(section, slope)``."""

    def __init__(self, path):
        self.path = _os.fspath(path)
        self._policy_network = _saunter._load_policy(self.path)

    @classmethod
    def _from_network(cls, network, path=None):
        p = cls.__new__(cls)
        p._policy_network = network
        p.path = path
        return p

    @property
    def info(self):
        return _saunter._policy_info(self._policy_network)

    @property
    def model(self):
        return self.info["model"]

    @property
    def inputs(self):
        return self.info["inputs"]

    @property
    def u_max(self):
        return self.info["u_max"]

    @property
    def training(self):
        """The training record of the file (how the policy was made and scored)."""
        return self.info["training"]

    def torque(self, section, slope):
        """The torque [N m] for a section state at a slope [rad] (clamped to u_max)."""
        return _saunter._policy_torque(self._policy_network, section, slope)

    __call__ = torque

    def to_json(self):
        return _saunter._policy_json(self._policy_network)

    @classmethod
    def from_json(cls, document, path=None):
        """The policy of a policy-format document (docs/policy-format.md), as to_json() gives it."""
        return cls._from_network(_saunter._policy_from_json(document), path)

    # Pickled as its document (every weight a float, read back bit for bit) and the file name that
    # jobs are given for it: the copy answers as the original even where the file has changed.
    def __getstate__(self):
        return {"policy": self.to_json(), "path": self.path}

    def __setstate__(self, state):
        self._policy_network = _saunter._policy_from_json(state["policy"])
        self.path = state["path"]

    def __eq__(self, other):
        if not isinstance(other, Policy):
            return NotImplemented
        return self.to_json() == other.to_json()

    __hash__ = None  # equal by weights, which a hash of the document would cost to compute on each use

    def save(self, path):
        path = _os.fspath(path)
        if _os.path.isdir(path):
            raise IsADirectoryError(_errno.EISDIR, f"Policy.save: {path!r} is a directory; give a file name "
                                    "(e.g. policy.json)", path)
        _saunter._policy_save(self._policy_network, path)
        self.path = path

    def __repr__(self):
        return f"Policy({self.path!r}, model={self.model!r}, u_max={self.u_max})"


load_policy = Policy


def print_progress(done, total, unit):
    """A progress callback that draws one updating line on stderr: ``progress=saunter.print_progress``."""
    import sys

    sys.stderr.write(f"\r{unit}: {done}/{total}" + ("\n" if done >= total else ""))
    sys.stderr.flush()


def _job(name):
    """The extension's job function with a signature built from its option table (for help() and
    editors): the CLI's defaults, read from the C++ options struct."""
    raw = getattr(_saunter, name)
    positional, options = _saunter._options[name]
    params = []
    for option, default, _help in options:
        kind = (_inspect.Parameter.POSITIONAL_OR_KEYWORD if option in positional
                else _inspect.Parameter.KEYWORD_ONLY)
        params.append(_inspect.Parameter(option, kind, default=default))
    params.sort(key=lambda p: (p.kind != _inspect.Parameter.POSITIONAL_OR_KEYWORD,
                               positional.index(p.name) if p.name in positional else 0))

    @_functools.wraps(raw)
    def job(*args, **kwargs):
        return raw(*args, **kwargs)

    # pybind11 starts the docstring with "name(*args, **kwargs) -> object": the signature says more.
    if job.__doc__ and job.__doc__.startswith(name + "("):
        job.__doc__ = job.__doc__.split("\n", 1)[1].lstrip("\n")

    job.__signature__ = _inspect.Signature(params)
    job.__module__ = __name__
    return job


simulate = _job("simulate")
fixed_point = _job("fixed_point")
continuation = _job("continuation")
continue_ = continuation  # `saunter continue`; `continue` is a Python keyword
design_map = _job("design_map")
bifurcation = _job("bifurcation")
compare = _job("compare")
basin = _job("basin")
basin_sweep = _job("basin_sweep")
evaluate = _job("evaluate")
train = _job("train")
learning_study = _job("learning_study")
plot = _job("plot")
study = _job("study")
metastability = _job("metastability")

__all__ = [
    "BasinResult", "BasinSweepResult", "BifurcationResult", "CELL_LABELS", "CompareResult", "ContinueResult",
    "Controller", "DesignMapResult", "EvaluateResult", "FixedPoint", "FixedPointResult", "JobResult", "LearningStudyResult",
    "MetastabilityResult", "Model", "NumericalFailure", "OptionError", "PlotResult", "Policy", "SimulateResult", "StepMap",
    "StoredResult", "StudyResult", "TrainResult",
    "basin", "basin_sweep", "bifurcation", "compare", "continuation", "continue_", "data_dir", "design_map", "evaluate",
    "fixed_point", "floquet", "learning_study", "load_policy", "metastability", "models", "plot", "print_progress", "simulate", "study",
    "tables_as", "train",
]
