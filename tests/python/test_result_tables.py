"""The tables of the bifurcation and learning results are their CSVs' tables: the Python arrays have
the columns of the files the job writes with out= (the same app::ResultTable), in the same order."""
import csv

import saunter

TINY = dict(budget="200-updates", eval_every=100, warmup=100, eval_slopes=2, eval_per_slope=1, threads=2)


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


def test_train_curve_and_on_row_are_the_curve_csv_columns(tmp_path):
    rows = []
    r = saunter.train(**TINY, out=tmp_path / "p.json", log=tmp_path / "curve.csv", on_row=rows.append)
    names = header(tmp_path / "curve.csv")
    assert list(r.curve) == names
    assert rows and all(list(row) == names for row in rows)
    assert [row["updates"] for row in rows] == list(r.curve["updates"])


def test_learning_study_runs_are_the_summary_csv_columns(tmp_path):
    s = saunter.learning_study(presets=["ddpg"], seeds=1, no_intervals=True, **TINY, out=tmp_path / "ls")
    assert list(s.runs) == header(tmp_path / "ls" / "summary.csv")
    # Each run's curve is train's curve table; curves.csv holds the same rows after preset and seed.
    curve = s.curves["ddpg:1"]
    assert list(curve) == header_of_train_curve()
    study = header(tmp_path / "ls" / "curves.csv")
    assert study[:2] == ["preset", "seed"] and set(study[2:]) <= set(curve)


def header_of_train_curve():
    return ["wall_time", "env_steps", "updates", "episodes", "mean_return", "fall_rate", "success_rate",
            "walked_rate", "converged_rate", "critic_loss", "mean_q", "actor_grad_norm", "critic_grad_norm",
            "mean_abs_td", "param_sigma"]
