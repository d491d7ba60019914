"""Each job is described once (app::OptionSpec, exported as saunter._spec): every option of the
description is a keyword of the Python function, with the description's help and default, and a
flag of the saunter command, with the same help (as each front end names the other options: --dt
on the command line, dt in Python). What one front end has of its own is listed here, with why."""
import subprocess

import numpy as np
import pytest

import saunter
import saunter._saunter as ext

# Keywords a Python function has besides its description, and the keywords whose conversion or
# help Python changes, each for a reason a CLI flag does not share.
PYTHON_ONLY = {"progress", "on_row"}   # a callback: no command-line form
PYTHON_CHANGED = {
    ("simulate", "trajectory"),        # also True: a file named beside out (the CLI names it)
}
OUT_SUFFIX = " (None: no file is written)"
JOBS = sorted(ext._spec)


def test_every_job_has_a_description():
    assert set(ext._spec) == set(ext._options)
    assert {"simulate", "fixed_point", "continuation", "bifurcation", "basin", "basin_sweep", "compare",
            "evaluate", "train", "learning_study", "plot"} <= set(JOBS)


@pytest.mark.parametrize("job", JOBS)
def test_every_option_is_a_keyword_with_its_help_and_default(job):
    _command, rows = ext._spec[job]
    _positional, keywords = ext._options[job]
    by_name = {name: (default, help_) for name, default, help_ in keywords}
    described = set()
    for row in rows:
        if not row["python"]:
            continue
        name = row["name"]
        described.add(name)
        assert name in by_name, f"{job}: {name} has no keyword"
        default, help_ = by_name[name]
        if (job, name) in PYTHON_CHANGED:
            continue
        want = row["help_python"] + (" (required)" if row["required"] else "")
        if name == "out" and row["role"] == 3:  # the job's main output: None writes nothing
            assert help_ == want + OUT_SUFFIX, (job, name)
            assert default is None
            continue
        assert help_ == want, (job, name)
        if isinstance(row["default"], float) and np.isnan(row["default"]):
            assert np.isnan(default), (job, name)
        elif row["role"] in (4,) or row["default"] == []:  # a policy file, an empty list: shown as None
            assert default is None
        else:
            assert default == row["default"], (job, name, default, row["default"])
    extra = set(by_name) - described
    assert extra <= PYTHON_ONLY, f"{job}: keywords without a description: {extra - PYTHON_ONLY}"


@pytest.mark.parametrize("job", JOBS)
def test_every_option_is_a_flag_with_the_same_help(job, saunter_exe):
    command, rows = ext._spec[job]
    text = subprocess.run([saunter_exe, command, "--help"], capture_output=True, text=True, check=True).stdout
    for row in rows:
        if not row["cli"]:
            continue
        assert row["flag"] in text, f"saunter {command}: no {row['flag']}"
        assert row["help_cli"] in text, f"saunter {command} {row['flag']}: help differs from the description"


def test_help_names_options_the_python_way():
    (_, rows) = ext._spec["bifurcation"]
    transient = next(r for r in rows if r["name"] == "transient")
    assert "transient_max" in transient["help_python"] and "--transient-max" in transient["help_cli"]
    assert "--transient-max" not in saunter.bifurcation.__doc__


def test_models_is_what_the_cli_prints(saunter_exe):
    import json

    out = subprocess.run([saunter_exe, "models", "--json"], capture_output=True, text=True, check=True).stdout
    assert saunter.models() == json.loads(out)


def test_study_is_a_job_with_the_clis_options(tmp_path):
    assert {"quick", "out", "threads", "progress"} <= {name for name, _d, _h in ext._options["study"][1]}
    (tmp_path / "afile").write_text("x")
    with pytest.raises(saunter.OptionError) as e:
        saunter.study(out=tmp_path / "afile", quick=True)  # refused before any stage runs
    assert e.value.option == "out"
