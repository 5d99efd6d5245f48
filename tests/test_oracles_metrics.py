"""Closed-form oracles for every number the project reports (issue 12, item 1).

Each metric of :mod:`fsmc_gym.evaluation.metrics` is computed on signals built so that its value is known by
hand, and chosen so that a plausible wrong formula gives a different number: the RMSE over both axes
is ``sqrt(mean(ex^2 + ey^2))``, not the mean of the error norm (they differ when the norm varies);
the HF share is checked on a tone between the cut-off and twice the cut-off; the settle window's
first row and the reset row are given values that would show if they were counted.
"""

import math

import gymnasium as gym
import numpy as np
import pytest

import fsmc_gym  # noqa: F401  (registers the env)
from fsmc_gym.evaluation import run_episode
from fsmc_gym.evaluation.metrics import EpisodeRecord, episode_metrics, high_frequency_power_share
from fsmc_gym.sim.scenario import RewardConfig

DT = 1e-3


def record(e, u=None, saturated=None, reward=None, dt=DT):
    """An :class:`EpisodeRecord` with rows ``k = 0 .. n-1`` at ``t = k dt`` (row 0 is the reset)."""
    e = np.asarray(e, dtype=float)
    n = e.shape[0]
    zeros = np.zeros(n)
    u = np.zeros((n, 2)) if u is None else np.asarray(u, dtype=float)
    return EpisodeRecord(t=np.arange(n) * dt, q=np.zeros((n, 2)), x=e, x_ref=np.zeros((n, 2)),
                         torque=u, action=u / 1500.0, reward=zeros if reward is None else np.asarray(reward),
                         tracking=zeros, chattering=zeros,
                         saturated=np.zeros(n, bool) if saturated is None else np.asarray(saturated, bool),
                         terminated=False, termination_reason=None, predict_seconds=0.0)


# ------------------------------------------------------------------------------------ tracking
def test_rmse_per_axis_and_over_both_axes_where_the_norm_varies():
    """``ex = a`` on the first half of the window and 0 on the second, ``ey = b`` on the second half:
    rmse_x = a / sqrt 2, rmse_y = b / sqrt 2, rmse = sqrt((a^2 + b^2) / 2); the mean of the norm
    would be (a + b) / 2."""
    a, b, m, half = 3e-3, 1e-3, 200, 400
    e = np.full((m + 2 * half, 2), 0.05)  # before the window (t < m dt): large, must not count
    e[m:m + half] = (a, 0.0)
    e[m + half:] = (0.0, -b)
    met = episode_metrics(record(e), DT, settle_time=m * DT)
    assert met["rmse_x"] == pytest.approx(a / math.sqrt(2), rel=1e-12)
    assert met["rmse_y"] == pytest.approx(b / math.sqrt(2), rel=1e-12)
    assert met["rmse"] == pytest.approx(math.sqrt((a * a + b * b) / 2), rel=1e-12)
    assert abs(met["rmse"] - (a + b) / 2) > 1e-4  # the wrong formula is far off


def test_max_error_per_axis_and_of_the_norm():
    e = np.zeros((50, 2))
    e[10] = (-3e-3, 0.0)  # |ex| largest, negative
    e[20] = (0.0, 2e-3)
    e[30] = (2.5e-3, -3.5e-3)  # the largest norm, but neither axis' largest
    e[3] = (0.1, 0.1)  # before the settle window
    met = episode_metrics(record(e), DT, settle_time=5 * DT)
    assert met["max_abs_error_x"] == 3e-3
    assert met["max_abs_error_y"] == 3.5e-3
    assert met["max_abs_error"] == pytest.approx(math.hypot(2.5e-3, 3.5e-3), rel=1e-14)


def test_the_settle_window_starts_at_the_settle_time_inclusive():
    """The row at ``t == settle_time`` is in the window; the row before it is not."""
    m = 100
    e = np.zeros((300, 2))
    e[m] = (4e-3, 0.0)
    e[m - 1] = (0.0, 9e-3)
    met = episode_metrics(record(e), DT, settle_time=m * DT)
    assert met["max_abs_error_x"] == 4e-3 and met["max_abs_error_y"] == 0.0


def test_settling_time_is_the_first_time_after_which_the_error_stays_in_the_band():
    band = 1e-3
    e = np.zeros((500, 2))
    e[1:200] = (0.0, 2e-3)
    e[150] = (0.0, 0.0)  # a dip into the band is not settling
    e[300] = (0.0, -1e-3)  # |e| == band exactly: still outside (stays *below* the band)
    met = episode_metrics(record(e), DT, settle_time=0.0, settle_band=band)
    assert met["settling_time"] == pytest.approx(301 * DT, rel=1e-12)
    e[300] = 0.0
    assert episode_metrics(record(e), DT, settle_time=0.0, settle_band=band)["settling_time"] == pytest.approx(200 * DT)
    # inside from the first step on: the first step's time; outside at the last row: never (inf)
    assert episode_metrics(record(np.zeros((20, 2))), DT, 0.0, settle_band=band)["settling_time"] == DT
    e[-1] = (0.0, 2e-3)
    assert episode_metrics(record(e), DT, 0.0, settle_band=band)["settling_time"] == math.inf
    # the reset row (k = 0) is not part of the episode: an error there is not "outside"
    e = np.zeros((20, 2))
    e[0] = (1.0, 1.0)
    assert episode_metrics(record(e), DT, 0.0, settle_band=band)["settling_time"] == DT


# ------------------------------------------------------------------------------------ chattering
def test_tv_rate_of_a_ramp_and_of_a_square_wave():
    """TV rate = sum |du| / span: a ramp of slope c gives c; +-A every step gives 2 A / dt."""
    n, c, amp = 1001, 37.0, 5.0
    t = np.arange(n) * DT
    u = np.stack([c * t, np.where(np.arange(n) % 2, amp, -amp)], -1)
    u[0] = 0.0  # the reset row: no torque yet
    met = episode_metrics(record(np.zeros((n, 2)), u), DT, settle_time=0.5)
    assert met["torque_tv_rate_1"] == pytest.approx(c, rel=1e-9)
    assert met["torque_tv_rate_2"] == pytest.approx(2 * amp / DT, rel=1e-12)
    assert met["peak_torque_1"] == pytest.approx(c * (n - 1) * DT) and met["peak_torque_2"] == amp


def test_the_reset_row_is_not_in_the_window():
    """With no settle window (settle_time 0) the reset's zero torque before a constant torque is no jump."""
    u = np.full((101, 2), (5.0, -7.0))
    u[0] = 0.0
    e = np.zeros((101, 2))
    e[0] = (1.0, 1.0)
    met = episode_metrics(record(e, u), DT, settle_time=0.0)
    assert met["torque_tv_rate_1"] == 0.0 and met["torque_tv_rate_2"] == 0.0
    assert met["max_abs_error_x"] == 0.0 and met["rmse"] == 0.0


HF_TONES = ((3.0, 2.0), (15.0, 1.0), (40.0, 0.5))  # (Hz, amplitude): below fc, between fc and 2 fc, above 2 fc


def hf_signal(t, dc=7.0):
    return dc + sum(a * np.sin(2 * np.pi * f * t + 0.3 * f) for f, a in HF_TONES)


def test_hf_share_of_a_sum_of_sinusoids_is_the_power_above_the_cutoff():
    """Whole periods of each tone: the periodogram splits the power exactly, ``A^2 / 2`` per tone;
    the DC offset is removed. With ``fc = 10`` Hz, 15 Hz and 40 Hz count, 3 Hz does not."""
    t = np.arange(2000) * DT
    share = high_frequency_power_share(hf_signal(t), DT, 10.0)
    assert share == pytest.approx((1.0 + 0.25) / (4.0 + 1.0 + 0.25), rel=1e-9)
    assert high_frequency_power_share(hf_signal(t), DT, 20.0) == pytest.approx(0.25 / 5.25, rel=1e-9)
    assert high_frequency_power_share(hf_signal(t), DT, 50.0) == pytest.approx(0.0, abs=1e-12)


def test_hf_share_counts_only_frequencies_strictly_above_the_cutoff():
    t = np.arange(1000) * DT
    at_cutoff = np.sin(2 * np.pi * 10.0 * t) + np.sin(2 * np.pi * 30.0 * t)
    assert high_frequency_power_share(at_cutoff, DT, 10.0) == pytest.approx(0.5, rel=1e-9)


def test_hf_share_of_degenerate_signals():
    assert high_frequency_power_share(np.full(100, 3.0), DT, 10.0) == 0.0  # no power at all
    assert math.isnan(high_frequency_power_share(np.ones(3), DT, 10.0))  # too short for a spectrum
    assert high_frequency_power_share(np.array([0.0, 1.0, 0.0, 1.0]), DT, 10.0) == pytest.approx(1.0)


def test_hf_share_through_the_episode_metrics_with_the_cutoff_given():
    """The window (1 s after a 0.5 s settle) holds whole periods; joint 2 carries only the 3 Hz tone."""
    m, n = 500, 1000
    t = np.arange(m + n) * DT
    u = np.stack([hf_signal(t), 2.0 * np.sin(2 * np.pi * 3.0 * t)], -1)
    u[:m] = 1e3  # before the window: would dominate any spectrum that included it
    met = episode_metrics(record(np.zeros((m + n, 2)), u), DT, settle_time=m * DT, cutoff_hz=10.0)
    assert met["hf_power_share_1"] == pytest.approx(1.25 / 5.25, rel=1e-9)
    assert met["hf_power_share_2"] == pytest.approx(0.0, abs=1e-12)
    met = episode_metrics(record(np.zeros((m + n, 2)), u), DT, settle_time=m * DT, cutoff_hz=20.0)
    assert met["hf_power_share_1"] == pytest.approx(0.25 / 5.25, rel=1e-9)


def test_hf_share_uses_the_records_time_step():
    """The same samples at half the step: every tone's frequency doubles (3 -> 6, 15 -> 30 Hz)."""
    t = np.arange(2000) * DT
    sig = hf_signal(t)
    assert high_frequency_power_share(sig, DT / 2, 25.0) == pytest.approx(1.25 / 5.25, rel=1e-9)


# ------------------------------------------------------------------------------------ actuation, return
def test_saturated_share_over_the_window():
    n = 1001
    sat = np.zeros(n, bool)
    sat[:400] = True  # before the window, and row 0
    sat[700:] = True  # 301 of the window's 501 rows
    met = episode_metrics(record(np.zeros((n, 2)), saturated=sat), DT, settle_time=0.5)
    assert met["saturated_share"] == pytest.approx(301 / 501, rel=1e-12)


def test_episode_return_sums_the_rewards_of_every_step_but_not_the_reset_row():
    reward = np.arange(11, dtype=float)
    reward[0] = 100.0
    met = episode_metrics(record(np.zeros((11, 2)), reward=reward), DT, settle_time=1.0)  # no window at all
    assert met["episode_return"] == 55.0
    assert met["episode_length"] == 10
    assert met["terminated"] is False and met["termination_reason"] is None
    assert math.isnan(met["rmse"])  # fewer than two rows in the window: the window's metrics are NaN (issue 26 item 8)


def test_reward_terms_closed_form():
    """The reward's terms (:func:`fsmc_gym.sim.functional.outcome`, from the scenario's reward config)."""
    from fsmc_gym.sim.episode import EpisodeRules
    from fsmc_gym.sim.functional import outcome
    from fsmc_gym.sim.scenario import Scenario

    rw = RewardConfig(tracking_weight=2.0, chattering_weight=0.5, error_scale=0.004, torque_rate_scale=8.0)
    cfg = EpisodeRules(Scenario(horizon=0.5, reward=rw)).config()
    _, tracking, chattering, total, _ = outcome(cfg, True, True, 0.5, 0.002, 4.0, 1)
    assert tracking == pytest.approx(math.exp(-0.5))
    assert chattering == pytest.approx(math.tanh(0.5))
    assert total == pytest.approx(2.0 * math.exp(-0.5) - 0.5 * math.tanh(0.5))
    totals = [outcome(cfg, True, True, 0.5, e, du, 1)[3] for e, du in ((0.0, 0.0), (0.004, 8.0))]
    assert np.allclose(totals, [2.0, 2.0 * math.exp(-1) - 0.5 * math.tanh(1.0)])


class _Constant:
    def __init__(self, action):
        self.action = np.asarray(action, dtype=np.float32)

    def predict(self, observation, state=None, episode_start=None, deterministic=False):
        return self.action, state


def test_env_return_and_saturated_share_from_a_run():
    """A constant action at the torque limit on joint 1: every step saturated; the return is the sum of
    the env's reward, recomputed here from the recorded error and the torque changes by the closed form."""
    env = gym.make("TaskSpaceTwoLink-v0", horizon=0.03, settle_time=0.0)
    rec = run_episode(_Constant([1.0, 0.1]), env, seed=0)
    rw = env.unwrapped.scenario.reward
    err = np.linalg.norm(rec.error[1:], axis=1)
    du = np.linalg.norm(np.diff(rec.torque, axis=0), axis=1)
    expected = rw.tracking_weight * np.exp(-err / rw.error_scale) - rw.chattering_weight * np.tanh(du / rw.torque_rate_scale)
    assert rec.metrics["episode_return"] == pytest.approx(expected.sum(), rel=1e-12)
    assert rec.metrics["saturated_share"] == 1.0
    rec = run_episode(_Constant([0.9, 0.1]), env, seed=0)
    assert rec.metrics["saturated_share"] == 0.0


def test_window_of_exactly_two_rows_has_metrics_and_fewer_has_nan():
    e = np.zeros((12, 2))
    e[10:] = (1e-3, 0.0)
    assert episode_metrics(record(e), DT, settle_time=10 * DT)["rmse_x"] == pytest.approx(1e-3)
    assert math.isnan(episode_metrics(record(e), DT, settle_time=11 * DT)["rmse_x"])  # every key, NaN (issue 26 item 8)


def test_defaults_cutoff_10_hz_and_settle_band_1_mm():
    """The documented defaults: a 10.5 Hz tone is above the default cut-off; 1.5 mm is outside the band."""
    t = np.arange(2001) * DT  # the window: rows 1 .. 2000, whole periods of both tones
    u = np.stack([np.sin(2 * np.pi * 10.5 * t), np.sin(2 * np.pi * 3.0 * t)], -1)
    e = np.zeros((2001, 2))
    e[:1000] = (1.5e-3, 0.0)
    met = episode_metrics(record(e, u), DT, settle_time=0.0)
    assert met["hf_power_share_1"] == pytest.approx(1.0, abs=1e-9) and met["hf_power_share_2"] < 1e-9
    assert met["settling_time"] == pytest.approx(1000 * DT)


def test_terminated_flag_and_predict_time_per_step():
    rec = record(np.zeros((11, 2)))
    rec.terminated, rec.termination_reason, rec.predict_seconds = True, "left_workspace", 0.5
    met = episode_metrics(rec, DT, settle_time=0.0)
    assert met["terminated"] is True and met["termination_reason"] == "left_workspace"
    assert met["predict_us"] == pytest.approx(0.5e6 / 10)


def test_settling_on_the_last_step():
    e = np.zeros((20, 2))
    e[:18] = (0.0, 5e-3)  # outside up to row 17, inside at rows 18 and 19
    assert episode_metrics(record(e), DT, 0.0)["settling_time"] == pytest.approx(18 * DT)
    e[18] = (0.0, 5e-3)
    assert episode_metrics(record(e), DT, 0.0)["settling_time"] == pytest.approx(19 * DT)


def test_hf_share_of_a_weak_signal_is_scale_free():
    t = np.arange(2000) * DT
    assert high_frequency_power_share(1e-4 * hf_signal(t), DT, 10.0) == pytest.approx(1.25 / 5.25, rel=1e-9)


def test_run_episode_records_every_array():
    env = gym.make("TaskSpaceTwoLink-v0", horizon=0.04, settle_time=0.0)
    rec = run_episode(_Constant([1.0, 0.1]), env, seed=0, cutoff_hz=10.0)
    n = rec.t.size
    assert n == 41 and rec.q.shape == rec.x.shape == rec.action.shape == (n, 2)
    assert np.all(rec.action[1:] == np.float32([1.0, 0.1])) and np.all(rec.action[0] == 0)
    assert rec.tracking.shape == rec.chattering.shape == (n,) and np.all(rec.tracking[1:] > 0)
    assert rec.chattering[1] > 0 and np.all(rec.chattering[2:] == 0)  # the torque jumps once, at the first step
    assert not rec.saturated[0] and rec.saturated[1:].all()
    assert rec.terminated is False and rec.termination_reason is None


# ------------------------------------------------------------------------------------ added for mutation testing
def test_hf_torque_rms_is_the_norm_over_both_joints():
    """Joint 1 carries a 40 Hz tone of amplitude a, joint 2 one of amplitude b, both well above the
    10 Hz cut-off: hf_1 = a / sqrt 2, hf_2 = b / sqrt 2 (to 0.3 %: the edges of a 2 s window), and the
    board's measure is exactly their norm."""
    a, b, n = 3.0, 4.0, 2001
    t = np.arange(n) * DT
    u = np.stack([a * np.sin(2 * np.pi * 40.0 * t), b * np.sin(2 * np.pi * 40.0 * t)], -1)
    met = episode_metrics(record(np.zeros((n, 2)), u), DT, settle_time=0.0, cutoff_hz=10.0)
    assert met["hf_torque_rms_1"] == pytest.approx(a / math.sqrt(2), rel=3e-3)
    assert met["hf_torque_rms_2"] == pytest.approx(b / math.sqrt(2), rel=3e-3)
    assert met["hf_torque_rms"] == pytest.approx(math.hypot(met["hf_torque_rms_1"], met["hf_torque_rms_2"]), rel=1e-12)
    assert met["hf_torque_rms_2"] == pytest.approx(met["hf_torque_rms_1"] * b / a, rel=1e-9)  # linear in the signal


def test_predict_time_of_a_one_step_episode():
    """One step (rows 0 and 1): the whole predict time is that step's."""
    rec = record(np.zeros((2, 2)))
    rec.predict_seconds = 2e-4
    assert episode_metrics(rec, DT, settle_time=0.0)["predict_us"] == pytest.approx(200.0)


def steps_of(n, u):
    """Per-step arrays as :func:`fsmc_gym.evaluation.run_episode` collects them (lists, row 0 the reset)."""
    t = np.arange(n) * DT
    zeros2 = [np.zeros(2)] * n
    return {"t": list(t), "q": zeros2, "x": zeros2, "x_ref": zeros2, "torque": list(u), "action": list(u / 10.0),
            "reward": [0.0] * n, "tracking": [0.0] * n, "chattering": [0.0] * n}


def test_record_episode_keeps_the_end_the_reason_and_the_cutoff():
    """record_episode passes the episode's end, its reason and the cut-off through: a 15 Hz tone
    counts above fc = 10 Hz and not above fc = 20 Hz; a command at the limit (|action| = 1, joint 2's
    10 N m here) is saturated."""
    from fsmc_gym.evaluation.metrics import record_episode

    n = 1001  # the window, rows 1 .. 1000 after settle_time 0: whole periods of 15 Hz
    t = np.arange(n) * DT
    u = np.stack([np.sin(2 * np.pi * 15.0 * t), np.full(n, 10.0)], -1)
    u[0] = 0.0
    rec = record_episode(steps_of(n, u), True, "left_workspace", 0.1, DT, 0.0, 20.0)
    assert rec.terminated is True and rec.termination_reason == "left_workspace"
    assert rec.metrics["terminated"] is True and rec.metrics["termination_reason"] == "left_workspace"
    assert rec.metrics["hf_power_share_1"] == pytest.approx(0.0, abs=1e-9)
    assert rec.metrics["saturated_share"] == 1.0 and not rec.saturated[0]  # row 0: the reset, never saturated
    rec = record_episode(steps_of(n, u), False, None, 0.1, DT, 0.0, 10.0)
    assert rec.metrics["hf_power_share_1"] == pytest.approx(1.0, abs=1e-9)
    assert rec.terminated is False and rec.metrics["terminated"] is False


def test_require_metric_window_names_the_scenario_by_default():
    from fsmc_gym.evaluation.metrics import require_metric_window

    with pytest.raises(ValueError, match=r"^the scenario: horizon 2 s .*settle_time 2 s"):
        require_metric_window(2.0, 2.0)


def test_per_axis_metrics_of_the_registry():
    """The per-axis entries: ``name_k``, the label with its key, the description naming the axis or
    the joint, the unit and the display unit given to every entry (``_axes`` builds them at import,
    so it is called here as well as read from the registry)."""
    from fsmc_gym.evaluation.metrics import METRICS, Metric, _axes

    built = _axes("rmse", "m", "RMSE e_{}", "root mean square", "xy", display="mm")
    assert built == [Metric("rmse_x", "m", "RMSE e_x", "root mean square (axis x)", display="mm"),
                     Metric("rmse_y", "m", "RMSE e_y", "root mean square (axis y)", display="mm")]
    built = _axes("peak_torque", "N m", "peak u{}", "max of |u|", "12", lower_is_better=None)
    assert built == [Metric("peak_torque_1", "N m", "peak u1", "max of |u| (joint 1)", lower_is_better=None),
                     Metric("peak_torque_2", "N m", "peak u2", "max of |u| (joint 2)", lower_is_better=None)]
    assert METRICS["rmse_y"].display_unit == "mm" and METRICS["rmse_y"].scale() == 1e3
    assert METRICS["hf_torque_rms_2"].description.endswith("(joint 2)") and METRICS["hf_torque_rms_2"].unit == "N m"


def test_metric_column_scale_header_and_digits():
    """A column shows the value in the display unit (m -> mm: x 1e3) under ``label [unit]``; a given
    header and digits replace the defaults (4 significant digits)."""
    from fsmc_gym.evaluation.metrics import METRICS

    col = METRICS["rmse"].column()
    assert (col.key, col.header, col.scale, col.digits) == ("rmse", "RMSE [mm]", 1e3, 4)
    col = METRICS["rmse"].column("µm")
    assert (col.header, col.scale) == ("RMSE [µm]", 1e6)
    col = METRICS["rmse"].column("µm", header="e", digits=2)
    assert (col.key, col.header, col.scale, col.digits) == ("rmse", "e", 1e6, 2)
    assert METRICS["saturated_share"].column().header == "saturated"


def test_a_clipped_command_behind_a_lag_is_saturated_though_the_applied_torque_never_reaches_the_limit():
    """The saturated share counts the steps whose command the env clipped (|action| >= 1). Behind the
    3 ms torque lag the applied torque only approaches the limit, ``u = u_max (1 - exp(-t / lag))``,
    so a share read off the torque was 0 on every scenario with a lag (issue 24: 0 in every cell)."""
    import gymnasium as gym

    from fsmc_gym.evaluation import run_episode

    class Push:
        def predict(self, obs, state=None, episode_start=None, deterministic=True):
            return np.array([2.0, 0.5]), state  # joint 1 beyond its limit, joint 2 inside it

    env = gym.make("TaskSpaceTwoLink-v0", horizon=0.05, settle_time=0.0, actuators={"lag": 0.003},
                   termination={"max_error": 10.0})
    rec = run_episode(Push(), env, seed=0)
    assert np.max(np.abs(rec.torque[:, 0])) < 1500.0  # the lag: the applied torque stays below the limit
    assert rec.metrics["saturated_share"] == 1.0 and rec.saturated[1:].all()
