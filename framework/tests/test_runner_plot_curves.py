"""What a learning-curve figure shows: rolling means, a band over seeds, rates, groups."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from matplotlib.collections import PolyCollection  # noqa: E402

from ethogram.runner.plot import (  # noqa: E402
    curve_figure,
    default_window,
    is_binary,
    mean_band,
    rolling_mean,
    trial_label,
)


def _rows(seeds, trials, value):
    return [{"seed": s, "trial": t, "events.delivered": value(s, t),
             "reward.a": float(t), "reward.b": 1.0} for s in seeds for t in range(trials)]


def test_rolling_mean_is_trailing_and_skips_gaps():
    assert rolling_mean([0, 1, 1, 0], 2).tolist() == [0.0, 0.5, 1.0, 0.5]
    assert rolling_mean([1, np.nan, 3], 3).tolist() == [1.0, 1.0, 2.0]


def test_band_is_the_t_interval_of_the_mean_and_absent_for_one_seed():
    curves = np.array([[0.0, 1.0], [1.0, 1.0], [2.0, 1.0]])
    mean, half = mean_band(curves)
    assert mean.tolist() == [1.0, 1.0]
    assert half[0] == pytest.approx(4.303 * 1.0 / np.sqrt(3)) and half[1] == 0.0
    assert mean_band(curves[:1])[1] is None


def test_binary_metric_is_a_rate_with_a_band_and_the_window_in_the_title():
    rows = _rows(range(3), 20, lambda s, t: int((s + t) % 3 == 0))
    assert is_binary(rows, "events.delivered")
    fig = curve_figure({"": (rows, "events.delivered")}, window=5,
                       ylabel="rate of trials with delivered", xlabel="trial (one episode)")
    ax = fig.axes[0]
    bands = [c for c in ax.collections if isinstance(c, PolyCollection)]
    assert len(bands) == 1
    assert len(ax.lines) == 3 + 1  # each seed thin, the mean thick
    assert "rolling mean over 5 trials" in ax.get_title()
    assert ax.get_ylabel() == "rate of trials with delivered"
    mean = ax.lines[-1].get_ydata()
    assert 0.0 <= float(np.nanmin(mean)) and float(np.nanmax(mean)) <= 1.0
    band = bands[0].get_paths()[0].vertices[:, 1]
    assert band.min() >= 0.0 and band.max() <= 1.0  # a rate's band stays a rate


def test_one_seed_has_no_band_and_the_figure_says_so():
    rows = _rows([0], 10, lambda s, t: t % 2)
    fig = curve_figure({"": (rows, "events.delivered")}, window=2, ylabel="rate")
    assert not [c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]
    assert any("one seed: no band" in t.get_text() for t in fig.texts)


def test_per_group_figure_has_a_line_and_band_per_group():
    rows = _rows(range(2), 6, lambda s, t: 0)
    fig = curve_figure({"a": (rows, "reward.a"), "b": (rows, "reward.b")}, window=1,
                       ylabel="reward (per robot group)")
    labels = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert labels[0].startswith("a (2 seeds)") and any(x.startswith("b (2 seeds)") for x in labels)
    assert len([c for c in fig.axes[0].collections if isinstance(c, PolyCollection)]) == 2


def test_x_axis_says_what_a_trial_is():
    meta = {"max_cycles": 2000, "resolved": {"scene": {"type": "foraging"},
                                              "robots": {"p": {"control_period": 0.1}}}}
    assert trial_label(meta) == ("trial (one episode of scene 'foraging': until the scene "
                                 "ends it or 2000 control cycles = 200 s)")
    assert default_window(60) == 6 and default_window(25) == 5 and default_window(3) == 3
    assert default_window(5000) == 50
