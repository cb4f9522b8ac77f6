"""What `auvsim paper` runs: the paper's scenarios, the ones beyond it, the controllers, and
the quick (CI) version of a scenario."""

from dataclasses import replace

from auvsim.experiments.scenarios import Scenario

PAPER_SCENARIOS = (
    "heading_change",
    "heading_change_current",
    "tracking",
    "tracking_current",
    "tracking_current_change",
    "lake_40",
    "lake_15",
    "path_tracking",
)

# Beyond the paper: its right-angle path in a cross current, plain LOS against integral LOS.
BEYOND_SCENARIOS = ("path_tracking_current", "path_tracking_current_ilos")

# The paper's experiments with physical disturbances (issue #13): a table's scenario -> its
# variants, the same run in moving water (a shear, an eddy; an irregular sea in place of the
# lake's synthetic yaw moment). The report sets each beside the paper-faithful version.
PHYSICAL_VARIANTS = {
    "heading_change_current": ("heading_change_current_shear", "heading_change_current_eddy"),
    "tracking_current": ("tracking_current_shear", "tracking_current_eddy"),
    "tracking_current_change": ("tracking_current_change_shear", "tracking_current_change_eddy"),
    "lake_40": ("lake_40_sea",),
    "lake_15": ("lake_15_sea",),
    "path_tracking": ("path_tracking_sea",),
}
PHYSICAL_SCENARIOS = tuple(v for variants in PHYSICAL_VARIANTS.values() for v in variants)

CONTROLLERS = ("pid", "mfac", "adrc", "adrc-mfac", "fuzzy-adrc-mfac")
# their names in tables and legends (here, not in plots: the report is written where
# matplotlib is not imported)
LABELS = {
    "pid": "PID",
    "mfac": "MFAC",
    "adrc": "ADRC",
    "adrc-mfac": "ADRC+MFAC",
    "fuzzy-adrc-mfac": "Fuzzy+ADRC+MFAC",
}

QUICK_MAX_DURATION_S = 60.0


def quick_version(s: Scenario) -> Scenario:
    """The scenario cut to at most QUICK_MAX_DURATION_S (for CI): same code paths, less time."""
    if s.duration_s <= QUICK_MAX_DURATION_S:
        return s
    d = QUICK_MAX_DURATION_S
    a = s.analysis
    steady = a.steady_window_s
    analysis = replace(
        a,
        window_s=(a.window_s[0], min(a.window_s[1], d)),
        steady_window_s=(
            None if steady is None or steady[0] >= d else (steady[0], min(steady[1], d))
        ),
    )
    return replace(s, duration_s=d, analysis=analysis)
