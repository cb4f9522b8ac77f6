"""The [water] table of a scenario, or of a water file on its own (`auvsim run/simulate
--water FILE.toml`): any sum of the kinds of moving water in `auvsim.physics.water`, read into
the same WaterSpec the Python API builds.

    [[water.depth_profile]]  kind = "power_law" | "log" | "table"   (any number of them)
    [[water.shear]]          horizontal linear shear                  (any number)
    [[water.eddy]]           Lamb-Oseen eddies                        (any number)
    [water.grid]             a NetCDF current grid, its path relative to the TOML file
    [water.sea]              kind = "regular" | "irregular" (spectrum, or a WMO sea_state)
    [water.tide]             a tide on every part above without a `tide` table of its own

Each field's range is the one the water kind itself accepts (`physics.water.kinds`, `waves`),
checked here first so that an error names the file, the table (with the item's index) and the
key; rules across fields that the kinds check (a log profile's reference height above its
roughness, a table's increasing depths) come back with the file and table named.
"""

import tomllib
from collections.abc import Callable
from pathlib import Path

from auvsim.errors import InputError
from auvsim.experiments import schema as sc
from auvsim.physics.currents import SEED_RANGE, SPEED_RANGE_MPS
from auvsim.physics.water import kinds as wk
from auvsim.physics.water import waves as ww
from auvsim.physics.water.field import WaterSpec

_SPEED = {"unit": "m/s", "low": SPEED_RANGE_MPS[0], "high": SPEED_RANGE_MPS[1]}
_POSITION = {"unit": "m", "low": wk.POSITION_RANGE_M[0], "high": wk.POSITION_RANGE_M[1]}
_DEPTH = {"unit": "m", "low": wk.WATER_DEPTH_RANGE_M[0], "high": wk.WATER_DEPTH_RANGE_M[1]}


def _direction(doc: str = "where the water flows toward, clockwise from north") -> sc.Number:
    return sc.Number(key="direction_deg", doc=doc, unit="deg", low=-360, high=360)


def _tide_field() -> sc.Subtable:
    return sc.Subtable(
        key="tide",
        doc="a tide on this part alone (the keys of [water.tide])",
        default=None,
        default_text="[water.tide], else none",
        table="water.tide",
    )


def _origin(key: str, low: float, high: float) -> sc.Number:
    return sc.Number(
        key=key,
        doc="the point of a lon/lat grid that becomes north = east = 0",
        default=None,
        default_text="none (needed for a lon/lat grid)",
        unit="deg",
        low=low,
        high=high,
    )


TIDE = sc.Table(
    "water.tide",
    "A tide: the part's velocity times mean + amplitude cos(2 pi t / period_s + phase). With "
    "the defaults a reversing M2 tidal stream whose peak is the part's stated velocity. As "
    "[water.tide] it acts on every depth profile, shear, eddy and grid without a tide of its "
    "own (not on [current] or the sea); as `tide` inside one of them, on that one alone.",
    (
        sc.Number(key="period_s", doc="period (M2: 44712 s)", default=44_712.0, unit="s",
                  low=wk.TIDE_PERIOD_RANGE_S[0], high=wk.TIDE_PERIOD_RANGE_S[1]),
        sc.Number(key="amplitude", doc="amplitude of the factor", default=1.0,
                  low=wk.TIDE_FACTOR_RANGE[0], high=wk.TIDE_FACTOR_RANGE[1]),
        sc.Number(key="phase_deg", doc="phase at t = 0", default=0.0, unit="deg",
                  low=-360, high=360),
        sc.Number(key="mean", doc="mean of the factor", default=0.0,
                  low=wk.TIDE_FACTOR_RANGE[0], high=wk.TIDE_FACTOR_RANGE[1]),
    ),
)  # fmt: skip

_PROFILE = "water.depth_profile"
DEPTH_PROFILE = sc.Variants(
    "the depth profile's law",
    (
        sc.Table(
            _PROFILE,
            "U(z) = surface_speed_mps ((d - z)/d)^exponent over the water depth d (the 1/7 law "
            "of DNV-RP-C205 sec. 4.1.4 for tidal currents); zero at the seabed.",
            (
                sc.Number(key="surface_speed_mps", doc="speed at the surface", **_SPEED),
                _direction(),
                sc.Number(key="water_depth_m", doc="depth of the seabed", **_DEPTH),
                sc.Number(key="exponent", doc="the law's exponent", default=1.0 / 7.0,
                          default_text="1/7", low=0.05, high=1.0),
                _tide_field(),
            ),
            variant="power_law",
        ),
        sc.Table(
            _PROFILE,
            "The bottom boundary layer, U(h) = reference_speed_mps ln(h/z0) / ln(h_ref/z0) at "
            "height h above the seabed (law of the wall, Soulsby 1997 sec. 3.2).",
            (
                sc.Number(key="reference_speed_mps", doc="speed at reference_height_m", **_SPEED),
                _direction(),
                sc.Number(key="water_depth_m", doc="depth of the seabed", **_DEPTH),
                sc.Number(key="reference_height_m", doc="height of the reference speed above "
                          "the seabed (above roughness_m, at most water_depth_m)", default=1.0,
                          unit="m", low=wk.ROUGHNESS_RANGE_M[0], high=wk.WATER_DEPTH_RANGE_M[1]),
                sc.Number(key="roughness_m", doc="roughness length z0 (mud 1e-5, gravel 0.01)",
                          default=0.001, unit="m", low=wk.ROUGHNESS_RANGE_M[0],
                          high=wk.ROUGHNESS_RANGE_M[1]),
                _tide_field(),
            ),
            variant="log",
        ),
        sc.Table(
            _PROFILE,
            "A measured profile (DNV-RP-C205 sec. 4.1.5): north and east components "
            "interpolated linearly in depth between the rows, held beyond the first and last.",
            (
                sc.Rows(
                    key="rows",
                    doc="one [depth_m, speed_mps, direction_deg] row per depth, at least two, "
                    "depths increasing",
                    columns=(
                        sc.Number(key="depth_m", doc="", unit="m", low=0,
                                  high=wk.WATER_DEPTH_RANGE_M[1]),
                        sc.Number(key="speed_mps", doc="", **_SPEED),
                        _direction(""),
                    ),
                ),
                _tide_field(),
            ),
            variant="table",
        ),
    ),
)

SHEAR = sc.Table(
    "water.shear",
    "A horizontal current that grows across its direction: U = speed_mps + rate_per_s n, n "
    "the distance to starboard of the flow from (north_m, east_m); its vorticity, -rate_per_s "
    "about the down axis, yaws a hull. Write [[water.shear]] once per shear.",
    (
        sc.Number(key="speed_mps", doc="speed on the line through (north_m, east_m)", **_SPEED),
        _direction(),
        sc.Number(key="rate_per_s", doc="dU/dn (> 0: faster water to starboard of the flow; "
                  "0.1 is the strongest frontal shear)", unit="1/s",
                  low=wk.SHEAR_RANGE_PER_S[0], high=wk.SHEAR_RANGE_PER_S[1]),
        sc.Number(key="north_m", doc="a point of the line where U = speed_mps", default=0.0,
                  **_POSITION),
        sc.Number(key="east_m", doc="", default=0.0, **_POSITION),
        _tide_field(),
    ),
)  # fmt: skip

EDDY = sc.Table(
    "water.eddy",
    "A Lamb-Oseen eddy, v(r) = Gamma / (2 pi r) (1 - exp(-r^2 / r_c^2)), the same at every "
    "depth, centred at (north_m, east_m) + drift t; Gamma > 0 turns clockwise seen from above. "
    "Its peak speed is 0.1015 Gamma / r_c at r = 1.12 r_c. Write [[water.eddy]] once per eddy.",
    (
        sc.Number(key="circulation_m2_s", doc="circulation Gamma", unit="m^2/s",
                  low=wk.CIRCULATION_RANGE_M2_S[0], high=wk.CIRCULATION_RANGE_M2_S[1]),
        sc.Number(key="core_radius_m", doc="core radius r_c", unit="m",
                  low=wk.CORE_RADIUS_RANGE_M[0], high=wk.CORE_RADIUS_RANGE_M[1]),
        sc.Number(key="north_m", doc="centre at t = 0", default=0.0, **_POSITION),
        sc.Number(key="east_m", doc="centre at t = 0", default=0.0, **_POSITION),
        sc.Number(key="drift_north_mps", doc="drift of the centre", default=0.0, unit="m/s",
                  low=wk.DRIFT_RANGE_MPS[0], high=wk.DRIFT_RANGE_MPS[1]),
        sc.Number(key="drift_east_mps", doc="drift of the centre", default=0.0, unit="m/s",
                  low=wk.DRIFT_RANGE_MPS[0], high=wk.DRIFT_RANGE_MPS[1]),
        _tide_field(),
    ),
)  # fmt: skip

GRID = sc.Table(
    "water.grid",
    "A current on a grid from a NetCDF file (CF eastward/northward_sea_water_velocity or "
    "u/v, water_u/water_v; local x/y in metres or lon/lat with an origin; depth; time), "
    "interpolated linearly and held beyond the grid (docs/physics.md). The shipped example "
    "is auvsim/data/currents/example_eddy.nc.",
    (
        sc.Text(key="path", doc="the NetCDF file, relative to the TOML file's folder"),
        _origin("origin_lat_deg", -90, 90),
        _origin("origin_lon_deg", -180, 360),
        _tide_field(),
    ),
)

_SEA = "water.sea"
_WAVE_DEPTH = sc.Number(
    key="water_depth_m", doc="depth of the seabed (finite-depth dispersion)", default=None,
    default_text="deep water", **_DEPTH,
)  # fmt: skip
_TRAVEL = "where the waves travel toward, clockwise from north"
_UPDATE_PERIOD = sc.Number(
    key="update_period_s", doc="evaluate the waves on the hull exactly every this long along "
    "the hull's predicted path and interpolate between (docs/physics.md, \"The sea on a "
    "coarser time grid\"); refused beyond the sea's own limit, where the interpolation error "
    f"bound reaches {ww.UPDATE_ERROR_LIMIT:g} of its highest significant component's "
    f"amplitude, and with a speed_mps above {ww.ENCOUNTER_SPEED_M_S:g} m/s (the bound's "
    "assumption)", default=0.0, default_text="0: every "
    "evaluation", unit="s", low=0.0, high=ww.UPDATE_PERIOD_MAX_S,
)  # fmt: skip
SEA = sc.Variants(
    "regular (one Airy wave) or irregular (a sea from a spectrum)",
    (
        sc.Table(
            _SEA,
            "One linear (Airy) wave.",
            (
                sc.Number(key="height_m", doc="height H = 2 amplitude", unit="m",
                          low=ww.HS_RANGE_M[0], high=ww.HS_RANGE_M[1]),
                sc.Number(key="period_s", doc="period", unit="s", low=ww.PERIOD_RANGE_S[0],
                          high=ww.PERIOD_RANGE_S[1]),
                sc.Number(key="direction_deg", doc=_TRAVEL, default=0.0, unit="deg",
                          low=-360, high=360),
                sc.Number(key="phase_deg", doc="phase at the origin at t = 0", default=0.0,
                          unit="deg", low=-360, high=360),
                _WAVE_DEPTH,
                _UPDATE_PERIOD,
            ),
            variant="regular",
        ),
        sc.Table(
            _SEA,
            "A JONSWAP sea (gamma = 1: Pierson-Moskowitz, DNV-RP-C205 sec. 3.5.5) of hs_m and "
            "tp_s, or of a WMO sea_state (Hs the middle of the code's band, Tp that of a fully "
            "developed sea); short-crested with cos-2s spreading when spreading_s is given. "
            "Give sea_state, or both hs_m and tp_s (not both).",
            (
                sc.Integer(key="sea_state", doc="WMO sea-state code (3: Hs 0.5-1.25 m), "
                           "instead of hs_m and tp_s", default=None, default_text="none",
                           low=1, high=9),
                sc.Number(key="hs_m", doc="significant wave height", default=None,
                          default_text="from sea_state", unit="m", low=ww.HS_RANGE_M[0],
                          high=ww.HS_RANGE_M[1]),
                sc.Number(key="tp_s", doc="peak period", default=None,
                          default_text="from sea_state", unit="s", low=ww.PERIOD_RANGE_S[0],
                          high=ww.PERIOD_RANGE_S[1]),
                sc.Number(key="direction_deg", doc="mean direction, " + _TRAVEL, default=0.0,
                          unit="deg", low=-360, high=360),
                sc.Number(key="gamma", doc="JONSWAP peak enhancement", default=1.0,
                          low=ww.GAMMA_RANGE[0], high=ww.GAMMA_RANGE[1]),
                sc.Number(key="spreading_s", doc="cos-2s spreading exponent (1: broad wind sea; "
                          "15-75: swell)", default=None, default_text="long-crested",
                          low=ww.SPREADING_RANGE[0], high=ww.SPREADING_RANGE[1]),
                sc.Integer(key="components", doc="number of wave components", default=200,
                           low=ww.COMPONENTS_RANGE[0], high=ww.COMPONENTS_RANGE[1]),
                sc.Integer(key="seed", doc="seed of the phases and directions (the same seed, "
                           "the same sea)", default=0, low=SEED_RANGE[0], high=SEED_RANGE[1]),
                _WAVE_DEPTH,
                _UPDATE_PERIOD,
            ),
            variant="irregular",
        ),
    ),
)

WATER = sc.Table(
    "water",
    "Moving water beyond [current]: any sum of depth profiles, shears, eddies, a NetCDF grid "
    "and a sea, added to the [current] (docs/physics.md says how each acts on the hull). A "
    "file holding only a [water] table can be given to `auvsim run` and `auvsim simulate` as "
    "--water FILE.toml: it is added to the scenario's (or the command line's) water.",
    (
        sc.Subtables(key="depth_profile", doc="depth profiles", default=(),
                     default_text="none", table=_PROFILE),
        sc.Subtables(key="shear", doc="horizontal linear shears", default=(),
                     default_text="none", table="water.shear"),
        sc.Subtables(key="eddy", doc="Lamb-Oseen eddies", default=(), default_text="none",
                     table="water.eddy"),
        sc.Subtable(key="grid", doc="a NetCDF current grid", default=None, default_text="none",
                    table="water.grid"),
        sc.Subtable(key="sea", doc="waves", default=None, default_text="none", table=_SEA),
        sc.Subtable(key="tide", doc="a tide on every part without its own", default=None,
                    default_text="none", table="water.tide"),
    ),
)  # fmt: skip

WATER_SCHEMA: tuple[sc.Table | sc.Variants, ...] = (WATER, DEPTH_PROFILE, SHEAR, EDDY, GRID, SEA,
                                                     TIDE)  # fmt: skip
WATER_FILE = sc.Table(
    "",
    "A water file (--water): a [water] table and nothing else.",
    (sc.Subtable(key="water", doc="the water", table="water"),),
)


def _make(source: str, where: str, build: Callable[..., object], **values: object) -> object:
    """A water part, the file and table named on a rule the part itself checks."""
    try:
        return build(**values)
    except InputError as exc:
        raise InputError(f"{source}: {where}: {exc}") from None


def _tide(source: str, where: str, data: dict | None, default: wk.Tide | None) -> wk.Tide | None:
    if data is None:
        return default
    return _make(source, where, wk.Tide, **TIDE.at(where).read(source, data))


def _with_tide(source: str, where: str, values: dict, common: wk.Tide | None) -> dict:
    return {**values, "tide": _tide(source, f"{where}.tide", values["tide"], common)}


def _profile(source: str, where: str, data: dict, common: wk.Tide | None) -> object:
    kind, v = DEPTH_PROFILE.at(where).read(source, data)
    v = _with_tide(source, where, v, common)
    if kind == "power_law":
        return _make(source, where, wk.PowerLawProfile, **v)
    if kind == "log":
        return _make(source, where, wk.LogProfile, **v)
    return _make(source, where, wk.TabulatedProfile, **v)


def _grid(source: str, data: dict, folder: Path, common: wk.Tide | None) -> wk.GriddedField:
    v = _with_tide(source, "water.grid", GRID.read(source, data), common)
    path = Path(v.pop("path")).expanduser()
    path = path if path.is_absolute() else folder / path
    if not path.is_file():
        raise InputError(f"{source}: water.grid.path: no NetCDF file {path} (a relative path is "
                         f"taken from the folder of {source})")  # fmt: skip
    # imported here: xarray (most of a second) only where a scenario has a grid
    from auvsim.physics.water.gridded import load_grid

    try:
        return load_grid(path, v["origin_lat_deg"], v["origin_lon_deg"], v["tide"])
    except (OSError, ValueError) as exc:  # not NetCDF, or not readable as one
        raise InputError(f"{source}: water.grid.path: {path} is not a readable NetCDF file: "
                         f"{exc}") from None  # fmt: skip
    except InputError as exc:
        raise InputError(f"{source}: water.grid: {exc}") from None


def _sea(source: str, data: dict) -> object:
    kind, v = SEA.read(source, data)
    depth = v.pop("water_depth_m")
    v["water_depth_m"] = ww.INFINITE_DEPTH if depth is None else depth
    if kind == "regular":
        return _make(source, _SEA, ww.RegularWave, **v)
    code, hs, tp = v.pop("sea_state"), v.pop("hs_m"), v.pop("tp_s")
    if code is not None:
        if hs is not None or tp is not None:
            raise InputError(f"{source}: {_SEA}: give sea_state or hs_m and tp_s, not both")
        return _make(source, _SEA, ww.wmo_sea, code=code, **v)
    if hs is None or tp is None:
        raise InputError(f"{source}: {_SEA}: an irregular sea needs sea_state, or both hs_m and "
                         f"tp_s (got hs_m = {hs}, tp_s = {tp})")  # fmt: skip
    return _make(source, _SEA, ww.IrregularSea, hs_m=hs, tp_s=tp, **v)


def read_water(source: str, data: object, folder: Path) -> WaterSpec:
    """The WaterSpec of a [water] table's contents; `folder` is where a grid's relative path
    starts (the TOML file's folder)."""
    v = WATER.read(source, data)
    common = _tide(source, "water.tide", v["tide"], None)
    parts: list[object] = []
    for i, item in enumerate(v["depth_profile"]):
        parts.append(_profile(source, f"{_PROFILE}[{i}]", item, common))
    for key, table, build in (("shear", SHEAR, wk.LinearShear), ("eddy", EDDY, wk.LambOseenEddy)):
        for i, item in enumerate(v[key]):
            where = f"water.{key}[{i}]"
            values = _with_tide(source, where, table.at(where).read(source, item), common)
            parts.append(_make(source, where, build, **values))
    if v["grid"] is not None:
        parts.append(_grid(source, v["grid"], folder, common))
    if v["sea"] is not None:
        parts.append(_sea(source, v["sea"]))
    return WaterSpec(tuple(parts))


def load_water(path: str | Path) -> WaterSpec:
    """A water file: a TOML file holding a [water] table and nothing else."""
    path = Path(path)
    source = str(path)
    if not path.is_file():
        raise InputError(f"water file {source} does not exist")
    try:
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as exc:
        raise InputError(f"water file {source} is unreadable: {exc}") from None
    return read_water(source, WATER_FILE.read(source, data)["water"], path.parent)
