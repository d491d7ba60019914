"""Each job from Python gives the numbers the CLI writes for the same options: the saunter command of
this build is run in the test and its CSV columns are compared value for value with the result's
tables (the same library code on the same inputs: equal to the last bit), and with out= the Python
call writes the CLI's files byte for byte."""
import json
import pathlib

import numpy as np
import pytest

import saunter
from conftest import SHIPPED_POLICY, as_float, read_csv


def assert_table_equals_csv(table, path, skip=(), blank_false=()):
    """Every column of the CSV equals the table's; `blank_false`: boolean columns whose empty CSV
    fields the table gives as False."""
    cols = read_csv(path)
    assert cols, path
    for name, texts in cols.items():
        if name in skip:
            continue
        if name in blank_false:
            texts = [t or "false" for t in texts]
        assert name in table, f"{name} of {path} is not a column of the result's table"
        got = np.asarray(table[name])
        assert len(got) == len(texts), name
        if got.dtype.kind == "b":
            assert ["true" if g else "false" for g in got] == texts, name
        elif got.dtype.kind in "fiu":
            np.testing.assert_array_equal(got.astype(float), as_float(texts), err_msg=f"{path}: {name}")
        else:
            assert [str(g) for g in got] == texts, name


def test_fixed_point(cli, tmp_path):
    cli("fixed-point --slope 0.078 --starts 20 --out fp.csv")
    r = saunter.fixed_point(slope=0.078, starts=20)
    cols = read_csv(tmp_path / "fp.csv")
    assert len(r) == len(set(cols["id"]))
    for i, fp in enumerate(r):
        rows = [k for k, v in enumerate(cols["id"]) if v == str(i + 1)]
        orbit = np.array([[float(cols[n][k]) for n in fp.names] for k in rows])
        np.testing.assert_array_equal(orbit, fp.orbit)
        assert float(cols["spectral_radius"][rows[0]]) == fp.spectral_radius
        assert float(cols["gait_period"][rows[0]]) == fp.gait_period
        for j, mu in enumerate(fp.multipliers):
            assert float(cols[f"mult_re_{j + 1}"][rows[0]]) == mu.real
            assert float(cols[f"mult_im_{j + 1}"][rows[0]]) == mu.imag


def test_simulate(cli, tmp_path):
    cli("simulate --init a --steps 20 --out steps.csv --trajectory traj.csv --dt 0.02")
    r = saunter.simulate(init="a", steps=20, trajectory=True, dt=0.02)
    assert_table_equals_csv(r.steps, tmp_path / "steps.csv")
    assert_table_equals_csv(r.trajectory, tmp_path / "traj.csv")


def test_basin_direct(cli, tmp_path):
    cli("basin --init a --cells 24 --steps 30 --threads 2 --out b.csv --no-png")
    r = saunter.basin(init="a", cells=24, steps=30, threads=2)
    assert_table_equals_csv(r.cells, tmp_path / "b.csv")
    att = read_csv(tmp_path / "b_attractors.csv")
    assert sorted(set(att["attractor"])) == [str(a.id) for a in r.attractors]
    for a in r.attractors:
        rows = [k for k, v in enumerate(att["attractor"]) if v == str(a.id)]
        orbit = np.array([[float(att[n][k]) for n in ("theta1", "dtheta1", "dtheta2")] for k in rows])
        np.testing.assert_array_equal(orbit, a.orbit)
        assert int(att["cells"][rows[0]]) == a.cells
    # The grid-shaped arrays are the cell column reshaped, last axis first.
    assert r.attractor.shape == (24, 24)
    ids = as_float(read_csv(tmp_path / "b.csv")["attractor"])
    np.testing.assert_array_equal(np.nan_to_num(ids).astype(int).reshape(24, 24), r.attractor)


def test_basin_cell_mapping(cli, tmp_path):
    cli("basin --init a --cells 16 --method cell --steps 30 --threads 2 --out c.csv --no-png")
    r = saunter.basin(init="a", cells=16, method="cell", steps=30, threads=2)
    assert r.method == "cell"
    assert_table_equals_csv(r.cells, tmp_path / "c.csv")


def test_basin_rough_terrain(cli, tmp_path):
    args = "--init a --cells 16 --steps 40 --terrain normal:sd=0.01 --terrain-seed 4 --preview none --threads 2"
    cli(f"basin {args} --out r.csv --no-png")
    r = saunter.basin(init="a", cells=16, steps=40, terrain="normal:sd=0.01", terrain_seed=4, preview="none", threads=2)
    assert_table_equals_csv(r.cells, tmp_path / "r.csv")
    j = r.json()
    assert j["labelling"]["by"] == "survival"
    assert j["terrain"]["spec"] == "normal:sd=0.01" and j["terrain"]["preview"] == "none"
    assert r.attractors == [] and r.counts["converged"] == 0
    assert r.counts["walking"] + r.counts["fell"] + r.counts["invalid"] == 256
    with pytest.raises(ValueError, match="terrain"):
        saunter.basin(init="a", cells=4, method="cell", terrain="normal:sd=0.01")


def test_bifurcation(cli, tmp_path):
    args = "--slope-min 0.05 --slope-max 0.15 --slopes 12 --transient 60 --record 16 --threads 2"
    cli(f"bifurcation {args} --out o.csv --summary s.csv")
    r = saunter.bifurcation(slope_min=0.05, slope_max=0.15, slopes=12, transient=60, record=16, threads=2)
    assert_table_equals_csv(r.points, tmp_path / "o.csv")
    assert_table_equals_csv(r.summary, tmp_path / "s.csv", blank_false={"settled"})


def test_continuation(cli, tmp_path):
    cli("continue --slope-min 0.05 --slope-max 0.12 --max-period 2 --out br.csv --special sp.csv")
    r = saunter.continuation(slope_min=0.05, slope_max=0.12, max_period=2)
    assert_table_equals_csv(r.points, tmp_path / "br.csv")
    assert_table_equals_csv(r.special_points, tmp_path / "sp.csv")


def test_design_map(cli, tmp_path):
    cli("design-map --model arc-foot --parameter r,l2:-1,l1:-1 --param-min 0.25 --param-max 0.35 --slope-min 0.12 "
        "--slope-max 0.16 --slope 0.13 --guess 0.4872,-1.7274,3.6888 --chart-points 5 "
        "--out c.csv --codim2 k.csv --chart ch.csv")
    r = saunter.design_map(model="arc-foot", parameter="r,l2:-1,l1:-1", param_min=0.25, param_max=0.35,
                           slope_min=0.12, slope_max=0.16, slope=0.13, guess="0.4872,-1.7274,3.6888", chart_points=5)
    assert_table_equals_csv(r.points, tmp_path / "c.csv")
    assert_table_equals_csv(r.codim2, tmp_path / "k.csv")
    assert_table_equals_csv(r.chart, tmp_path / "ch.csv")


def test_basin_sweep(cli, tmp_path):
    cli("basin-sweep --init a --cells 10 --steps 20 --slope-min 0.07 --slope-max 0.09 --slopes 3 --threads 2 --out sw.csv")
    r = saunter.basin_sweep(init="a", cells=10, steps=20, slope_min=0.07, slope_max=0.09, slopes=3, threads=2)
    assert_table_equals_csv(r.rows, tmp_path / "sw.csv")


def test_evaluate_policy(cli, tmp_path):
    cli(f"evaluate {SHIPPED_POLICY} --slopes 3 --per-slope 2 --steps 30 --threads 2 --out e.csv")
    r = saunter.evaluate(str(SHIPPED_POLICY), slopes=3, per_slope=2, steps=30, threads=2)
    assert_table_equals_csv(r.cases, tmp_path / "e.csv")
    # A saunter.Policy stands for its file.
    r2 = saunter.evaluate(saunter.Policy(SHIPPED_POLICY), slopes=3, per_slope=2, steps=30, threads=2)
    np.testing.assert_array_equal(r2.cases["steps_walked"], r.cases["steps_walked"])


def test_compare(cli, tmp_path):
    args = "--slope-min 0.06 --slope-max 0.1 --slopes 2 --basin-cells 6 --walk-steps 20 --effort-starts 2 --threads 2"
    cli(f"compare --controller passive --controller energy:k=2,ref=0.078 {args} --out cmp.csv")
    r = saunter.compare(controller=["passive", "energy:k=2,ref=0.078"], slope_min=0.06, slope_max=0.1, slopes=2,
                        basin_cells=6, walk_steps=20, effort_starts=2, threads=2)
    assert_table_equals_csv(r.rows, tmp_path / "cmp.csv")


def normalised_meta(path):
    m = json.loads(pathlib.Path(path).read_text())
    m.pop("command_line", None)  # "saunter basin ..." against "saunter.basin(...)"
    return m


def test_out_writes_the_cli_files(cli, tmp_path):
    cli("basin --init a --cells 12 --steps 20 --threads 1 --out b.csv")
    py = tmp_path / "py"
    r = saunter.basin(init="a", cells=12, steps=20, threads=1, out=py / "b.csv")
    assert r.written
    names = sorted(p.name for p in tmp_path.iterdir() if p.is_file())
    assert sorted(p.name for p in py.iterdir()) == names
    for n in names:
        if n.endswith(".meta.json"):
            assert normalised_meta(py / n) == normalised_meta(tmp_path / n), n
        else:
            assert (py / n).read_bytes() == (tmp_path / n).read_bytes(), n
    assert json.loads((py / "b.meta.json").read_text())["command_line"].startswith("saunter.basin(")


def test_no_out_writes_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = saunter.basin(init="a", cells=6, steps=10)
    assert not r.written
    assert list(tmp_path.iterdir()) == []
    with pytest.raises(ValueError, match="out"):
        r.write()
    # The report is the CLI's without "wrote ..." lines.
    assert "wrote" not in r.report() and "converged" in r.report()
    assert r.json()["counts"]["total"] == 36


def test_plot_draws_the_figure_of_a_job_file(tmp_path):
    import shutil

    if not shutil.which("gnuplot"):
        pytest.skip("gnuplot is not installed (Debian: gnuplot-nox)")
    saunter.bifurcation(slope_min=0.05, slope_max=0.15, slopes=6, transient=40, record=8, out=tmp_path / "o.csv")
    p = saunter.plot(tmp_path / "o.csv")
    assert p.written and p.kind and pathlib.Path(p.figure).exists() and pathlib.Path(p.script).exists()
    with pytest.raises(ValueError):
        saunter.plot(tmp_path / "missing.csv")
