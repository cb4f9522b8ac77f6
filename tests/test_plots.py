"""The comparison figures: every controller, told apart, windows scaled to what they show."""

import numpy as np
import pytest

from auvsim.experiments.plots import LABELS, heading_axes


def step_runs() -> dict[str, dict[str, np.ndarray]]:
    """Five controllers on 0 -> 30 deg at t = 0, each reaching it at a different speed, then a
    second step to 95 deg at 40 s (what made the 0-40 s views scale to 95 deg)."""
    t = np.arange(0.0, 80.0, 0.5)
    desired = np.where(t < 40.0, 30.0, 95.0)
    runs = {}
    for i, name in enumerate(LABELS):
        heading = desired * (1.0 - np.exp(-t / (2.0 + i)))
        runs[name] = {
            "t_s": t,
            "desired_heading_deg": desired,
            "heading_unwrapped_deg": heading,
            "rudder_deg": np.zeros_like(t),
        }
    return runs


def test_every_controller_is_drawn_with_its_own_colour_and_line_style():
    fig = heading_axes(step_runs(), "test")
    ax = fig.axes[0]
    drawn = {line.get_label(): line for line in ax.get_lines()}
    assert set(LABELS.values()) <= set(drawn)  # plain ADRC too
    colours = {drawn[n].get_color() for n in LABELS.values()}
    styles = {(drawn[n].get_linestyle(), drawn[n].get_marker()) for n in LABELS.values()}
    assert len(colours) == len(LABELS) and len(styles) == len(LABELS)


def test_a_window_scales_the_heading_axis_to_the_step_it_shows():
    """0-40 s holds 0..30 deg: limits 0 - 1.5 and 30 + 1.5 (5 % of 30), not 95 deg."""
    ax = heading_axes(step_runs(), "test", (0.0, 40.0)).axes[0]
    assert ax.get_ylim() == pytest.approx((-1.5, 31.5))
    assert ax.get_xlim() == (0.0, 40.0)


def test_tracking_figures_have_an_error_panel():
    runs = step_runs()
    fig = heading_axes(runs, "test", error_panel=True)
    assert len(fig.axes) == 3
    errors = fig.axes[1].get_lines()
    pid = runs["pid"]
    expected = pid["desired_heading_deg"] - pid["heading_unwrapped_deg"]
    assert np.allclose(errors[0].get_ydata(), expected)
    assert len(heading_axes(runs, "test").axes) == 2
