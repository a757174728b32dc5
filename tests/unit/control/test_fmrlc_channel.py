"""One FMRLC learning channel: its parts one by one, then learning on a known plant."""

import math

import numpy as np
import pytest

from quadmanip_control.learning import (AutoTuner, FmrlcError, FuzzyController, InverseModel,
                                             KnowledgeBaseModifier, LearningChannel, ReferenceModel)
from quadmanip_control.fuzzy import TriangularPartition, cog_of_sum

PART = TriangularPartition.uniform(11, -1.0, 1.0)
T = 0.002  # s, controller period


def fired(active_e, active_c):
    return {(i, j) for i, _ in active_e for j, _ in active_c}


# --- fuzzy controller ---------------------------------------------------------------------

def test_controller_is_cog_of_the_fired_rules_with_clipped_areas():
    fc = FuzzyController(g_e=2.0, g_c=0.5, g_u=3.0, partition=PART)
    rng = np.random.default_rng(1)
    fc.rule_base = rng.uniform(-1.0, 1.0, (11, 11))
    for e, c in [(0.13, -0.7), (0.05, 0.05), (-0.6, 3.0), (0.4, 0.2)]:
        u, ae, ac = fc.output(e, c)
        assert len(fired(ae, ac)) <= 4
        centers, levels = [], []
        for i, mu_e in ae:
            for j, mu_c in ac:
                centers.append(fc.centers[i][j])
                levels.append(min(mu_e, mu_c))
        expected = 3.0 * cog_of_sum(centers, [0.2] * len(centers), levels)
        assert u == pytest.approx(expected, rel=1e-12, abs=1e-15)


def test_controller_starts_at_zero_and_rejects_a_bad_rule_base():
    fc = FuzzyController(1.0, 1.0, 10.0, PART)
    assert fc.output(0.37, -0.2)[0] == 0.0
    with pytest.raises(FmrlcError, match="shape"):
        fc.rule_base = np.zeros((11, 10))
    bad = np.zeros((11, 11))
    bad[3, 4] = np.nan
    with pytest.raises(FmrlcError, match="finite"):
        fc.rule_base = bad


# --- reference model, eq. (19) --------------------------------------------------------------

def test_reference_model_is_the_bilinear_first_order_lag():
    tau = 0.1
    model = ReferenceModel(tau, T)
    assert model.update(0.0) == 0.0  # starts at rest on its first reference
    a, b = (2 * tau - T) / (2 * tau + T), T / (2 * tau + T)
    y, r_prev = 0.0, 0.0
    for _ in range(200):
        y = a * y + b * (1.0 + r_prev)
        r_prev = 1.0
        assert model.update(1.0) == pytest.approx(y, rel=1e-12)
    # after one time constant the lag is at 1 - 1/e, as the continuous model, up to the
    # bilinear transform's half-sample delay (the step enters as (r(k) + r(k-1))/2)
    steps = int(round(tau / T))
    fresh = ReferenceModel(tau, T)
    fresh.update(0.0)
    for _ in range(steps):
        out = fresh.update(1.0)
    assert out == pytest.approx(1.0 - math.exp(-(steps - 0.5) * T / tau), abs=1e-4)


def test_reference_model_time_constant_below_half_a_period_is_raised_not_ringing():
    model = ReferenceModel(0.0002, T)  # tau_c < T/2: the bilinear pole would be negative
    assert model.effective_tau_c == pytest.approx(T / 2)
    assert model.a == pytest.approx(0.0)
    model.update(0.0)
    outputs = [model.update(1.0) for _ in range(4)]
    assert outputs == pytest.approx([0.5, 1.0, 1.0, 1.0])  # monotone: half a sample late
    table_ii = ReferenceModel(0.001, T)  # Table II phi, theta: exactly T/2 here
    assert table_ii.effective_tau_c == 0.001 and table_ii.a == pytest.approx(0.0)
    with pytest.raises(FmrlcError, match="tau_c"):
        ReferenceModel(0.0, T)


# --- inverse model --------------------------------------------------------------------------

def test_inverse_model_rule_table_and_sign():
    inv = InverseModel(1.0, 1.0, 0.5, PART)
    table = np.array(inv.centers)
    assert table[5, 5] == 0.0 and table[10, 10] == 1.0 and table[0, 0] == -1.0
    assert table[7, 6] == pytest.approx(0.6)  # (i + j)/5 with i = 2, j = 1
    assert table[10, 3] == pytest.approx(0.6)  # i = 5, j = -2
    assert table[10, 8] == 1.0  # (5 + 3)/5 saturates at 1
    assert np.allclose(table, table.T) and np.allclose(table, -table[::-1, ::-1])
    assert inv.output(0.3, 0.0) > 0.0  # y below y_m asks for more u
    assert inv.output(-0.3, -0.1) == pytest.approx(-inv.output(0.3, 0.1))
    assert inv.output(5.0, 5.0) == pytest.approx(0.5)  # saturates at g_p
    assert inv.output(0.0, 0.0) == 0.0


# --- knowledge-base modifier ----------------------------------------------------------------

@pytest.mark.parametrize("d", [1, 3])
def test_modifier_moves_only_the_rules_fired_d_steps_ago_by_p_over_g_u(d):
    g_u, g_p = 4.0, 0.2
    fc = FuzzyController(1.0, 1.0, g_u, PART)
    kbm = KnowledgeBaseModifier(fc, d, 0.01, g_p)
    inputs = [(0.13, -0.55), (-0.71, 0.9), (0.4, 0.4), (0.05, -0.02), (0.9, -0.3), (-0.2, 0.0)]
    fired_at = []
    for k, (e, c) in enumerate(inputs):
        before = fc.rule_base
        _, ae, ac = fc.output(e, c)
        p = 0.1 * (k + 1)
        applied = kbm.modify(p)
        assert applied == p
        kbm.remember(ae, ac)
        fired_at.append(fired(ae, ac))
        change = fc.rule_base - before
        moved = {tuple(ix) for ix in np.argwhere(change != 0.0)}
        if k < d:
            assert moved == set()
        else:
            assert moved == fired_at[k - d]
            for i, j in moved:
                assert change[i, j] == pytest.approx(p / g_u, rel=1e-12)


def test_modifier_dead_band_is_one_percent_of_g_p():
    fc = FuzzyController(1.0, 1.0, 2.0, PART)
    kbm = KnowledgeBaseModifier(fc, 1, 0.01, 0.5)
    kbm.remember(*fc.output(0.1, 0.1)[1:])
    assert kbm.modify(0.0049) == 0.0 and kbm.modify(-0.0049) == 0.0
    assert not fc.rule_base.any()
    assert kbm.modify(0.0051) == 0.0051
    assert fc.rule_base.max() == pytest.approx(0.0051 / 2.0)
    with pytest.raises(FmrlcError, match="d:"):
        KnowledgeBaseModifier(fc, 0, 0.01, 0.5)


# --- auto-tuning, eq. (20) ------------------------------------------------------------------

def test_auto_tuner_uses_the_maximum_of_the_last_window_and_its_floor():
    fc = FuzzyController(0.2, 0.1, 1.0, PART)
    tuner = AutoTuner(fc, window_s=0.05, period_s=T, e_floor=0.01, c_floor=0.1)
    assert tuner.window_steps == 25
    for k in range(24):  # gains hold until the block of T_a seconds is complete
        tuner.observe(0.5 if k == 3 else 0.1, -2.0 if k == 10 else 0.3)
        assert (fc.g_e, fc.g_c) == (0.2, 0.1)
    tuner.observe(0.2, 0.3)
    assert fc.g_e == pytest.approx(1 / 0.5) and fc.g_c == pytest.approx(1 / 2.0)
    for _ in range(25):  # the next window forgets the old maxima
        tuner.observe(-0.25, 0.4)
    assert fc.g_e == pytest.approx(4.0) and fc.g_c == pytest.approx(2.5)
    for _ in range(25):  # vanishing inputs: gains stop at 1/floor instead of blowing up
        tuner.observe(1e-9, 0.0)
    assert fc.g_e == pytest.approx(100.0) and fc.g_c == pytest.approx(10.0)
    tuner.reset()
    assert (fc.g_e, fc.g_c) == (0.2, 0.1)
    off = AutoTuner(fc, 0.05, T, 0.01, 0.1, enabled=False)
    for _ in range(100):
        off.observe(3.0, 3.0)
    assert (fc.g_e, fc.g_c) == (0.2, 0.1)


# --- the whole channel on a known plant -----------------------------------------------------

def simulate_first_order(channel, periods=4, half_period_s=5.0, gain=1.0, tau_p=0.5):
    """Plant y' = (-y + gain*u)/tau_p under a square-wave reference; mean |y_m - y| per period."""
    y, errors = 0.0, []
    steps = int(round(2 * half_period_s / T))
    for k in range(periods * steps):
        r = 1.0 if (k * T) % (2 * half_period_s) < half_period_s else -1.0
        u = channel.update(r, y)
        y += T * (-y + gain * u) / tau_p  # explicit Euler: T << tau_p
        errors.append(abs(channel.y_e))
    return [float(np.mean(errors[i * steps:(i + 1) * steps])) for i in range(periods)]


@pytest.mark.parametrize("auto_tune", [False, True])
def test_learning_drives_the_reference_model_error_down(auto_tune):
    channel = LearningChannel("y", T, g_e=1.0, g_c=0.1, g_u=2.0, g_ye=1.0, g_yc=0.1, g_p=0.2,
                              tau_c=0.2, T_a=0.05, e_floor=0.01, c_floor=0.1, auto_tune=auto_tune)
    errors = simulate_first_order(channel)
    assert errors[0] > 0.02  # the zero rule base starts far from the model
    assert errors[-1] < 0.3 * errors[0]
    assert errors[-1] <= errors[1] * 1.05
    frozen = LearningChannel("y", T, g_e=1.0, g_c=0.1, g_u=2.0, g_ye=1.0, g_yc=0.1, g_p=0.2,
                             tau_c=0.2, T_a=0.05, e_floor=0.01, c_floor=0.1, auto_tune=auto_tune)
    frozen.learning = False
    assert simulate_first_order(frozen, periods=1)[0] > 0.3  # without learning u stays 0


def test_channel_rejects_bad_parameters_by_name():
    good = dict(g_e=1.0, g_c=0.1, g_u=2.0, g_ye=1.0, g_yc=0.1, g_p=0.2, tau_c=0.2, T_a=0.05,
                e_floor=0.01, c_floor=0.1)
    with pytest.raises(FmrlcError, match="Z.g_p"):
        LearningChannel("Z", T, **{**good, "g_p": -1.0})
    with pytest.raises(FmrlcError, match="T_a"):
        LearningChannel("Z", T, **{**good, "T_a": 0.0})
    with pytest.raises(FmrlcError, match="e_floor"):
        LearningChannel("Z", T, **{**good, "e_floor": 0.0})


def test_yaw_channel_takes_the_short_way_round():
    channel = LearningChannel("psi", T, g_e=1.0, g_c=0.1, g_u=2.0, g_ye=1.0, g_yc=0.1, g_p=0.2,
                              tau_c=0.01, T_a=0.05, e_floor=0.01, c_floor=0.1, wrap_angle=True)
    channel.update(math.pi - 0.05, -math.pi + 0.05)
    assert channel.e == pytest.approx(-0.1)


def test_modifier_keeps_centers_inside_the_output_universe_when_asked():
    fc = FuzzyController(1.0, 1.0, 2.0, PART)
    kbm = KnowledgeBaseModifier(fc, 1, 0.01, 0.5, center_limit=1.0)
    kbm.remember(*fc.output(0.0, 0.0)[1:])  # one rule fired: (5, 5)
    for _ in range(10):
        kbm.modify(0.5)  # 0.25 per step in normalised units
    assert fc.centers[5][5] == 1.0 and fc.rule_base.sum() == 1.0
    for _ in range(20):
        kbm.modify(-0.5)
    assert fc.centers[5][5] == -1.0
    unbounded = FuzzyController(1.0, 1.0, 2.0, PART)
    free = KnowledgeBaseModifier(unbounded, 1, 0.01, 0.5)
    free.remember(*unbounded.output(0.0, 0.0)[1:])
    for _ in range(10):
        free.modify(0.5)
    assert unbounded.centers[5][5] == pytest.approx(2.5)
    with pytest.raises(FmrlcError, match="center_limit"):
        KnowledgeBaseModifier(fc, 1, 0.01, 0.5, center_limit=0.0)
