"""Performance indices on synthetic signals with hand-computed answers."""

import math
import warnings

import numpy as np
import pytest

from auvsim.experiments.metrics import mae, rms, rmse, step_metrics, wrap_deg


def test_rms_rmse_mae_by_hand():
    y = np.array([3.0, -4.0, 0.0, 5.0])
    x = np.array([2.0, -4.0, 1.0, 3.0])
    assert rms(y) == pytest.approx(math.sqrt((9 + 16 + 0 + 25) / 4))
    assert rmse(y, x) == pytest.approx(math.sqrt((1 + 0 + 1 + 4) / 4))
    assert mae(y, x) == pytest.approx((1 + 0 + 1 + 2) / 4)


def test_rms_of_a_sine_over_whole_periods_is_amplitude_over_root_two():
    t = np.arange(0.0, 400.0, 0.1)
    y = 6.2204 * math.sqrt(2) * np.sin(2 * math.pi * t / 100.0)
    assert rms(y) == pytest.approx(6.2204, rel=1e-6)


def test_step_metrics_of_a_ramp_with_overshoot():
    """0 -> 30 deg: linear rise 0..33 over 0-11 s, back to 30 at 14 s, then flat."""
    t = np.arange(0.0, 40.0001, 0.01)
    y = np.interp(t, [0.0, 11.0, 14.0, 40.0], [0.0, 33.0, 30.0, 30.0])
    m = step_metrics(t, y, 0.0, 30.0, 0.0, final_window_s=5.0)
    assert m["overshoot_deg"] == pytest.approx(3.0, abs=1e-9)
    # 10 % (3 deg) at 1 s, 90 % (27 deg) at 9 s
    assert m["rising_time_s"] == pytest.approx(8.0, abs=1e-6)
    # band +-0.6 deg: y <= 30.6 from 11 + 2.4/3 * 3 = 13.4 s on
    assert m["adjusting_time_s"] == pytest.approx(13.4, abs=0.011)
    assert m["sse_deg"] == pytest.approx(0.0, abs=1e-12)


def test_step_metrics_downward_step_and_steady_error():
    t = np.arange(0.0, 20.0001, 0.1)
    y = np.where(t < 5.0, 60.0 - 8.0 * t, 21.0)  # reaches 21 (1 deg short of 20) at 4.875 s
    m = step_metrics(t, y, 60.0, 20.0, 0.0, final_window_s=5.0)
    assert m["overshoot_deg"] == 0.0
    assert m["sse_deg"] == pytest.approx(1.0)
    assert math.isnan(m["adjusting_time_s"])  # 1 deg off > 2 % of 40 deg = 0.8 deg: never settles
    assert m["rising_time_s"] == pytest.approx(32.0 / 8.0, abs=1e-9)


def test_step_metrics_rejects_zero_step():
    with pytest.raises(ValueError, match="zero size"):
        step_metrics(np.arange(3.0), np.zeros(3), 1.0, 1.0, 0.0)


def test_step_across_north_is_the_short_way_round():
    """350 -> 10 deg is a 20 deg step: the heading peaks at 10.12 deg (0.12 deg overshoot)."""
    t = np.arange(0.0, 30.0001, 0.1)
    unwrapped = np.interp(t, [0.0, 10.0, 12.0, 20.0, 30.0], [350.0, 370.12, 370.0, 370.0, 370.0])
    for y in (unwrapped, unwrapped % 360.0):  # recorded unwrapped or wrapped
        m = step_metrics(t, y, 350.0, 10.0, 0.0, final_window_s=5.0)
        assert m["overshoot_deg"] == pytest.approx(0.12, abs=1e-9)
        # 10 % (2 deg) at 2/20.12 * 10 s, 90 % (18 deg) at 18/20.12 * 10 s
        assert m["rising_time_s"] == pytest.approx(16.0 / 20.12 * 10.0, abs=1e-6)
        # band 0.4 deg: y >= 369.6 from 19.6/20.12 * 10 = 9.74 s, first sample 9.8 s (the peak
        # is 0.12 deg over, inside)
        assert m["adjusting_time_s"] == pytest.approx(9.8, abs=1e-9)
        assert m["sse_deg"] == pytest.approx(0.0, abs=1e-9)


def test_step_across_south_has_no_steady_error_when_it_arrives():
    """170 -> -170 deg is +20 deg; the heading reaches 190 = -170 deg and stays there."""
    t = np.arange(0.0, 30.0001, 0.1)
    y = np.interp(t, [0.0, 10.0, 30.0], [170.0, 190.0, 190.0])
    m = step_metrics(t, wrap_deg(y), 170.0, -170.0, 0.0, final_window_s=5.0)
    assert m["sse_deg"] == pytest.approx(0.0, abs=1e-9)
    assert m["overshoot_deg"] == pytest.approx(0.0, abs=1e-9)
    assert m["rising_time_s"] == pytest.approx(8.0, abs=1e-6)
    # 1 deg short at the end: SSE 1, not 359
    m = step_metrics(t, wrap_deg(y - 1.0), 170.0, -170.0, 0.0, final_window_s=5.0)
    assert m["sse_deg"] == pytest.approx(1.0, abs=1e-9)


def test_settling_band_is_two_percent_of_the_step_not_of_the_target():
    """100 -> 110 deg: the band is 0.2 deg (2 % of 10), not 2.2 deg (2 % of 110). The heading
    holds 111 deg (1 deg over) until 8 s, then 110: it settles at 8 s, not at the step's end."""
    t = np.arange(0.0, 20.0001, 0.25)
    y = np.interp(t, [0.0, 4.0, 8.0, 8.25, 20.0], [100.0, 111.0, 111.0, 110.0, 110.0])
    m = step_metrics(t, y, 100.0, 110.0, 0.0)
    assert m["adjusting_time_s"] == pytest.approx(8.25)


def test_a_window_without_samples_gives_nan_and_no_numpy_warning():
    """A scenario cut shorter than its steady window (the viewer test's 6 s of a 360 s path)
    has no samples there: its means are NaN, stated, not numpy's "Mean of empty slice"."""
    from dataclasses import replace

    from auvsim.experiments.runner import compute_metrics
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.sim.trajectory import Trajectory

    empty = np.array([])
    t = np.arange(0.0, 6.05, 0.1)  # 0 .. 6 s
    cross = 0.5 * np.sin(t)
    traj = Trajectory({
        "t_s": t, "heading_unwrapped_deg": np.full_like(t, 10.0),
        "desired_heading_deg": np.full_like(t, 12.0), "cross_track_m": cross,
        "rudder_deg": np.linspace(0.0, 3.0, len(t)), "rudder_cmd_deg": np.zeros_like(t),
    }, {})  # fmt: skip
    path = replace(load_scenario("path_tracking_current_ilos"), duration_s=6.0)
    step = replace(load_scenario("lake_40"), duration_s=6.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert math.isnan(rms(empty)) and math.isnan(mae(empty, empty))
        assert math.isnan(rmse(empty, empty))
        m = compute_metrics(path, traj, 30.0)
        s = compute_metrics(step, traj, 30.0)
    assert math.isnan(m["cross_track_steady_mean_m"])
    # the whole-run window holds the samples: by hand
    assert m["cross_track_rms_m"] == pytest.approx(math.sqrt(np.sum(cross**2) / len(t)))
    assert m["rmse_deg"] == pytest.approx(2.0) and m["mae_deg"] == pytest.approx(2.0)
    for key in ("sse_deg", "rms_deg", "desired_rms_deg", "rmse_deg"):  # lake_40's 17.5-45 s
        assert math.isnan(s[key]), key
