"""Gridded currents from NetCDF: loaded with and without CF attributes, on x/y or lon/lat,
and reproducing the analytic fields they were written from at points off the grid."""

import math

import numpy as np
import pytest
import xarray as xr

from auvsim.errors import InputError
from auvsim.physics.water import example_grid
from auvsim.physics.water.field import WaterField, WaterSpec
from auvsim.physics.water.gridded import EARTH_RADIUS_M, load_grid

T = np.array([0.0, 50.0, 200.0])
Z = np.array([0.0, 10.0, 35.0])
N = np.array([-100.0, -20.0, 0.0, 60.0, 150.0])
E = np.array([-80.0, 0.0, 30.0, 90.0])


def multilinear(t, z, n, e):
    """Linear in each coordinate separately: quadrilinear interpolation reproduces it."""
    u_n = 0.1 + 0.001 * n - 0.002 * e + 1e-5 * n * e + 0.003 * z + 1e-4 * t * (1 + 0.01 * n)
    u_e = -0.2 + 0.004 * e + 0.001 * z * (1 + 0.002 * e) - 5e-4 * t + 2e-6 * n * z
    return u_n, u_e


def write(path, names=("v", "u"), standard=True, geographic=False, datetimes=False,
          depth_up=False, flip_north=False):  # fmt: skip
    north = N[::-1] if flip_north else N
    t, z, n, e = np.meshgrid(T, Z, north, E, indexing="ij")
    u_n, u_e = multilinear(t, z, n, e)
    attrs_n = {"standard_name": "northward_sea_water_velocity"} if standard else {}
    attrs_e = {"standard_name": "eastward_sea_water_velocity"} if standard else {}
    lat0, lon0 = 43.0, 5.0
    if geographic:
        y = ("lat", lat0 + np.degrees(north / EARTH_RADIUS_M))
        x = ("lon", lon0 + np.degrees(E / (EARTH_RADIUS_M * math.cos(math.radians(lat0)))))
    else:
        y, x = ("y", north), ("x", E)
    time = (np.datetime64("2026-01-01T00:00:00") + T.astype("timedelta64[s]")) if datetimes else T
    dims = ("time", "depth", y[0], x[0])
    ds = xr.Dataset(
        {names[0]: (dims, u_n, attrs_n), names[1]: (dims, u_e, attrs_e)},
        coords={"time": time, "depth": ("depth", -Z if depth_up else Z,
                                         {"positive": "up"} if depth_up else {}),
                y[0]: y[1], x[0]: x[1]},
    )  # fmt: skip
    ds.to_netcdf(path)
    return path, (lat0, lon0)


@pytest.mark.parametrize("options", [
    {},  # CF standard names
    {"names": ("cur_n", "cur_e")},  # only the standard names find them
    {"standard": False},  # no attributes: plain u / v
    {"standard": False, "names": ("water_v", "water_u")},
    {"geographic": True, "datetimes": True},
    {"depth_up": True, "flip_north": True},
])  # fmt: skip
def test_grid_reproduces_a_multilinear_field_off_the_grid(tmp_path, options):
    path, (lat0, lon0) = write(tmp_path / "grid.nc", **options)
    origin = {"origin_lat_deg": lat0, "origin_lon_deg": lon0} if options.get("geographic") else {}
    f = WaterField(WaterSpec((load_grid(path, **origin),)))
    rng = np.random.default_rng(0)
    for _ in range(50):
        t, z = rng.uniform(0, 200), rng.uniform(0, 35)
        n, e = rng.uniform(-100, 150), rng.uniform(-80, 90)
        s = f.sample(np.array([n, e, z]), t)
        expect = multilinear(t, z, n, e)
        np.testing.assert_allclose(s.velocity[:2], expect, rtol=1e-9, atol=1e-12)
        assert s.velocity[2] == 0.0
        h = 1e-3  # the interpolant is linear inside a cell: central differences are exact
        for j, (dn, de, dz) in enumerate(((h, 0, 0), (0, h, 0), (0, 0, h))):
            hi, lo = multilinear(t, z + dz, n + dn, e + de), multilinear(t, z - dz, n - dn, e - de)
            np.testing.assert_allclose(s.gradient[:2, j], (np.array(hi) - lo) / (2 * h),
                                       rtol=1e-6, atol=1e-10)  # fmt: skip
        dt = (np.array(multilinear(t + h, z, n, e)) - multilinear(t - h, z, n, e)) / (2 * h)
        np.testing.assert_allclose(s.time_derivative[:2], dt, rtol=1e-6, atol=1e-10)


def test_grid_holds_its_edge_values_beyond_the_grid(tmp_path):
    path, _ = write(tmp_path / "grid.nc")
    f = WaterField(WaterSpec((load_grid(path),)))
    s = f.sample(np.array([500.0, 30.0, 10.0]), 1000.0)
    np.testing.assert_allclose(s.velocity[:2], multilinear(200.0, 10.0, 150.0, 30.0), rtol=1e-9)
    assert s.gradient[0, 0] == 0.0 and s.time_derivative[0] == 0.0


def test_shipped_example_reproduces_its_analytic_eddy_within_the_interpolation_bound():
    """Linear interpolation errs by at most h^2/8 max|f''| per axis; the bound's second
    derivatives are taken from the analytic field on a grid 20 times finer."""
    grid = load_grid(example_grid.PATH)
    f = WaterField(WaterSpec((grid,)))
    h, ht = 10.0, 30.0
    fine = np.linspace(-200, 200, 801)
    n, e = np.meshgrid(fine, fine, indexing="ij")
    bound = 0.0
    for t in example_grid.TIME_S:
        for u in example_grid.analytic_field(t, 0.0, n, e):
            d2n = np.abs(np.diff(u, 2, axis=0)).max() / 0.5**2
            d2e = np.abs(np.diff(u, 2, axis=1)).max() / 0.5**2
            bound = max(bound, h * h / 8 * (d2n + d2e))
    drift = example_grid.DRIFT_MPS  # the pattern moves: f'' in time = drift^2 f'' in space
    bound *= 1 + (ht * drift / h) ** 2
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(300):
        p = np.array([rng.uniform(-180, 180), rng.uniform(-180, 180), rng.uniform(0, 60)])
        t = rng.uniform(0, 120)
        error = f.velocity(p, t)[:2] - example_grid.analytic_field(t, p[2], p[0], p[1])
        worst = max(worst, np.abs(error).max())
    assert worst <= bound
    assert bound < 0.02  # and the bound itself is small: 2 cm/s against a 0.6 m/s eddy


def test_files_without_velocities_or_origin_are_refused(tmp_path):
    path, _ = write(tmp_path / "plain.nc", names=("speed", "dir"), standard=False)
    with pytest.raises(InputError, match="northward"):
        load_grid(path)
    geo, _ = write(tmp_path / "geo.nc", geographic=True)
    with pytest.raises(InputError, match="origin_lat_deg"):
        load_grid(geo)
    with pytest.raises(InputError, match="does not exist"):
        load_grid(tmp_path / "missing.nc")


@pytest.mark.parametrize("fill, message", [(np.nan, "no finite value"), (np.inf, "infinite")])
def test_a_grid_of_no_water_or_of_infinite_water_is_refused(tmp_path, fill, message):
    """Found by attack: an all-NaN grid ran as still water, and inf became 1.8e308 m/s."""
    path, _ = write(tmp_path / "g.nc")
    with xr.open_dataset(path) as ds:
        bad = ds.load()
    bad["v"][:] = fill
    bad.to_netcdf(tmp_path / "bad.nc")
    with pytest.raises(InputError, match=message):
        load_grid(tmp_path / "bad.nc")


def test_land_in_a_grid_is_still_water(tmp_path):
    path, _ = write(tmp_path / "g.nc")
    with xr.open_dataset(path) as ds:
        land = ds.load()
    land["v"][:, :, 0, 0] = np.nan
    land.to_netcdf(tmp_path / "land.nc")
    grid = load_grid(tmp_path / "land.nc")
    assert np.isfinite(grid.u_north).all()
    assert (grid.u_north[:, :, 0, 0] == 0.0).all() and (grid.u_north[:, :, 1, 1] != 0.0).all()
