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

import functools as _functools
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

    def save(self, path):
        _saunter._policy_save(self._policy_network, _os.fspath(path))
        self.path = _os.fspath(path)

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
    "MetastabilityResult", "Model", "NumericalFailure", "OptionError", "PlotResult", "Policy", "SimulateResult", "StepMap", "StudyResult", "TrainResult",
    "basin", "basin_sweep", "bifurcation", "compare", "continuation", "continue_", "design_map", "evaluate", "fixed_point",
    "floquet", "learning_study", "load_policy", "metastability", "models", "plot", "print_progress", "simulate", "study",
    "tables_as", "train",
]
