"""Strict JSON for every summary auvsim writes: a metric that is not defined (NaN, e.g. an
adjusting time that never comes) is written as null, since NaN is not JSON."""

import json
import math
from typing import Any


def json_safe(value: Any) -> Any:
    """value with every non-finite float replaced by None, -0.0 by 0.0 (numpy scalars become
    floats)."""
    if isinstance(value, dict):
        return {k: json_safe(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [json_safe(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, str):  # numpy scalar
        value = value.item()
    if isinstance(value, float):
        # + 0.0 writes a negative zero (e.g. an overshoot of -0.0) as 0.0
        return value + 0.0 if math.isfinite(value) else None
    return value


def dumps(value: Any, **kwargs: Any) -> str:
    return json.dumps(json_safe(value), allow_nan=False, **kwargs)
