"""A declarative schema for TOML input files: each field states its type, unit, default,
allowed range and meaning once. The reader checks a file against it (every error names the
file, table and key, and states what is allowed) and the documentation is printed from it
(auvsim/experiments/scenario_docs.py), so the two cannot drift apart.
"""

import math
import numbers
from dataclasses import dataclass, replace

from auvsim.errors import InputError
from auvsim.outputs import FILE_STEM_RULE, safe_stem


class _Required:
    def __repr__(self) -> str:
        return "required"


REQUIRED = _Required()


def _is_number(value: object) -> bool:
    """A real number: TOML's integers and floats (a bool is not a number)."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)


def _is_finite(value: numbers.Real) -> bool:
    try:
        return math.isfinite(value)
    except OverflowError:  # an integer beyond the range of a float
        return False


def interval_text(low, high, low_open: bool = False, high_open: bool = False) -> str:
    """[low, high] with open ends where asked; an infinite end is open (inf is refused)."""
    left = "(" if low_open or low is None else "["
    right = ")" if high_open or high is None else "]"
    lo = "-inf" if low is None else f"{low:g}"
    hi = "inf" if high is None else f"{high:g}"
    return f"{left}{lo}, {hi}{right}"


@dataclass(frozen=True, kw_only=True)
class Field:
    """One key of a table. `read` checks a value the file gave and returns it as the program
    uses it; `kind` and `allowed` say in words what it accepts (for errors and docs)."""

    key: str
    doc: str
    default: object = REQUIRED
    default_text: str = ""  # the docs' words for a default that is not a plain value
    unit: str = ""

    kind = "value"

    def read(self, name: str, value: object) -> object:
        raise NotImplementedError

    def allowed(self) -> str:
        raise NotImplementedError

    def default_shown(self) -> str:
        if self.default_text:
            return self.default_text
        if self.default is REQUIRED:
            return "required"
        return _toml(self.default)

    def _refuse(self, name: str, value: object) -> InputError:
        return InputError(f"{name} must be {self.allowed()}, got {value!r}")


@dataclass(frozen=True, kw_only=True)
class Number(Field):
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False

    kind = "number"

    def read(self, name: str, value: object) -> float:
        if not (_is_number(value) and _is_finite(value) and self._inside(value)):
            raise self._refuse(name, value)
        return float(value)

    def _inside(self, x: float) -> bool:
        low, high = self.low, self.high
        above = low is None or (x > low if self.low_open else x >= low)
        below = high is None or (x < high if self.high_open else x <= high)
        return above and below

    def allowed(self) -> str:
        if self.low is None and self.high is None:
            return f"a finite number ({self.unit})" if self.unit else "a finite number"
        unit = f" {self.unit}" if self.unit else ""
        span = interval_text(self.low, self.high, self.low_open, self.high_open)
        return f"a number in {span}{unit}"


@dataclass(frozen=True, kw_only=True)
class Integer(Field):
    low: int
    high: int

    kind = "integer"

    def read(self, name: str, value: object) -> int:
        # 1.7 (or 3.0) is refused, not truncated: integers are written as integers
        if isinstance(value, bool) or not isinstance(value, numbers.Integral):
            raise self._refuse(name, value)
        if not self.low <= value <= self.high:
            raise self._refuse(name, value)
        return int(value)

    def allowed(self) -> str:
        return f"an integer in [{self.low}, {self.high}]"


@dataclass(frozen=True, kw_only=True)
class Text(Field):
    kind = "string"

    def read(self, name: str, value: object) -> str:
        if not isinstance(value, str):
            raise self._refuse(name, value)
        return value

    def allowed(self) -> str:
        return "a string"


# A name that is used as a file name: no folders, no hidden files, no surprises in a shell.
@dataclass(frozen=True, kw_only=True)
class FileStem(Field):
    kind = "string"

    def read(self, name: str, value: object) -> str:
        return safe_stem(value, name)

    def allowed(self) -> str:
        return FILE_STEM_RULE


@dataclass(frozen=True, kw_only=True)
class Texts(Field):
    kind = "list of strings"

    def read(self, name: str, value: object) -> tuple[str, ...]:
        if not (isinstance(value, list | tuple) and all(isinstance(v, str) for v in value)):
            raise self._refuse(name, value)
        return tuple(value)

    def allowed(self) -> str:
        return "a list of strings"


@dataclass(frozen=True, kw_only=True)
class Choice(Field):
    choices: tuple[str, ...]

    kind = "string"

    def read(self, name: str, value: object) -> str:
        if not (isinstance(value, str) and value in self.choices):
            raise self._refuse(name, value)
        return value

    def allowed(self) -> str:
        return "one of " + ", ".join(f'"{c}"' for c in self.choices)


@dataclass(frozen=True, kw_only=True)
class Pair(Field):
    """Two finite numbers [start, end], start < end (a time window)."""

    kind = "pair of numbers"

    def read(self, name: str, value: object) -> tuple[float, float]:
        if not (
            isinstance(value, list | tuple)
            and len(value) == 2
            and all(_is_number(v) and _is_finite(v) for v in value)
            and value[0] < value[1]
        ):
            raise self._refuse(name, value)
        return float(value[0]), float(value[1])

    def allowed(self) -> str:
        unit = f" ({self.unit})" if self.unit else ""
        return f"two finite numbers [start, end]{unit} with start < end"


@dataclass(frozen=True, kw_only=True)
class Rows(Field):
    """A list of rows of numbers, one column per entry of `columns`."""

    columns: tuple[Number, ...]

    kind = "list of rows"

    def read(self, name: str, value: object) -> tuple[tuple[float, ...], ...]:
        if not isinstance(value, list | tuple):
            raise self._refuse(name, value)
        rows = []
        for i, row in enumerate(value):
            if not (isinstance(row, list | tuple) and len(row) == len(self.columns)):
                raise InputError(f"{name}[{i}] must be a row {self._header()}, got {row!r}")
            rows.append(
                tuple(
                    c.read(f"{name}[{i}].{c.key}", v)
                    for c, v in zip(self.columns, row, strict=True)
                )
            )
        return tuple(rows)

    def _header(self) -> str:
        return "[" + ", ".join(c.key for c in self.columns) + "]"

    def allowed(self) -> str:
        each = "; ".join(f"{c.key}: {c.allowed()}" for c in self.columns)
        return f"a list of rows {self._header()} ({each})"


@dataclass(frozen=True, kw_only=True)
class Subtable(Field):
    """A nested table, read by its own Table (or Variants) in the parser."""

    table: str  # its dotted path, for the docs' cross-reference

    kind = "table"

    def read(self, name: str, value: object) -> dict:
        if not isinstance(value, dict):
            raise self._refuse(name, value)
        return value

    def allowed(self) -> str:
        return f"a table, see [{self.table}]"


@dataclass(frozen=True, kw_only=True)
class Subtables(Field):
    """An array of tables (TOML's [[path]], one per item), each read by its own Table (or
    Variants) in the parser."""

    table: str  # its dotted path, for the docs' cross-reference

    kind = "array of tables"

    def read(self, name: str, value: object) -> tuple[dict, ...]:
        if not (isinstance(value, list | tuple) and all(isinstance(v, dict) for v in value)):
            raise self._refuse(name, value)
        return tuple(value)

    def allowed(self) -> str:
        return f"tables [[{self.table}]], see [{self.table}]"


@dataclass(frozen=True)
class Table:
    """The fields of one TOML table; path is "" for the top level, else dotted. A table of
    Variants has one Table per kind, its `variant` the kind's name."""

    path: str
    doc: str
    fields: tuple[Field, ...]
    variant: str = ""

    def title(self) -> str:
        where = f"[{self.path}]" if self.path else "the top level"
        return f'{where} with kind = "{self.variant}"' if self.variant else where

    def at(self, path: str) -> "Table":
        """The same table read at another path (an item of an array, a nested copy), so that
        errors name the key where it was written."""
        return replace(self, path=path)

    def name(self, source: str, key: str) -> str:
        """A key as the user wrote it: file, table and key."""
        return f"{source}: {self.path}.{key}" if self.path else f"{source}: {key}"

    def read(self, source: str, data: object) -> dict[str, object]:
        """Every field: checked, with defaults filled in. An unknown key is an error, so a
        misspelt key cannot be silently ignored."""
        if not isinstance(data, dict):
            raise InputError(f"{source}: {self.title()} must be a table, got {data!r}")
        known = [f.key for f in self.fields]
        unknown = sorted((k for k in data if k not in known), key=repr)
        if unknown:
            allowed = ", ".join(["kind", *known] if self.variant else known)
            raise InputError(
                f"{source}: unknown field(s) in {self.title()}: {unknown}; known: {allowed}"
            )
        out = {}
        for f in self.fields:
            if f.key in data:
                out[f.key] = f.read(self.name(source, f.key), data[f.key])
            elif f.default is REQUIRED:
                raise InputError(f"{self.name(source, f.key)} is required ({f.allowed()})")
            else:
                out[f.key] = f.default
        return out


@dataclass(frozen=True)
class Variants:
    """A table whose layout depends on its `kind` key: one Table (the other keys) per kind."""

    doc: str
    tables: tuple[Table, ...]

    def __post_init__(self) -> None:
        assert len({t.path for t in self.tables}) == 1 and all(t.variant for t in self.tables)

    @property
    def path(self) -> str:
        return self.tables[0].path

    def at(self, path: str) -> "Variants":
        return Variants(self.doc, tuple(t.at(path) for t in self.tables))

    @property
    def kind(self) -> Choice:
        return Choice(key="kind", doc=self.doc, choices=tuple(t.variant for t in self.tables))

    def read(self, source: str, data: object) -> tuple[str, dict[str, object]]:
        if not isinstance(data, dict):
            raise InputError(f"{source}: [{self.path}] must be a table, got {data!r}")
        name = f"{source}: {self.path}.kind"
        if "kind" not in data:
            raise InputError(f"{name} is required ({self.kind.allowed()})")
        kind = self.kind.read(name, data["kind"])
        rest = {k: v for k, v in data.items() if k != "kind"}
        return kind, self.tables[self.kind.choices.index(kind)].read(source, rest)


def _toml(value: object) -> str:
    """A default as it would be written in the file."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return f'"{value}"'
    if isinstance(value, list | tuple):
        return "[" + ", ".join(_toml(v) for v in value) + "]"
    return f"{value:g}" if isinstance(value, float) else str(value)
