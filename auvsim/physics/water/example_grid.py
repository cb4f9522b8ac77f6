"""Writes the shipped example current grid, auvsim/data/currents/example_eddy.nc:
`python -m auvsim.physics.water.example_grid`.

The field is `analytic_field`: a Lamb-Oseen eddy (circulation 600 m^2/s, core 60 m) drifting
north-east at 0.1 m/s over a 0.2 m/s eastward current that weakens linearly to 0.1 m/s at
60 m depth, on 41 x 41 points 10 m apart, 4 depths and 5 times 30 s apart: small (about
0.5 MB) and smooth enough for the grid to reproduce it to a stated interpolation error
(tests/test_water_grid.py)."""

import math
from pathlib import Path

import numpy as np
import xarray as xr

import auvsim

PATH = Path(auvsim.__file__).parent / "data" / "currents" / "example_eddy.nc"
NORTH_M = np.linspace(-200.0, 200.0, 41)
EAST_M = np.linspace(-200.0, 200.0, 41)
DEPTH_M = np.array([0.0, 20.0, 40.0, 60.0])
TIME_S = np.array([0.0, 30.0, 60.0, 90.0, 120.0])
GAMMA_M2_S, CORE_M, DRIFT_MPS = 600.0, 60.0, 0.1 / math.sqrt(2.0)


def analytic_field(t, z, north, east):
    """(u_north, u_east) of the example at broadcastable arrays of time, depth, north, east."""
    dn, de = north - DRIFT_MPS * t, east - DRIFT_MPS * t
    r2 = np.maximum(dn * dn + de * de, 1e-300)
    f = GAMMA_M2_S / (2 * math.pi * r2) * -np.expm1(-r2 / CORE_M**2)
    return -f * de, f * dn + 0.2 - 0.1 * z / 60.0


def write(path: Path = PATH) -> Path:
    t, z, n, e = np.meshgrid(TIME_S, DEPTH_M, NORTH_M, EAST_M, indexing="ij")
    u_n, u_e = analytic_field(t, z, n, e)
    dims = ("time", "depth", "y", "x")
    ds = xr.Dataset(
        {
            "v": (dims, u_n, {"standard_name": "northward_sea_water_velocity", "units": "m s-1"}),
            "u": (dims, u_e, {"standard_name": "eastward_sea_water_velocity", "units": "m s-1"}),
        },
        coords={
            "time": ("time", TIME_S, {"standard_name": "time", "units": "s"}),
            "depth": ("depth", DEPTH_M, {"standard_name": "depth", "positive": "down",
                                         "units": "m"}),
            "y": ("y", NORTH_M, {"long_name": "local north", "units": "m"}),
            "x": ("x", EAST_M, {"long_name": "local east", "units": "m"}),
        },
        attrs={"title": "auvsim example: a drifting Lamb-Oseen eddy in a sheared current",
               "source": "auvsim.physics.water.example_grid"},
    )
    path.parent.mkdir(parents=True, exist_ok=True)
    ds.to_netcdf(path)
    return path


if __name__ == "__main__":
    print(write())
