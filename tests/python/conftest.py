"""Shared fixtures of the Python tests: the saunter command of the same build (SAUNTER_EXE), the
source tree, and CSV reading that keeps every column's text (for exact comparisons)."""
import csv
import os
import pathlib
import subprocess

import pytest

import saunter

# Tables as dicts of NumPy arrays whether or not pandas is installed, so the tests run the same.
saunter.tables_as = "dict"

SOURCE_DIR = pathlib.Path(os.environ.get("SAUNTER_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
SHIPPED_POLICY = SOURCE_DIR / "data" / "policies" / "arc-foot-ddpg-per.json"


@pytest.fixture(scope="session")
def saunter_exe():
    exe = os.environ.get("SAUNTER_EXE")
    if not exe or not os.path.exists(exe):
        pytest.skip("SAUNTER_EXE (the saunter command of this build) is not set; run through ctest")
    return exe


@pytest.fixture
def cli(saunter_exe, tmp_path):
    """cli("basin --init a ...") runs the command in tmp_path and returns the completed process."""

    def run(args, check=True):
        p = subprocess.run([saunter_exe, *args.split()], cwd=tmp_path, capture_output=True, text=True)
        if check and p.returncode != 0:
            raise AssertionError(f"saunter {args} exited {p.returncode}:\n{p.stderr}")
        return p

    return run


def read_csv(path):
    """The CSV as {column: [text, ...]}."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    header, body = rows[0], rows[1:]
    return {name: [r[i] for r in body] for i, name in enumerate(header)}


def as_float(texts):
    """CSV text as floats, empty fields as NaN (how the result tables give missing values)."""
    import numpy as np

    return np.array([float(t) if t != "" else np.nan for t in texts])
