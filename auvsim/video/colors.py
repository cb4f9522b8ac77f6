"""The colours of the runs in a video: by controller name, given by the caller, or spare ones."""

from collections.abc import Mapping, Sequence

from auvsim.errors import InputError

RGBA = tuple[float, float, float, float]
CONTROLLER_COLORS: dict[str, RGBA] = {
    "pid": (0.15, 0.45, 1.0, 1.0),  # blue
    "mfac": (0.95, 0.2, 0.15, 1.0),  # red
    "adrc-mfac": (0.2, 0.85, 0.3, 1.0),  # green
    "fuzzy-adrc-mfac": (1.0, 0.45, 0.8, 1.0),  # pink
}
# Further runs whose names have no colour of their own, in this order.
SPARE_COLORS: tuple[RGBA, ...] = (
    (1.0, 0.6, 0.1, 1.0), (0.2, 0.9, 0.95, 1.0), (0.65, 0.4, 1.0, 1.0), (0.92, 0.92, 0.92, 1.0),
)  # fmt: skip


def run_colors(names: list[str], given: Mapping[str, Sequence[float]]) -> dict[str, RGBA]:
    """A colour per run name: given (checked), else CONTROLLER_COLORS, else SPARE_COLORS."""
    spare = iter(SPARE_COLORS * (1 + len(names) // len(SPARE_COLORS)))
    out = {}
    for name in names:
        if name in given:
            out[name] = checked_rgba(f"colors[{name!r}]", given[name])
        else:
            out[name] = CONTROLLER_COLORS.get(name) or next(spare)
    return out


def checked_rgba(name: str, value: Sequence[float]) -> RGBA:
    """3 or 4 numbers in [0, 1] as RGBA (alpha 1 when not given); InputError names the field."""
    try:
        v = [float(c) for c in value]
    except (TypeError, ValueError):
        raise InputError(f"{name} must be 3 or 4 numbers in [0, 1], got {value!r}") from None
    if len(v) not in (3, 4) or not all(0.0 <= c <= 1.0 for c in v):
        raise InputError(f"{name} must be 3 or 4 numbers in [0, 1], got {value!r}")
    return (v[0], v[1], v[2], v[3] if len(v) == 4 else 1.0)


def with_alpha(rgba: RGBA, alpha: float) -> RGBA:
    return (*rgba[:3], alpha)


def lighter(rgba: RGBA, amount: float) -> RGBA:
    """The colour mixed with white (amount 0: unchanged, 1: white)."""
    return (*(c + (1.0 - c) * amount for c in rgba[:3]), 1.0)
