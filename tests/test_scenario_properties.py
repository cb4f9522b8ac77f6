"""Property: any scenario dict, valid or not, is parsed into a Scenario or refused with an
InputError that names the file; never another exception. Parse only, no simulation."""

import re
import string
import tomllib

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

from auvsim.errors import InputError
from auvsim.experiments import schema as sc
from auvsim.experiments.catalog import scenario_folder
from auvsim.experiments.scenarios import SCHEMA, Scenario, parse_scenario
from auvsim.outputs import FILE_STEM

TABLES = {entry.path: entry for entry in SCHEMA}
SHIPPED = sorted(scenario_folder().glob("*.toml"))

# anything a TOML file (or a Python caller) could put where a value belongs
JUNK = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(),
    st.integers(min_value=2**63, max_value=2**1100),  # beyond a float
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=6),
    st.lists(st.one_of(st.integers(), st.floats(), st.text(max_size=2)), max_size=4),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2),
)


def finite(low=None, high=None) -> st.SearchStrategy[float]:
    return st.floats(
        min_value=-1e4 if low is None else low,
        max_value=1e4 if high is None else high,
        allow_nan=False,
    )


def valid(f: sc.Field) -> st.SearchStrategy:
    """Values of the field's type and range (the rules across fields may still refuse them)."""
    if isinstance(f, sc.Number):
        return finite(f.low, f.high) | st.integers(
            min_value=None if f.low is None else int(f.low),
            max_value=None if f.high is None else int(f.high),
        )
    if isinstance(f, sc.Integer):
        return st.integers(f.low, f.high)
    if isinstance(f, sc.FileStem):
        return st.from_regex(FILE_STEM, fullmatch=True)
    if isinstance(f, sc.Choice):
        return st.sampled_from(f.choices)
    if isinstance(f, sc.Texts):
        return st.lists(st.text(max_size=5), max_size=3)
    if isinstance(f, sc.Pair):
        return st.lists(finite(0, 500), min_size=2, max_size=2).map(sorted)
    if isinstance(f, sc.Rows):
        row = st.tuples(*(valid(c) for c in f.columns)).map(list)
        return st.lists(row, max_size=4)
    if isinstance(f, sc.Subtable):
        return table(TABLES[f.table])
    if isinstance(f, sc.Subtables):
        return st.lists(table(TABLES[f.table]), max_size=2)
    if f.key == "vehicle":
        return st.sampled_from(["sailfish", "remus100", "nosuch"])
    return st.text(max_size=8)


def table(entry: sc.Table | sc.Variants) -> st.SearchStrategy[dict]:
    """A dict for this table: each key present or not, valid or junk, plus unknown keys."""
    tables = entry.tables if isinstance(entry, sc.Variants) else (entry,)
    fields = {f.key: f for t in tables for f in t.fields}
    if isinstance(entry, sc.Variants):
        fields["kind"] = entry.kind
    optional = {k: valid(f) | JUNK for k, f in fields.items()}
    unknown = st.dictionaries(
        st.text(string.ascii_lowercase, min_size=1, max_size=4), JUNK, max_size=1
    )
    return st.builds(lambda d, u: {**u, **d}, st.fixed_dictionaries({}, optional=optional), unknown)


def edited(base: dict, edits: list[tuple[int, str, object]]) -> dict:
    """The base with some keys of its tables set, deleted or added."""
    data = {k: (dict(v) if isinstance(v, dict) else v) for k, v in base.items()}
    tables = [data, *(v for v in data.values() if isinstance(v, dict))]
    for which, key, value in edits:
        where = tables[which % len(tables)]
        if value is DELETE:
            where.pop(key, None)
        else:
            where[key] = value
    return data


DELETE = object()
KEYS = sorted({f.key for e in SCHEMA for t in getattr(e, "tables", (e,)) for f in t.fields})
NEAR_VALID = st.builds(
    edited,
    st.sampled_from([tomllib.loads(p.read_text()) for p in SHIPPED]),
    st.lists(
        st.tuples(
            st.integers(0, 10),
            st.sampled_from([*KEYS, "kind", "colour"]),
            JUNK | st.just(DELETE) | st.floats(0, 100),
        ),
        max_size=3,
    ),
)


def parses_or_refuses(data: object) -> None:
    try:
        result = parse_scenario(data, "probe.toml")
    except InputError as exc:
        assert str(exc).startswith("probe.toml: "), exc
        event("refused")
    else:
        assert isinstance(result, Scenario)
        event("parsed")


FAST = settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(table(TABLES[""]))
def test_any_scenario_from_the_schema_is_parsed_or_refused(data):
    parses_or_refuses(data)


@FAST
@given(NEAR_VALID)
def test_any_edit_of_a_shipped_scenario_is_parsed_or_refused(data):
    parses_or_refuses(data)


@pytest.mark.parametrize("data", [None, 5, [], "name = 'x'", {1: 2}, {None: 1, "a": 2}])
def test_not_even_a_table_is_refused(data):
    with pytest.raises(InputError, match=re.escape("probe.toml: ")):
        parse_scenario(data, "probe.toml")
