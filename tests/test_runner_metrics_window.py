"""The run metrics cover the analysis window only (a newcomer's find: max_abs_rudder_cmd_deg
was taken over the whole run while the other rudder metrics used the window)."""

import math
from dataclasses import replace

import numpy as np
import pytest

from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario


def test_rudder_metrics_see_only_the_window():
    """heading_change is analysed over 0-40 s; a command of 0.1 rad for the first 45 s and
    0.4 rad after: the window's largest command is 0.1 rad, the run's 0.4."""
    scenario = replace(load_scenario("heading_change"), duration_s=60.0)
    assert scenario.analysis.window_s == (0.0, 40.0)
    calls = []

    def command(desired, heading, yaw_rate, applied_rudder):  # one call a 0.1 s sample
        calls.append(None)
        return 0.1 if len(calls) <= 450 else 0.4

    result = run_scenario(scenario, command)
    recorded = np.abs(result.trajectory["rudder_cmd_deg"])
    assert recorded.max() == pytest.approx(math.degrees(0.4), rel=1e-12)  # the run's
    assert result.metrics["max_abs_rudder_cmd_deg"] == pytest.approx(math.degrees(0.1), rel=1e-12)
