"""The comparison figures: every controller, told apart, windows scaled to what they show."""

import json

import numpy as np
import pytest

from auvsim.experiments.plots import LABELS, heading_axes
from auvsim.sim.trajectory import Trajectory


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


def long_straight_run() -> Trajectory:
    """500 m north with 5 m of drift east: the shape that squeezed the track panel."""
    t = np.arange(0.0, 334.0, 1.0)
    zeros = np.zeros_like(t)
    return Trajectory({
        "t_s": t, "x_m": 1.5 * t, "y_m": 5.0 * t / t[-1], "z_m": zeros + 10.0,
        "heading_unwrapped_deg": zeros, "desired_heading_deg": zeros, "rudder_deg": zeros,
        "rudder_cmd_deg": zeros, "pitch_deg": zeros,
    }, {})  # fmt: skip


def test_the_track_panel_keeps_its_size_for_a_long_thin_track(tmp_path, monkeypatch):
    """North up at equal scale, the track's panel stays a large box (the limits widen to keep
    the scale equal, not the box narrowing to a sliver): at least a third of the figure's
    width and half its height."""
    from auvsim.experiments import plots

    figures = []
    monkeypatch.setattr(plots.plt, "close", figures.append)
    plots.run_figure(long_straight_run(), tmp_path / "run.png")
    fig = figures[0]
    fig.canvas.draw()
    (track,) = [ax for ax in fig.axes if ax.get_xlabel() == "east (m)"]
    box = track.get_position()
    assert box.width >= 1 / 3 and box.height >= 0.5, box
    # equal scale: a metre east is as long on the page as a metre north (matplotlib leaves a
    # mismatch under 0.5 % alone)
    width_in, height_in = fig.get_size_inches() * (box.width, box.height)
    (x0, x1), (y0, y1) = track.get_xlim(), track.get_ylim()
    assert width_in / (x1 - x0) == pytest.approx(height_in / (y1 - y0), rel=0.006)
    # and the whole track is in view
    assert x0 <= 0.0 and x1 >= 5.0 and y0 <= 0.0 and y1 >= 1.5 * 333


def test_the_commanded_rudder_shows_where_it_coincides_with_the_applied_one(tmp_path, monkeypatch):
    """Found by a newcomer: `auvsim plot` hid the command under the applied rudder. Where the
    two are equal (zero here), the rendered rudder panel must still show the command's colour
    along the line over a good part of its width (dashed: about half)."""
    from matplotlib.colors import to_rgb

    from auvsim.experiments import plots

    figures = []
    monkeypatch.setattr(plots.plt, "close", figures.append)
    plots.run_figure(long_straight_run(), tmp_path / "run.png")
    fig = figures[0]
    fig.canvas.draw()
    (rudder,) = [ax for ax in fig.axes if ax.get_ylabel().startswith("rudder")]
    image = np.asarray(fig.canvas.buffer_rgba())[..., :3].astype(float) / 255.0
    height = image.shape[0]
    box = rudder.get_window_extent()
    _, y = rudder.transData.transform((0.0, 0.0))
    row = round(float(height - y))
    band = image[row - 2 : row + 3, int(box.x0) + 3 : int(box.x1) - 3]
    # the command's colour, smoothed by antialiasing: red well above green and blue
    assert to_rgb(plots.COMMAND_COLOR)[0] - max(to_rgb(plots.COMMAND_COLOR)[1:]) > 0.5
    red = (band[..., 0] - np.maximum(band[..., 1], band[..., 2]) > 0.3).any(axis=0)
    assert red.mean() > 0.3, red.mean()
    applied, command = (next(x for x in rudder.get_lines() if x.get_label() == name)
                        for name in ("applied rudder", "commanded"))  # fmt: skip
    assert command.get_linestyle() == "--" and command.get_zorder() > applied.get_zorder()


def _rudder_labels(figures: list) -> list[str]:
    return [ax.get_ylabel() for fig in figures for ax in fig.axes
            if ax.get_ylabel().startswith("rudder")]  # fmt: skip


@pytest.mark.parametrize("name", ["sailfish", "remus100"])
def test_the_rudder_panels_say_the_side_a_positive_rudder_turns_to_as_the_vehicle_does(
    tmp_path, monkeypatch, name
):
    """The paper's heading figures and `auvsim plot` label the rudder "+ turns to <side>"
    from the vehicle's rudder_sign; the side is checked against the vehicle itself: a
    constant +10 deg rudder turns the simulated bow that way (heading clockwise from north)."""
    import math

    from auvsim.experiments import plots
    from auvsim.experiments.autopilot import rudder_sign
    from auvsim.experiments.paper_figures import draw_group
    from auvsim.sim.simulation import Simulation
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle = load_vehicle(name)
    run = Simulation(vehicle).run(10.0, math.radians(10.0), speed_mps=1.5)
    turned = run["heading_unwrapped_deg"][-1] - run["heading_unwrapped_deg"][0]
    assert abs(turned) > 5.0  # a clear turn
    expected = f"rudder (deg; + turns to {'starboard' if turned > 0 else 'port'})"

    figures = []
    monkeypatch.setattr(plots.plt, "close", figures.append)
    draw_group("heading_change", step_runs(), {}, name, tmp_path)
    assert _rudder_labels(figures) == [expected, expected]  # the whole run and its 0-40 s
    # `auvsim plot`: the vehicle named in the run's JSON summary beside its NPZ
    npz = tmp_path / "run.npz"
    (tmp_path / "run.json").write_text(json.dumps({"vehicle": name}))
    assert plots.recorded_rudder_sign(npz) == rudder_sign(vehicle)
    plots.run_figure(long_straight_run(), tmp_path / "run.png",
                     rudder_sign=plots.recorded_rudder_sign(npz))  # fmt: skip
    assert _rudder_labels(figures[2:]) == [expected]


def test_a_run_whose_vehicle_is_not_known_states_no_rudder_side(tmp_path):
    from auvsim.experiments import plots

    assert plots.recorded_rudder_sign(tmp_path / "alone.npz") is None  # no JSON beside it
    (tmp_path / "own.json").write_text(json.dumps({"vehicle": "my_own_folder_vehicle"}))
    assert plots.recorded_rudder_sign(tmp_path / "own.npz") is None
    assert plots.rudder_label(None) == "rudder (deg)"


def test_a_folder_of_ones_own_named_like_a_shipped_vehicle_labels_its_own_rudder_side(
    tmp_path, monkeypatch
):
    """A user's `sailfish/` whose rudder is mounted the other way (Y_uudr, N_uudr negated):
    `auvsim plot` labels the side from the vehicle the run was made with, not the shipped
    Sailfish of the same name; the side checked against the variant itself turning under a
    constant +10 deg rudder (heading clockwise from north)."""
    import math

    from auvsim.experiments import plots
    from auvsim.experiments.autopilot import rudder_sign
    from auvsim.sim.simulation import Simulation
    from auvsim.vehicles.build_models import write_generated
    from auvsim.vehicles.vehicle import load_vehicle
    from tests.helpers import vehicle_variant

    # REMUS 100's published coefficients (the Sailfish's are regenerated from its geometry),
    # its rudder the other way, named "sailfish" in a folder `sailfish/`
    shipped = load_vehicle("sailfish")
    coefficients = dict(load_vehicle("remus100").coefficients.values)
    for name in ("Y_uudr", "N_uudr"):
        coefficients[name] = -coefficients[name]
    made = vehicle_variant(tmp_path, "remus100", {"vehicle": {"name": "sailfish"}}, coefficients)
    folder = made.folder.rename(tmp_path / "sailfish")
    (folder / "remus100.xml").unlink()
    write_generated([folder])  # its MJCF named for its folder
    monkeypatch.chdir(tmp_path)  # loaded by a relative path, as `--vehicle ./sailfish` does
    own = load_vehicle("./sailfish")
    assert own.name == "sailfish" and own.folder.resolve() != shipped.folder.resolve()
    run = Simulation(own).run(10.0, math.radians(10.0), speed_mps=1.5)
    turned = run["heading_unwrapped_deg"][-1] - run["heading_unwrapped_deg"][0]
    assert abs(turned) > 5.0  # a clear turn
    expected = f"rudder (deg; + turns to {'starboard' if turned > 0 else 'port'})"
    run.write_files(tmp_path, "run")
    # plotted from another folder (an attacker's find: the relative path was read from there)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    monkeypatch.chdir(elsewhere)
    assert plots.rudder_label(plots.recorded_rudder_sign(tmp_path / "run.npz")) == expected
    # teeth: the shipped Sailfish turns the other way, so its label would be wrong here
    assert plots.rudder_label(rudder_sign(shipped)) != expected
    # the recorded folder gone: no side stated, rather than the shipped vehicle's
    summary = json.loads((tmp_path / "run.json").read_text())
    (tmp_path / "run.json").write_text(json.dumps({**summary, "vehicle_folder": "/nonexistent"}))
    assert plots.recorded_rudder_sign(tmp_path / "run.npz") is None
