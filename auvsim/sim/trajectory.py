"""Recorded runs: preallocated columns with units in their names, saved as CSV, NPZ, JSON."""

import csv
import math
import zipfile
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from auvsim import jsonio
from auvsim.errors import InputError
from auvsim.outputs import RUN_STEM_LENGTH, atomic_write, result_set, safe_stem
from auvsim.sim.state_kernel import fill_row

if TYPE_CHECKING:
    import pandas

    from auvsim.physics.plugin import HydrodynamicLayer
    from auvsim.sim.sample import Sample

BASE_COLUMNS = (
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
    "heading_unwrapped_deg",
    "u_mps",
    "v_mps",
    "w_mps",
    "p_dps",
    "q_dps",
    "r_dps",
    "u_rel_mps",
    "v_rel_mps",
    "w_rel_mps",
    "rudder_deg",
    "rudder_cmd_deg",
    "stern_plane_deg",
    "thrust_N",
    "current_speed_mps",
    "current_dir_deg",
    "water_X_N",
    "water_Y_N",
    "water_Z_N",
    "water_K_Nm",
    "water_M_Nm",
    "water_N_Nm",
)


class Trajectory:
    """Columns of one run, one row per control sample, plus metadata."""

    def __init__(self, columns: dict[str, np.ndarray], meta: dict):
        self.columns = columns
        self.meta = meta

    def __len__(self) -> int:
        return len(self.columns["t_s"])

    def __getitem__(self, name: str) -> np.ndarray:
        return self.columns[name]

    def summary(self) -> dict:
        c = self.columns
        return {
            **self.meta,
            "samples": len(self),
            "duration_s": float(c["t_s"][-1]),
            "final_position_ned_m": [float(c[k][-1]) for k in ("x_m", "y_m", "z_m")],
            "final_heading_deg": float(c["heading_deg"][-1]),
            "heading_change_deg": float(
                c["heading_unwrapped_deg"][-1] - c["heading_unwrapped_deg"][0]
            ),
            "mean_speed_mps": float(np.mean(c["u_mps"])),
            "max_abs_rudder_deg": float(np.max(np.abs(c["rudder_deg"]))),
            "final_yaw_rate_dps": float(c["r_dps"][-1]),
        }

    def to_pandas(self) -> "pandas.DataFrame":
        """The columns as a DataFrame (units in the column names), the metadata in .attrs."""
        import pandas

        frame = pandas.DataFrame({k: np.asarray(v) for k, v in self.columns.items()})
        frame.attrs.update(self.meta)
        return frame

    def save(self, out_dir: Path, stem: str = "trajectory", force: bool = False) -> list[Path]:
        """Write <stem>.csv, <stem>.npz and <stem>.json as one result set in out_dir (see
        auvsim.outputs: a folder auvsim did not write is refused; its own earlier result is
        replaced only with force=True)."""
        safe_stem(stem, "stem", RUN_STEM_LENGTH)
        with result_set(Path(out_dir), "Trajectory.save", force, flag="out_dir") as staging:
            names = [p.name for p in self.write_files(staging, stem)]
        return [Path(out_dir).absolute() / n for n in names]

    def write_files(self, folder: Path, stem: str) -> list[Path]:
        """Write <stem>.csv, .npz and .json into an existing folder, each file atomically."""
        safe_stem(stem, "stem", RUN_STEM_LENGTH)
        names = list(self.columns)
        # + 0.0: the CSV, read by people, shows 0 for a negative zero; the npz keeps the bits
        data = np.column_stack([self.columns[n] for n in names]) + 0.0

        def write_csv(f):
            w = csv.writer(f)
            w.writerow(names)
            for row in data:
                w.writerow([f"{x:.9g}" for x in row])

        def write_npz(f):
            np.savez_compressed(f, **self.columns)

        def write_json(f):
            f.write(jsonio.dumps(self.summary(), indent=2))

        return [
            atomic_write(Path(folder) / f"{stem}.{ext}", writer, mode)
            for ext, writer, mode in (
                ("csv", write_csv, "w"),
                ("npz", write_npz, "wb"),
                ("json", write_json, "w"),
            )
        ]


class Recorder:
    """Fills a run's preallocated table, one row a control sample (one numpy assignment a
    row: per-column writes cost more than a physics step), and holds it as a Trajectory whose
    base columns are views of the table."""

    def __init__(self, n: int, meta: dict):
        # the run loop's compiled call fills rows of `table` itself and keeps `last_heading_deg`
        self.table = np.full((n, len(BASE_COLUMNS)), np.nan)
        columns = {name: self.table[:, i] for i, name in enumerate(BASE_COLUMNS)}
        self.trajectory = Trajectory(columns, meta)
        self.last_heading_deg: float | None = None  # the last row's unwrapped heading
        self._extras: dict[str, np.ndarray] = {}  # the extra columns, by name

    def store(
        self,
        k: int,
        t_s: float,
        s: "Sample",
        rudder_cmd_rad: float,
        thrust_n: float,
        layer: "HydrodynamicLayer",
        extras: dict[str, float] | None = None,
    ) -> None:
        current_speed, current_dir = water_columns(s.water_ned)
        last = self.last_heading_deg
        self.last_heading_deg = fill_row(
            self.table, k, t_s, s.state, 0.0 if last is None else last, last is None,
            s.rudder_rad, rudder_cmd_rad, s.stern_plane_rad, thrust_n, current_speed,
            current_dir, layer.wrench,
        )  # fmt: skip
        if extras:
            self.store_extras(k, extras)

    def store_extras(self, k: int, extras: dict[str, float]) -> None:
        """Row k of the extra columns (made, NaN-filled, at a signal's first value; a name
        that is empty or a recorded column's is refused, not written over it, and so is
        anything but a mapping of numbers)."""
        try:
            items = extras.items()
        except AttributeError:  # a list or a number: numpy's and Python's messages name neither
            raise InputError(
                f"extra_signals must return a mapping {{column name: number}} (dict[str, "
                f"float]), got a {type(extras).__name__}: {extras!r:.80}"
            ) from None
        for name, value in items:
            column = self._extras.get(name)
            if column is None:
                column = self._new_extra(name)
            try:
                column[k] = value
            except (TypeError, ValueError):
                raise InputError(
                    f"extra signal {name!r} must be a number, got {value!r:.80}"
                ) from None

    def _new_extra(self, name: str) -> np.ndarray:
        c = self.trajectory.columns
        if not isinstance(name, str) or not name:
            raise InputError(f"an extra signal's name must be a non-empty string, got {name!r}")
        if name in c:
            raise InputError(f"extra signal {name!r} is a column the run records itself: name "
                             "it otherwise")  # fmt: skip
        column = c[name] = self._extras[name] = np.full(len(self.table), np.nan)
        return column


def water_columns(water_ned: "np.ndarray | None") -> tuple[float, float]:
    """The record's current_speed_mps and current_dir_deg (horizontal, clockwise from north)
    of the water's NED velocity at the CB (None: still water)."""
    if water_ned is None:
        return 0.0, 0.0
    return (math.hypot(water_ned[0], water_ned[1]),
            math.degrees(math.atan2(water_ned[1], water_ned[0])) % 360.0)  # fmt: skip


def load_npz(path: Path, required: tuple[str, ...] = ("t_s",)) -> Trajectory:
    """A trajectory written by Trajectory.save, with at least the `required` columns (each
    reader names what it draws); anything else is refused by name."""
    try:
        with np.load(path, allow_pickle=False) as z:
            columns = {k: z[k] for k in z.files}
    except (OSError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError(f"trajectory file {path} is unreadable: {exc}") from None
    missing = [c for c in required if c not in columns]
    if missing:
        raise InputError(f"trajectory file {path} lacks the columns {missing[:5]}")
    n = len(columns["t_s"])
    for name, values in columns.items():
        if values.ndim != 1 or len(values) != n or values.dtype.kind not in "fiu":
            raise InputError(f"trajectory file {path}: column {name} is not {n} numbers")
    return Trajectory(columns, {"source": str(path)})
