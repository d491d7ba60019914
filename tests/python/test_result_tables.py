"""The tables of the bifurcation results are their CSVs' tables: the Python arrays have
the columns of the files the job writes with out= (the same app::ResultTable), in the same order."""
import csv

import saunter


def header(path):
    with open(path, newline="") as f:
        return next(csv.reader(f))


def test_bifurcation_points_and_summary_are_the_csv_columns(tmp_path):
    r = saunter.bifurcation(model="simplest", slope_min=0.0145, slope_max=0.0195, slopes=6, transient=60, record=8,
                            mode="continue", threads=2, out=tmp_path / "o.csv", summary=tmp_path / "s.csv")
    assert list(r.points) == header(tmp_path / "o.csv")
    # Python's summary adds one column of its own after the CSV's.
    assert list(r.summary) == header(tmp_path / "s.csv") + ["lyapunov_benettin"]
    assert r.summary["settled"].dtype.kind == "b"
