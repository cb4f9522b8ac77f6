"""Myring hull and fin geometry: REMUS 100 figures, integration accuracy, input validation."""

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.polynomial import Polynomial

from auvsim.vehicles.geometry import HullGeometry, load_geometry

MODELS = Path(__file__).resolve().parents[1] / "models"
REMUS = MODELS / "remus100" / "geometry.toml"
SAILFISH = MODELS / "sailfish" / "geometry.toml"


@pytest.fixture(scope="module")
def remus_geom() -> tuple:
    return load_geometry(REMUS)


def exact_volume_n2(hull: HullGeometry) -> float:
    """Closed-form volume for a nose exponent of 2, where R^2 is a polynomial everywhere."""
    d, a, a_off, c = hull.diameter_m, hull.a_m, hull.a_offset_m, hull.c_m
    tan_th = math.tan(hull.theta_rad)
    nose = (d / 2) ** 2 * (1 - Polynomial([a_off - a, 1.0]) ** 2 / a**2)
    tail = Polynomial([d / 2, 0.0, -(3 * d / (2 * c * c) - tan_th / c), d / c**3 - tan_th / c**2])
    nose_v = nose.integ()(a - a_off) - nose.integ()(0.0)
    tail_v = (tail**2).integ()(c - hull.c_offset_m)
    return math.pi * (nose_v + (d / 2) ** 2 * hull.b_m + tail_v)


def test_remus_figures_match_prestero(remus_geom):
    hull, _ = remus_geom
    assert hull.length_m == pytest.approx(1.3327, abs=1e-9)
    # Prestero quotes A_p = 0.226 m^2; the Myring integral is 0.22649.
    assert hull.plan_area_m2() == pytest.approx(0.2265, abs=5e-5)
    assert hull.volume_m3() == pytest.approx(0.0317, abs=5e-5)


@pytest.mark.parametrize("path", [REMUS, SAILFISH])
def test_volume_matches_closed_form(path):
    hull, _ = load_geometry(path)
    assert hull.volume_m3() == pytest.approx(exact_volume_n2(hull), rel=1e-10)


def test_wetted_area_matches_fine_trapezoid(remus_geom):
    hull, _ = remus_geom
    xi = np.linspace(0.0, hull.length_m, 200_001)
    r = np.asarray(hull.radius_from_nose(xi))
    ds = np.hypot(np.diff(xi), np.diff(r))  # slant length of each conical frustum
    frustums = np.sum(math.pi * (r[:-1] + r[1:]) * ds)
    assert hull.wetted_area_m2() == pytest.approx(frustums, rel=1e-6)


def test_stated_cb_is_near_the_hull_centroid(remus_geom):
    hull, _ = remus_geom
    # Prestero's CB (0.611 m aft of the nose) includes fins and fittings; bare hull: 0.6058 m.
    assert hull.centroid_from_nose_m() == pytest.approx(0.611, abs=0.006)
    assert hull.nose_x_m == 0.611
    assert hull.tail_x_m == pytest.approx(0.611 - 1.3327)


def test_profile_is_continuous_and_zero_outside(remus_geom):
    hull, _ = remus_geom
    eps = 1e-9
    for x in hull.breakpoints_x():
        assert hull.radius(x + eps) == pytest.approx(hull.radius(x - eps), abs=1e-7)
    assert hull.radius(hull.nose_x_m + 0.01) == 0.0
    assert hull.radius(hull.tail_x_m - 0.01) == 0.0
    assert hull.radius(0.0) == pytest.approx(hull.diameter_m / 2)
    # Truncated ends: the nose and tail faces have a finite radius.
    assert 0.0 < hull.radius(hull.nose_x_m) < hull.diameter_m / 2
    assert 0.0 < hull.radius(hull.tail_x_m) < hull.diameter_m / 2


def test_profile_points_run_nose_to_tail(remus_geom):
    hull, _ = remus_geom
    x, r = hull.profile_points(48)
    assert len(x) == len(r) == 48
    assert x[0] == pytest.approx(hull.nose_x_m) and x[-1] == pytest.approx(hull.tail_x_m)
    assert np.all(np.diff(x) < 0)
    assert np.allclose(r, hull.radius(x))
    assert r.max() == pytest.approx(hull.diameter_m / 2)


def test_fins_sit_on_the_hull(remus_geom):
    hull, fins = remus_geom
    assert fins.chord_m == pytest.approx(0.074)
    # Root radius at the post + span: Prestero's fin tip height, about 0.131 m.
    assert fins.tip_radius_m(hull) == pytest.approx(0.131, abs=0.002)


def test_sailfish_matches_the_paper_and_floats():
    hull, fins = load_geometry(SAILFISH)
    assert hull.length_m == pytest.approx(3.6, abs=1e-9)
    assert hull.diameter_m == 0.324
    assert hull.volume_m3() * 1030.0 == pytest.approx(260.0, rel=2e-3)
    assert hull.centroid_from_nose_m() == pytest.approx(hull.cb_from_nose_m, abs=1e-3)
    assert fins.tip_radius_m(hull) > hull.radius(fins.post_x_m)


# --- validation -------------------------------------------------------------------------------
def write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "geometry.toml"
    path.write_text(text)
    return path


def edited(old: str, new: str, tmp_path: Path) -> Path:
    text = REMUS.read_text()
    assert old in text
    return write(tmp_path, text.replace(old, new, 1))


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("b_m = 0.654", "", r"hull\.b_m is missing; allowed range \[0, 50\] m"),
        ("b_m = 0.654", "b_m = -1.0", r"hull\.b_m must be in \[0, 50\] m"),
        ("diameter_m = 0.191", "diameter_m = 0.0", r"hull\.diameter_m must be in \(0, 5\] m"),
        ("n = 2.0", 'n = "two"', r"hull\.n must be a finite number"),
        ("a_offset_m = 0.0165", "a_offset_m = 0.3", r"hull\.a_offset_m must be in \[0, 0\.191\)"),
        ("theta_rad = 0.436", "theta_rad = 1.5",
         r"hull\.theta_rad must be in \[0, 0\.487027\] rad"),
        ("cb_from_nose_m = 0.611", "cb_from_nose_m = 2.0", r"hull\.cb_from_nose_m must be in"),
        ("crossflow_cd = 1.1 ", "crossflow_cd = 9.0 ", r"hull\.crossflow_cd must be in \(0, 3\]"),
        ("n = 2.0", "n = 2.0\nlength = 1.3", r"\[hull\] has unknown key\(s\) length"),
        ("area_m2 = 6.65e-3", "", r"fins\.area_m2 is missing; allowed range \(0, 10\] m\^2"),
        ("post_x_m = -0.638", "post_x_m = -0.5", r"fins\.post_x_m must be in \[-0\.685, -0\.611\]"),
        ("trailing_edge_x_m = -0.685", "trailing_edge_x_m = -0.6",
         r"fins\.trailing_edge_x_m must be in \[-inf, -0\.611\)"),
        ("trailing_edge_x_m = -0.685", "trailing_edge_x_m = -0.75",
         r"fins\.trailing_edge_x_m must be in \[-0\.7217, 0\.611\] m \(on the hull\)"),
    ],
)  # fmt: skip
def test_bad_field_names_the_field_and_range(tmp_path, old, new, message):
    path = edited(old, new, tmp_path)
    with pytest.raises(ValueError, match=message):
        load_geometry(path)


def test_missing_table_and_file(tmp_path):
    with pytest.raises(ValueError, match=r"missing \[fins\] table"):
        load_geometry(write(tmp_path, REMUS.read_text().split("[fins]")[0]))
    with pytest.raises(ValueError, match="geometry file not found"):
        load_geometry(tmp_path / "absent.toml")


def test_direct_construction_is_validated(remus_geom):
    hull, _ = remus_geom
    with pytest.raises(ValueError, match=r"hull\.c_offset_m must be in \[0, 0\.541\)"):
        replace(hull, c_offset_m=0.6)
