"""What each navigation sensor is: its settings, with units, ranges and typical defaults.

One dataclass a sensor. Each setting carries its allowed range, unit and meaning in its
metadata (a `Limit`), checked when the spec is made and read by the scenario schema
(auvsim/experiments/sensor_tables.py), so the Python API and the TOML files share one set of
ranges and defaults. The defaults are typical datasheet figures; docs/navigation.md gives the
sources.
"""

import dataclasses
import numbers
from dataclasses import dataclass, field
from typing import Any

from auvsim.errors import InputError, require_range
from auvsim.physics.currents import SEED_RANGE

MAX_RATE_HZ = 1000.0  # faster than any navigation sensor's output
MAX_LATENCY_S = 10.0
MAX_DEPTH_M = 11_000.0  # the deepest ocean
DVL_MODES = ("bottom", "water")


@dataclass(frozen=True)
class Limit:
    """The allowed range [low, high] (low open if asked), unit and meaning of one setting."""

    doc: str
    unit: str
    low: float
    high: float
    low_open: bool = False
    integer: bool = False


def setting(default: Any, doc: str, unit: str, low: float, high: float, **kw: bool) -> Any:
    """A dataclass field with its Limit."""
    return field(default=default, metadata={"limit": Limit(doc, unit, low, high, **kw)})


def choice(default: str, doc: str, choices: tuple[str, ...]) -> Any:
    """A dataclass field that takes one of a few words."""
    return field(default=default, metadata={"choices": choices, "doc": doc})


def _rate(default: float) -> Any:
    doc = "output rate: a new measurement every 1 / rate_hz"
    return setting(default, doc, "Hz", 0.0, MAX_RATE_HZ, low_open=True)


def _latency(default: float) -> Any:
    return setting(default, "delay from a measurement to its output", "s", 0.0, MAX_LATENCY_S)


class _Checked:
    """Checks every setting against its Limit (or its choices) when the spec is made."""

    def __post_init__(self) -> None:
        for f in dataclasses.fields(self):  # type: ignore[arg-type]
            value, name = getattr(self, f.name), f"{type(self).__name__}.{f.name}"
            lim = f.metadata.get("limit")
            if lim is not None and not (value is None and f.default is None):
                whole = isinstance(value, numbers.Integral) and not isinstance(value, bool)
                if lim.integer and not whole:
                    raise InputError(
                        f"{name} must be an integer in [{lim.low}, {lim.high}], got {value!r}"
                    )
                require_range(name, value, lim.low, lim.high, low_open=lim.low_open, unit=lim.unit)
            elif "choices" in f.metadata and value not in f.metadata["choices"]:
                raise InputError(f"{name} must be one of {f.metadata['choices']}, got {value!r}")


@dataclass(frozen=True)
class AhrsSpec(_Checked):
    """Attitude and heading reference system: roll, pitch and heading."""

    heading_noise_deg: float = setting(0.3, "std of the heading's white noise", "deg", 0, 30)
    heading_bias_deg: float = setting(
        0.5, "constant heading error (e.g. residual magnetic deviation)", "deg", -30, 30
    )
    attitude_noise_deg: float = setting(0.05, "std of roll's and pitch's white noise", "deg", 0, 30)
    attitude_bias_deg: float = setting(0.1, "constant roll and pitch error", "deg", -30, 30)
    rate_hz: float = _rate(50.0)
    latency_s: float = _latency(0.01)


@dataclass(frozen=True)
class GyroSpec(_Checked):
    """Rate gyro, three axes: white noise, and a bias that starts at bias_dps and walks."""

    noise_dps: float = setting(0.02, "std of each output sample's white noise", "deg/s", 0, 100)
    bias_dps: float = setting(3e-4, "bias of each axis at t = 0", "deg/s", -10, 10)
    bias_walk_dps_rts: float = setting(
        5e-6, "bias random walk: the bias's std grows as this times sqrt(t)", "deg/s/sqrt(s)", 0, 1
    )
    rate_hz: float = _rate(100.0)
    latency_s: float = _latency(0.0)


@dataclass(frozen=True)
class DepthSensorSpec(_Checked):
    """Pressure depth sensor."""

    noise_m: float = setting(0.005, "std of the white noise", "m", 0, 100)
    bias_m: float = setting(
        0.0, "constant error (e.g. an offset or a water density off)", "m", -100, 100
    )
    rate_hz: float = _rate(10.0)
    latency_s: float = _latency(0.0)


@dataclass(frozen=True)
class DvlSpec(_Checked):
    """Doppler velocity log: body-frame velocity over the seabed (bottom track) or through the
    water (water track)."""

    mode: str = choice(
        "bottom",
        "bottom: over ground while the seabed is within bottom_range_m, through the water "
        "beyond (water track); water: through the water always",
        DVL_MODES,
    )
    noise_fraction: float = setting(
        0.003, "std of each axis's noise: this fraction of the speed", "", 0, 0.5
    )
    noise_mps: float = setting(0.002, "std of each axis's noise: plus this", "m/s", 0, 1)
    bottom_range_m: float = setting(
        90.0, "largest altitude over the seabed with bottom lock", "m", 0, MAX_DEPTH_M,
        low_open=True,
    )  # fmt: skip
    rate_hz: float = _rate(5.0)
    latency_s: float = _latency(0.0)


@dataclass(frozen=True)
class GnssSpec(_Checked):
    """GNSS receiver: horizontal position fixes, only with the antenna at the surface."""

    noise_m: float = setting(2.0, "std of a fix's north and of its east error", "m", 0, 100)
    surface_depth_m: float = setting(
        0.5, "fixes only at depths up to this (the antenna above the water)", "m", 0, MAX_DEPTH_M
    )
    rate_hz: float = _rate(1.0)
    latency_s: float = _latency(0.0)


@dataclass(frozen=True)
class SensorSuite(_Checked):
    """The vehicle's navigation sensors and the seabed its DVL sees."""

    seed: int = setting(
        0, "seed of the sensors' random numbers: the same seed, the same run", "", *SEED_RANGE,
        integer=True,
    )  # fmt: skip
    seabed_depth_m: float | None = setting(
        None, "depth of a flat seabed (none: beyond any DVL's reach)", "m", 0, MAX_DEPTH_M,
        low_open=True,
    )  # fmt: skip
    ahrs: AhrsSpec = field(default_factory=AhrsSpec)
    gyro: GyroSpec = field(default_factory=GyroSpec)
    depth: DepthSensorSpec = field(default_factory=DepthSensorSpec)
    dvl: DvlSpec = field(default_factory=DvlSpec)
    gnss: GnssSpec = field(default_factory=GnssSpec)

    def __post_init__(self) -> None:
        super().__post_init__()
        kinds = (AhrsSpec, GyroSpec, DepthSensorSpec, DvlSpec, GnssSpec)
        for name, kind in zip(("ahrs", "gyro", "depth", "dvl", "gnss"), kinds, strict=True):
            if not isinstance(getattr(self, name), kind):
                raise TypeError(f"SensorSuite.{name} must be a {kind.__name__}")
