"""rliable's interquartile mean and stratified bootstrap, against hand computations."""

from __future__ import annotations

import numpy as np
import pytest

from fsmc_gym.experiments.rl_statistics import interquartile_mean, stratified_bootstrap_ci


def test_iqm_drops_a_quarter_at_each_end():
    # 8 scores: drop 2 at each end, mean of 3, 4, 5, 6
    assert interquartile_mean([[8, 1], [3, 7], [2, 6], [5, 4]]) == pytest.approx(4.5)
    # 10 scores: floor(2.5) = 2 dropped at each end -> mean of the middle six
    assert interquartile_mean(np.arange(10.0)) == pytest.approx(np.mean([2, 3, 4, 5, 6, 7]))
    # 3 scores: nothing dropped (floor(0.75) = 0)
    assert interquartile_mean([1.0, 2.0, 9.0]) == pytest.approx(4.0)


def test_iqm_ignores_outlying_runs():
    assert interquartile_mean([1.0, 2.0, 3.0, 1e9]) == pytest.approx(2.5)


def test_bootstrap_of_two_runs_on_one_task_spans_them():
    """Resamples of {a, b}: (a, a), (a, b), (b, a), (b, b), so the aggregate (the plain mean: two
    scores drop nothing) is a, (a + b)/2 or b with probabilities 1/4, 1/2, 1/4: the 95 % percentile
    interval is [a, b]."""
    lo, hi = stratified_bootstrap_ci([[2.0], [6.0]], reps=4000, seed=1)
    assert (lo, hi) == (2.0, 6.0)
    lo, hi = stratified_bootstrap_ci([[2.0], [6.0]], reps=4000, confidence=0.4, seed=1)
    assert (lo, hi) == (4.0, 4.0)   # the middle 40 % is all (a + b) / 2


def test_bootstrap_is_stratified_by_task():
    """Task 1's runs all score 0 and task 2's all 10: a stratified resample always holds four of
    each, so the IQM is always mean(0, 0, 10, 10) = 5; a pooled resample would spread."""
    scores = np.array([[0.0, 10.0]] * 4)
    assert stratified_bootstrap_ci(scores, reps=500) == (5.0, 5.0)


def test_bootstrap_is_reproducible_and_covers_the_point_estimate():
    scores = np.random.default_rng(3).normal(size=(5, 6))
    a = stratified_bootstrap_ci(scores, reps=1000, seed=7)
    assert a == stratified_bootstrap_ci(scores, reps=1000, seed=7)
    assert a[0] < interquartile_mean(scores) < a[1]


def test_bad_input_is_named():
    with pytest.raises(ValueError, match="runs, tasks"):
        interquartile_mean([])
    with pytest.raises(ValueError, match="finite"):
        interquartile_mean([1.0, float("nan")])
    with pytest.raises(ValueError, match="reps"):
        stratified_bootstrap_ci([[1.0]], reps=0)
    with pytest.raises(ValueError, match="confidence"):
        stratified_bootstrap_ci([[1.0]], confidence=1.5)
