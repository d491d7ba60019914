"""train and learning_study from Python on tiny budgets: the policy and the curve come back, on_row
sees each learning-curve row on the calling thread, out= writes the CLI's files."""
import json
import threading

import numpy as np

import saunter

TINY = dict(budget="400-updates", eval_every=200, warmup=100, eval_slopes=2, eval_per_slope=2, threads=2)


def test_train_returns_its_policy_and_curve(tmp_path):
    rows, caller = [], threading.get_ident()
    r = saunter.train(**TINY, on_row=lambda row: rows.append((row, threading.get_ident())))
    assert r.complete and r.stop_reason
    np.testing.assert_array_equal(r.curve["updates"], [200, 400])
    assert [row["updates"] for row, _ in rows] == [200, 400] and all(t == caller for _, t in rows)
    pol = r.policy
    assert pol.model == "arc-foot" and pol.path is None
    assert abs(pol([0.4, -1.6, 1.75], 0.078)) <= pol.u_max
    assert set(r.scores) >= {"best_evaluation", "final_validation"}
    # Saved, the policy is a controller of the jobs like the shipped one.
    pol.save(tmp_path / "p.json")
    ev = saunter.evaluate(pol, slopes=2, per_slope=1, steps=20)
    assert ev.cases["label"].size == 4  # Table 3 a and b, and one start per slope


def test_train_with_out_writes_the_policy_and_curve(tmp_path):
    out = tmp_path / "policy.json"
    r = saunter.train(**TINY, out=out, log=tmp_path / "curve.csv")
    assert r.written and json.loads(out.read_text())["model"] == "arc-foot"
    assert (tmp_path / "curve.csv").read_text().startswith("wall_time,")
    assert r.policy.path == str(out)


def test_learning_study():
    s = saunter.learning_study(presets=["ddpg"], seeds=1, no_intervals=True, budget="200-updates", eval_every=200,
                               warmup=100, eval_slopes=2, eval_per_slope=1, threads=2)
    assert s.complete
    assert list(s.runs["preset"]) == ["ddpg"] and list(s.curves) == ["ddpg:1"]
    assert list(s.statistics["measure"])[:2] == ["updates_to_threshold", "steps_to_threshold"]


def test_learning_study_task_is_applied_before_the_keywords_beside_it(tmp_path):
    """task="rough" sets the ground and its threshold first; perturbation and threshold given before
    it in the call still hold. The final policy's MFPT comes back on rough ground."""
    s = saunter.learning_study(perturbation=0.3, threshold=1.0, task="rough", presets=["ddpg"], seeds=1,
                               no_intervals=True, budget="200-updates", eval_every=200, warmup=100, eval_slopes=2,
                               eval_per_slope=1, mfpt_walks=10, mfpt_steps=100, threads=2, out=tmp_path / "ls")
    p = json.loads((tmp_path / "ls" / "summary.meta.json").read_text())["parameters"]
    assert p["threshold"] == 1.0 and p["training"]["perturbation"] == 0.3 and p["training"]["task"] == "rough"
    assert p["training"]["terrain"]["spec"] == "normal:sd=0.05" and p["final_mfpt"]["walks"] == 10
    assert s.runs["final_mfpt_lo"][0] <= s.runs["final_mfpt"][0] <= s.runs["final_mfpt_hi"][0]
    assert "final_mfpt" in list(s.statistics["measure"])
    assert set(s.profiles["measure"]) == {"best_evaluation_success", "final_mfpt"}
    assert list(s.curve_statistics["updates"]) == [200] and list(s.curve_statistics["runs"]) == [1]


def test_learning_study_refuses_one_seed_with_intervals_and_few_resamples():
    for bad, name in ((dict(seeds=1), "seeds"), (dict(seeds=2, bootstrap=999), "bootstrap"),
                      (dict(seeds=2, statistic="mean"), "statistic")):
        try:
            saunter.learning_study(presets=["ddpg"], budget="200-updates", **bad)
        except ValueError as e:
            assert name in str(e) and "\n" not in str(e)
        else:
            raise AssertionError(bad)


def test_apex_lockstep_units_on_lanes_and_alone():
    """unit_lanes reaches the trainer: recorded in the run's parameters, a bad count is refused."""
    apex = dict(TINY, algo="apex", lockstep=True, budget="200-updates", eval_every=100)
    lanes = saunter.train(**apex)
    alone = saunter.train(**apex, unit_lanes=1)
    assert lanes.policy.training["parameters"]["unit_lanes"] == 0
    assert alone.policy.training["parameters"]["unit_lanes"] == 1
    try:
        saunter.train(**apex, unit_lanes=3)
    except ValueError as e:
        assert "unit_lanes" in str(e)
    else:
        raise AssertionError("unit_lanes=3 was accepted")
