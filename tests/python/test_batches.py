"""Batches (issue 30): a Policy of an N x d array gives N actions, StepMap.map takes an array of slopes
(one per start, or one start for every slope), and a 1-D section (the rimless wheel's) may be a
number. Each batch gives what the one-at-a-time calls give, bit for bit."""
import numpy as np
import pytest

import saunter
from conftest import SHIPPED_POLICY

A_START = [0.4, -1.6, 1.75]
RNG = np.random.default_rng(7)
STATES = np.array(A_START) + RNG.normal(0, 0.03, size=(40, 3))
SLOPES = RNG.uniform(0.03, 0.12, size=40)


def test_a_policy_of_n_states_gives_n_actions_as_one_at_a_time():
    pol = saunter.Policy(SHIPPED_POLICY)
    one_slope = pol(STATES, 0.078)
    per_row = pol(STATES, SLOPES)
    assert one_slope.shape == per_row.shape == (40,)
    assert one_slope.tolist() == [pol(s, 0.078) for s in STATES]
    assert per_row.tolist() == [pol(s, k) for s, k in zip(STATES, SLOPES)]
    assert pol(STATES[:0], 0.078).shape == (0,)
    assert isinstance(pol(A_START, 0.078), float)


def test_a_policy_batch_refuses_what_it_cannot_pair():
    pol = saunter.Policy(SHIPPED_POLICY)
    with pytest.raises(ValueError, match="^slope: 3 slopes for 40 states"):
        pol(STATES, SLOPES[:3])
    with pytest.raises(ValueError, match=r"^section: expected an N x 3 array, got N x 2"):
        pol(STATES[:, :2], 0.078)
    with pytest.raises(ValueError, match="^slope: one state takes one slope"):
        pol(A_START, SLOPES)
    bad = STATES.copy()
    bad[5, 1] = np.nan
    with pytest.raises(ValueError, match="^section: must be finite"):
        pol(bad, 0.078)


def same_as_steps(sm, batch, starts, slopes, controller="passive"):
    for i, (s, k) in enumerate(zip(starts, slopes)):
        r = sm.step(s, k, controller=controller)
        assert batch.walked[i] == r.walked
        if r.walked:
            assert batch.section[i].tolist() == r.section.tolist()
            assert batch.step_period[i] == r.step_period and batch.energy_loss[i] == r.energy_loss
            assert batch.step_length[i] == r.step_length and batch.work[i] == r.work
        else:
            assert np.isnan(batch.section[i]).all() and batch.fall_reason[i] == r.fall_reason


@pytest.mark.parametrize("controller", ["passive", "energy:k=2,ref=0.078"])
def test_map_over_an_array_of_slopes_is_step_at_each(controller):
    sm = saunter.StepMap("arc-foot")
    b = sm.map(STATES[:12], SLOPES[:12], controller=controller, threads=2)
    same_as_steps(sm, b, STATES[:12], SLOPES[:12], controller)
    # One start for every slope.
    g = sm.map(A_START, SLOPES[:8], controller=controller)
    assert g.section.shape == (8, 3)
    same_as_steps(sm, g, [A_START] * 8, SLOPES[:8], controller)


def test_map_with_slopes_refuses_what_it_cannot_pair():
    sm = saunter.StepMap("arc-foot")
    with pytest.raises(ValueError, match="^slope: 3 slopes for 5 starts"):
        sm.map(STATES[:5], SLOPES[:3])
    with pytest.raises(saunter.OptionError, match=r"^slope .*: must be finite with \|slope\| < pi/2"):
        sm.map(STATES[:2], [0.05, np.nan])
    with pytest.raises(saunter.OptionError, match="^slope: must be a number or a 1-D array of slopes, not a 2-D array"):
        sm.map(STATES[:2], np.zeros((2, 2)))


def test_a_rimless_wheel_takes_its_one_coordinate_as_a_number():
    m = saunter.Model("rimless")
    state, slope, _source = m.start()
    sm = saunter.StepMap(m)
    omega = float(state[0])
    r = sm.step(omega, slope)
    assert r.walked
    same = sm.step([omega], slope)
    assert r.section.tolist() == same.section.tolist()
    assert sm.jacobian(omega, slope).dP_ds.shape == (1, 1)
    w = sm.walk(omega, slope, steps=5)
    assert w.sections.shape == (6, 1)
    assert m.invalid_start(omega, slope) is None
    # N starts as N numbers, against one step at a time.
    starts = omega * np.linspace(0.9, 1.1, 6)
    b = sm.map(starts, slope)
    same_as_steps(sm, b, [[x] for x in starts], [slope] * 6)
    assert sm.map(omega, [slope, slope * 1.1]).section.shape == (2, 1)
    with pytest.raises(ValueError, match="^section: expected a sequence of 3 numbers, got one number$"):
        saunter.StepMap("arc-foot").step(0.4, 0.078)
    with pytest.raises(ValueError, match="^section: expected a sequence of 3 numbers, got a 2-D array$"):
        saunter.StepMap("arc-foot").step([A_START], 0.078)
