"""A current on a grid, read from NetCDF with xarray.

Variables are found by their CF standard names (eastward_sea_water_velocity,
northward_sea_water_velocity), else by the common names u/v or water_u/water_v (HYCOM).
Coordinates: time (datetime64 or numbers in seconds; taken relative to the first time),
depth (metres, positive down; a coordinate with positive = "up" is negated) and either local
x (east) / y (north) in metres or lon/lat in degrees with a stated origin, mapped to local
metres by the equirectangular projection north = R (lat - lat0), east = R cos(lat0)
(lon - lon0) (R = 6371 km; good to 0.1 % within ~100 km of the origin). Any of the four
coordinates may be missing (the field is then constant along it). Axes are sorted
increasing; NaN (land, below the seabed) is read as still water.
"""

import math
from pathlib import Path

import numpy as np
import xarray as xr

from auvsim.errors import InputError
from auvsim.physics.water.kinds import GriddedField, Tide

EARTH_RADIUS_M = 6_371_000.0
STANDARD_NAMES = {"north": "northward_sea_water_velocity", "east": "eastward_sea_water_velocity"}
PLAIN_NAMES = {"north": ("v", "water_v"), "east": ("u", "water_u")}
AXIS_NAMES = {
    "time": ("time", "t"),
    "depth": ("depth", "z", "lev", "deptht"),
    "north": ("y", "north"),
    "east": ("x", "east"),
    "lat": ("lat", "latitude"),
    "lon": ("lon", "longitude"),
}
AXIS_STANDARD_NAMES = {"time": "time", "depth": "depth", "lat": "latitude", "lon": "longitude"}


def _variable(ds: xr.Dataset, which: str, path: Path) -> xr.DataArray:
    for name, var in ds.data_vars.items():
        if var.attrs.get("standard_name") == STANDARD_NAMES[which]:
            return ds[name]
    for name in PLAIN_NAMES[which]:
        if name in ds.data_vars:
            return ds[name]
    raise InputError(f"{path}: no {which}ward velocity (standard_name "
                     f"{STANDARD_NAMES[which]!r} or a variable named "
                     f"{' or '.join(PLAIN_NAMES[which])})")  # fmt: skip


def _dimension(var: xr.DataArray, ds: xr.Dataset, axis: str) -> str | None:
    for dim in var.dims:
        coord = ds[dim] if dim in ds.variables else None
        standard = None if coord is None else coord.attrs.get("standard_name")
        if standard is not None and standard == AXIS_STANDARD_NAMES.get(axis):
            return dim
    for dim in var.dims:
        if dim.lower() in AXIS_NAMES[axis]:
            return dim
    return None


def _seconds(values: np.ndarray) -> np.ndarray:
    if np.issubdtype(values.dtype, np.datetime64):
        return (values - values[0]) / np.timedelta64(1, "s")
    return np.asarray(values, dtype=float) - float(values[0])


def load_grid(path: str | Path, origin_lat_deg: float | None = None,
              origin_lon_deg: float | None = None, tide: Tide | None = None) -> GriddedField:
    """The current in a NetCDF file as a GriddedField (see the module's notes)."""  # fmt: skip
    path = Path(path)
    if not path.is_file():
        raise InputError(f"current grid file {path} does not exist")
    with xr.open_dataset(path) as ds:
        u_n, u_e = _variable(ds, "north", path), _variable(ds, "east", path)
        if u_n.dims != u_e.dims:
            raise InputError(f"{path}: the two velocity variables have different dimensions "
                             f"{u_n.dims} and {u_e.dims}")  # fmt: skip
        dims = {a: _dimension(u_n, ds, a) for a in AXIS_NAMES}
        geographic = dims["lat"] is not None or dims["lon"] is not None
        if geographic and (origin_lat_deg is None or origin_lon_deg is None):
            raise InputError(f"{path} is on longitude/latitude: give origin_lat_deg and "
                             "origin_lon_deg (the point that becomes north = east = 0)")
        horizontal = ("lat", "lon") if geographic else ("north", "east")
        order = [dims["time"], dims["depth"], dims[horizontal[0]], dims[horizontal[1]]]
        unknown = [d for d in u_n.dims if d not in order]
        if unknown:
            raise InputError(f"{path}: velocity has dimension(s) {unknown} that are not "
                             "time, depth, x/y or lon/lat")  # fmt: skip
        present = [d for d in order if d is not None]
        shape = [1 if d is None else ds.sizes[d] for d in order]
        raw = [v.transpose(*present).values.astype(float).reshape(shape) for v in (u_n, u_e)]
        if any(np.isinf(a).any() for a in raw):
            raise InputError(f"{path}: the velocity holds infinite values")
        if not all(np.isfinite(a).any() for a in raw):
            raise InputError(f"{path}: the velocity has no finite value (all NaN: no water)")
        arrays = [np.nan_to_num(a, nan=0.0) for a in raw]
        axes = []
        for axis, dim in zip(("time", "depth", *horizontal), order, strict=True):
            if dim is None:
                axes.append(np.zeros(1))
                continue
            values = ds[dim].values
            if axis == "time":
                values = _seconds(values)
            else:
                values = np.asarray(values, dtype=float)
            if axis == "depth" and ds[dim].attrs.get("positive") == "up":
                values = -values
            if axis == "lat":
                values = EARTH_RADIUS_M * np.radians(values - origin_lat_deg)
            if axis == "lon":
                values = (EARTH_RADIUS_M * math.cos(math.radians(origin_lat_deg))
                          * np.radians(values - origin_lon_deg))  # fmt: skip
            axes.append(values)
    for i, values in enumerate(axes):
        order = np.argsort(values)
        if len(values) > 1 and np.any(np.diff(values[order]) <= 0):
            raise InputError(f"{path}: the {('time', 'depth', 'north', 'east')[i]} axis has "
                             "repeated values")  # fmt: skip
        axes[i] = values[order]
        arrays = [np.take(a, order, axis=i) for a in arrays]
    return GriddedField(*(tuple(float(x) for x in a) for a in axes),
                        u_north=np.ascontiguousarray(arrays[0]),
                        u_east=np.ascontiguousarray(arrays[1]), source=str(path),
                        tide=tide)  # fmt: skip
