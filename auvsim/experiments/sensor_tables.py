"""The scenario file's [sensors] tables, made from the navigation specs' own settings
(auvsim/navigation/specs.py: each setting's range, unit, default and meaning), so a file and
the Python API accept the same values."""

import dataclasses

from auvsim.errors import InputError
from auvsim.experiments import schema as sc
from auvsim.navigation.specs import (
    AhrsSpec,
    DepthSensorSpec,
    DvlSpec,
    GnssSpec,
    GyroSpec,
    SensorSuite,
)

SENSOR_KINDS = {
    "ahrs": (AhrsSpec, "the AHRS (attitude and heading): white noise, constant bias"),
    "gyro": (GyroSpec, "the rate gyro: white noise, bias random walk"),
    "depth": (DepthSensorSpec, "the depth sensor"),
    "dvl": (DvlSpec, "the Doppler velocity log"),
    "gnss": (GnssSpec, "the GNSS receiver"),
}


def _fields(cls: type) -> tuple[sc.Field, ...]:
    out: list[sc.Field] = []
    for f in dataclasses.fields(cls):
        if "choices" in f.metadata:
            out.append(
                sc.Choice(key=f.name, doc=f.metadata["doc"], default=f.default,
                          choices=f.metadata["choices"])
            )  # fmt: skip
            continue
        lim = f.metadata.get("limit")
        if lim is None:  # a sensor's own table
            doc = SENSOR_KINDS[f.name][1]
            out.append(
                sc.Subtable(key=f.name, doc=doc, default=None, default_text="the defaults",
                            table=f"sensors.{f.name}")
            )  # fmt: skip
        elif lim.integer:
            out.append(sc.Integer(key=f.name, doc=lim.doc, default=f.default, low=int(lim.low),
                                  high=int(lim.high)))  # fmt: skip
        else:
            out.append(
                sc.Number(key=f.name, doc=lim.doc, default=f.default, unit=lim.unit,
                          low=lim.low, high=lim.high, low_open=lim.low_open,
                          default_text="none" if f.default is None else "")
            )  # fmt: skip
    return tuple(out)


SENSORS = sc.Table(
    "sensors",
    "Navigation sensors (docs/navigation.md): the heading controller reads the AHRS heading and "
    "the gyro's yaw rate, and dead reckoning from the AHRS and the DVL is recorded with its "
    "drift. Each sensor's table may be left out (its defaults, typical datasheet figures). "
    "Not combined with [sensor].",
    _fields(SensorSuite),
)
SENSOR_TABLES = tuple(
    sc.Table(f"sensors.{key}", f"{doc[0].upper()}{doc[1:]} (docs/navigation.md).", _fields(cls))
    for key, (cls, doc) in SENSOR_KINDS.items()
)


def read_sensors(source: str, data: dict) -> SensorSuite:
    """The [sensors] table of a scenario file as a SensorSuite."""
    top = SENSORS.read(source, data)
    parts = {}
    for table, (key, (cls, _)) in zip(SENSOR_TABLES, SENSOR_KINDS.items(), strict=True):
        values = table.read(source, top.pop(key) or {})
        parts[key] = _made(source, table.path, cls, values)
    return _made(source, SENSORS.path, SensorSuite, {**top, **parts})


def _made(source: str, path: str, cls: type, values: dict):
    try:
        return cls(**values)
    except InputError as exc:  # the schema checks first; this names the file if it did not
        raise InputError(f"{source}: [{path}] {exc}") from None
