"""End to end: `auvsim paper --quick` fills the report's tables from its runs."""

import json
import re

import pytest

from auvsim.cli import main
from auvsim.experiments.paper_plan import (
    BEYOND_SCENARIOS,
    CONTROLLERS,
    PAPER_SCENARIOS,
    PHYSICAL_SCENARIOS,
    PHYSICAL_VARIANTS,
    quick_version,
)
from auvsim.experiments.paper_report import paper_tables
from auvsim.experiments.robustness import plant_errors


@pytest.fixture(scope="module")
def quick_report(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper") / "paper"
    assert main(["paper", "--quick", "--no-video", "--out", str(out), "--workers", "2"]) == 0
    return out


def nominal_metrics(metrics: dict) -> dict:
    """(scenario, controller) -> metrics of the runs on the nominal vehicle."""
    return {
        (r["scenario"], r["controller"]): r["metrics"]
        for r in metrics["runs"]
        if r["plant"] == "nominal"
    }


def strict_json(path):
    """Parse rejecting NaN and Infinity, which are not JSON."""

    def refuse(constant):
        raise ValueError(f"{path}: {constant} is not JSON")

    return json.loads(path.read_text(), parse_constant=refuse)


def test_every_scenario_and_controller_ran(quick_report):
    metrics = strict_json(quick_report / "metrics.json")
    for run_json in (quick_report / "runs").glob("*.json"):
        assert "metrics" in strict_json(run_json)  # each run's own summary holds its metrics
    ran = {(r["scenario"], r["controller"]) for r in metrics["runs"] if r["plant"] == "nominal"}
    scenarios = PAPER_SCENARIOS + BEYOND_SCENARIOS + PHYSICAL_SCENARIOS
    assert ran == {(s, c) for s in scenarios for c in CONTROLLERS}
    robust = [r for r in metrics["runs"] if r["plant"] != "nominal"]
    assert len(robust) == len(plant_errors()) * len(CONTROLLERS)
    assert len(list((quick_report / "runs").glob("robustness__*.csv"))) == len(robust)
    for s, c in ran:
        assert (quick_report / "runs" / f"{s}__{c}.csv").is_file()
    assert len(list((quick_report / "figures").glob("*.png"))) >= 10


def test_report_tables_hold_the_runs_numbers(quick_report):
    report = (quick_report / "report.md").read_text()
    metrics = json.loads((quick_report / "metrics.json").read_text())
    by_key = nominal_metrics(metrics)
    tables = paper_tables()
    labels = tables["controllers"]["labels"]
    for key, spec in tables.items():
        if not key.startswith("table"):
            continue
        assert spec["title"] in report
        section = report.split(spec["title"])[1].split("###")[0]
        for controller in CONTROLLERS:
            row = re.search(rf"^\| {re.escape(labels[controller])} \|(.*)$", section, re.M)
            assert row, (key, controller)
            cells = [c.strip() for c in row.group(1).split("|")]
            ours = cells[0::2][: len(spec["columns"])]
            for col, cell in zip(spec["columns"], ours, strict=True):
                value = by_key[(spec["scenario"], controller)][col]
                if value is None:  # undefined (NaN in the run), null in strict JSON
                    assert cell == "n/a"
                else:
                    assert float(cell) == pytest.approx(value, rel=1e-3, abs=1e-3)
    assert "ordering" in report and "Agreement and disagreement" in report


def test_physical_section_sets_both_versions_side_by_side(quick_report):
    report = (quick_report / "report.md").read_text()
    by_key = nominal_metrics(json.loads((quick_report / "metrics.json").read_text()))
    section = report.split("## The paper's tables with physical disturbances")[1]
    section = section.split("\n## ")[0]
    tables = paper_tables()
    labels = tables["controllers"]["labels"]
    shown = 0
    for spec in (t for k, t in tables.items() if k.startswith("table")):
        variants = PHYSICAL_VARIANTS.get(spec["scenario"])
        if variants is None:
            continue
        shown += 1
        versions = (spec["scenario"], *variants)
        block = section.split(f"### {spec['title']}: paper-faithful and physical")[1]
        block = block.split("###")[0]
        header = " | ".join(f"{col} {v}" for col in spec["columns"] for v in versions)
        assert f"| method | {header} |" in block
        for controller in CONTROLLERS:
            row = re.search(rf"^\| {re.escape(labels[controller])} \|(.*)$", block, re.M)
            cells = iter(c.strip() for c in row.group(1).split("|"))
            for col in spec["columns"]:
                for v in versions:
                    value, cell = by_key[(v, controller)][col], next(cells)
                    if value is None:
                        assert cell == "n/a"
                    else:
                        assert float(cell) == pytest.approx(value, rel=1e-3, abs=1e-3)
        for col in spec["columns"]:
            assert f"- {col}: the paper's ordering: {spec['scenario']} " in block
            for v in variants:
                assert f"Changed in {v} against {spec['scenario']}: " in block
    assert shown == len(PHYSICAL_VARIANTS)


def test_swaps_name_the_pairs_that_change_places():
    from auvsim.experiments.paper_report import _swaps

    base = {"pid": 3.0, "mfac": 2.0, "adrc": 1.0}
    assert _swaps(base, {"pid": 30.0, "mfac": 20.0, "adrc": 10.0}, {}) == []
    assert _swaps(base, {"pid": 1.0, "mfac": 2.0, "adrc": 3.0}, {"pid": "PID"}) == [
        "PID/mfac",
        "PID/adrc",
        "mfac/adrc",
    ]
    assert _swaps(base, {"pid": 2.0, "mfac": 2.0, "adrc": 1.0}, {}) == ["pid/mfac"]  # a tie


def test_the_ranking_writes_ties_as_ties():
    """A newcomer's find: four controllers with 0 overshoot were ranked 'a < b < c < d'."""
    from auvsim.experiments.paper_report import _ranking

    values = {"pid": 0.5, "mfac": 0.0, "adrc": 0.0, "adrc-mfac": 0.2, "x": 0.2 + 1e-15}
    assert _ranking(values, {"pid": "PID"}) == "mfac = adrc < adrc-mfac = x < PID"
    assert _ranking({"a": 1.0, "b": 2.0}, {}) == "a < b"
    assert _ranking({"a": 1.0, "b": float("nan")}, {}) == "n/a"


def test_beyond_section_holds_the_runs_numbers(quick_report):
    report = (quick_report / "report.md").read_text()
    metrics = json.loads((quick_report / "metrics.json").read_text())
    by_key = nominal_metrics(metrics)
    section = report.split("## Beyond the paper")[1].split("## ")[0]
    assert "1.74 m off the leg" in section  # 8 tan(asin(0.15 sin 45 deg / 0.5)), from the files
    labels = paper_tables()["controllers"]["labels"]
    for controller in CONTROLLERS:
        row = re.search(rf"^\| {re.escape(labels[controller])} \|(.*)$", section, re.M)
        cells = [c.strip() for c in row.group(1).split("|")][:4]
        expected = [
            by_key[("path_tracking_current", controller)]["cross_track_rms_m"],
            None,  # quick runs end before the steady window: no steady offset
            by_key[("path_tracking_current_ilos", controller)]["cross_track_rms_m"],
            None,
        ]
        for cell, value in zip(cells, expected, strict=True):
            if value is None:
                assert cell == "n/a"
            else:
                assert float(cell) == pytest.approx(value, rel=1e-3, abs=1e-3)


def test_ordering_check_compares_at_the_papers_resolution():
    from auvsim.experiments.paper_report import ordering_holds, printed_decimals

    paper = {"pid": 0.46, "mfac": 0.44, "adrc-mfac": 0.0}
    assert printed_decimals(list(paper.values())) == 2
    assert ordering_holds(paper, {"pid": 0.5, "mfac": 0.3, "adrc-mfac": 0.1}, 2) == (True, 3, 3)
    # 0.004 and 0.001 both print as 0.00: a tie where the paper ranks strictly disagrees
    assert ordering_holds(paper, {"pid": 0.004, "mfac": 0.001, "adrc-mfac": 0.0}, 2) == (
        False,
        0,
        3,
    )
    assert ordering_holds({"a": 1.0, "b": 1.0}, {"a": 0.0, "b": 5.0}) == (True, 0, 0)


def test_robustness_section_holds_the_worst_cases(quick_report):
    report = (quick_report / "report.md").read_text()
    metrics = json.loads((quick_report / "metrics.json").read_text())
    section = report.split("## Beyond the paper: robustness")[1].split("## ")[0]
    labels = paper_tables()["controllers"]["labels"]
    for controller in CONTROLLERS:
        runs = [
            r["metrics"]
            for r in metrics["runs"]
            if r["controller"] == controller and r["plant"] != "nominal"
        ]
        row = re.search(rf"^\| {re.escape(labels[controller])} \|(.*)$", section, re.M)
        cells = [c.strip() for c in row.group(1).split("|")]
        worst_overshoot = max(m["overshoot_deg"] for m in runs)
        assert float(cells[2]) == pytest.approx(worst_overshoot, rel=1e-3, abs=1e-3)
        assert float(cells[3]) == pytest.approx(max(m["sse_deg"] for m in runs), rel=1e-3, abs=1e-3)
        unsettled = sum(1 for m in runs if m["adjusting_time_s"] is None)
        assert int(cells[4]) == unsettled


def test_rms_is_ranked_by_closeness_to_the_desired_rms():
    """Table 5 ranks RMS by closeness to 6.2204 deg. A run whose PID is below the desired RMS
    by 0.0150 and the others above it by 0.0099, 0.0090 and 0.0079 keeps the paper's ordering
    (the paper: 0.0138 > 0.0099 > 0.0090 > 0.0079), though its raw RMS puts PID lowest."""
    from types import SimpleNamespace

    from auvsim.experiments.paper_report import table_markdown

    spec = paper_tables()["table5"]
    ours = {"pid": 6.2054, "mfac": 6.2303, "adrc-mfac": 6.2294, "fuzzy-adrc-mfac": 6.2283}
    results = {
        (spec["scenario"], c): SimpleNamespace(
            metrics={"rms_deg": v, "desired_rms_deg": 6.2204, "rmse_deg": 0.1, "mae_deg": 0.1}
        )
        for c, v in ours.items()
    }
    _, verdicts = table_markdown("table5", spec, {}, results)
    assert verdicts["rms_deg"] is True
    del spec["desired_rms"]
    _, verdicts = table_markdown("table5", spec, {}, results)
    assert verdicts["rms_deg"] is False


def test_tuning_section_shows_the_screen_and_the_clean_step_per_profile():
    from auvsim.experiments.paper_report import tuning_section

    meta = {
        "lake": {
            "cost": {"pid": 0.5},
            "radius": {"pid": 0.9999987},
            "clean_step_at_limit": {"pid": 0.25},
            "clean_step_rudder_std_deg": {"pid": 0.125},
        },
        "simulation": {"cost": {"pid": 0.1}},
    }
    text = tuning_section(meta)
    assert "| PID | 0.999999 | 0.25 | 0.125 |" in text  # stable, not printed as 1
    assert "Profile simulation" not in text  # no screen recorded for it


def test_table_15s_rms_column_is_named_and_computed_as_the_gap_to_the_desired_rms(quick_report):
    """Found by a newcomer: `rms_error_deg` read like an RMS of the error; it is |RMS(heading)
    - RMS(desired)|, recomputed here from each path run's recorded trajectory."""
    import numpy as np

    from auvsim.experiments.scenarios import load_scenario
    from auvsim.sim.trajectory import load_npz

    metrics = nominal_metrics(strict_json(quick_report / "metrics.json"))
    window = quick_version(load_scenario("path_tracking")).analysis.window_s
    runs = [(c, m) for (s, c), m in metrics.items() if s == "path_tracking"]
    assert runs
    for controller, m in runs:
        assert "rms_error_deg" not in m
        traj = load_npz(quick_report / "runs" / f"path_tracking__{controller}.npz")
        t, actual = traj["t_s"], traj["heading_unwrapped_deg"]
        desired = actual + (traj["desired_heading_deg"] - actual + 180.0) % 360.0 - 180.0
        inside = (t >= window[0] - 1e-9) & (t <= window[1] + 1e-9)
        gap = abs(np.sqrt(np.mean(actual[inside] ** 2)) - np.sqrt(np.mean(desired[inside] ** 2)))
        assert m["rms_gap_to_desired_deg"] == pytest.approx(gap, rel=1e-9, abs=1e-12)
    report = (quick_report / "report.md").read_text()
    assert "rms_gap_to_desired_deg" in report and "rms_error_deg" not in report


@pytest.mark.parametrize("radius", [0.9999999, 0.99999951, 1.0000002, 1.0, 0.999999, 0.95, 1.113])
def test_a_radius_is_printed_on_the_side_of_1_it_is_on(radius):
    """Found by a newcomer: the tuning table printed 0.9999999 (stable) as 1.000000. The text
    read back must be below 1 exactly when the radius is, and within 5e-7 of it."""
    from auvsim.experiments.paper_report import radius_text

    text = radius_text(radius)
    m = re.fullmatch(r"1 ([-+]) ([0-9.e+-]+)", text)
    shown = (1.0 - float(m[2]) if m[1] == "-" else 1.0 + float(m[2])) if m else float(text)
    assert (shown < 1.0) == (radius < 1.0) and (shown > 1.0) == (radius > 1.0), text
    assert shown == pytest.approx(radius, abs=5e-7, rel=0.06 * abs(1.0 - radius) + 1e-12), text


def test_monte_carlo_section_states_n_and_holds_the_seeds_numbers(quick_report):
    import numpy as np

    report = (quick_report / "report.md").read_text()
    metrics = strict_json(quick_report / "metrics.json")
    mc = metrics["montecarlo"]
    assert mc["seeds"] == 3 and "## Monte Carlo: every table over seeds" in report
    assert "N = 3 seeds" in report
    nominal = nominal_metrics(metrics)
    seeded = [strict_json(p) for p in (quick_report / "runs").glob("*.json")]
    seeded = [s for s in seeded if "seed" in s]
    summary = {(r["scenario"], r["controller"], r["metric"]): r for r in mc["summary"]}
    for (scenario, controller, metric), row in summary.items():
        values = [nominal[(scenario, controller)].get(metric)]
        values += [s["metrics"][metric] for s in seeded
                   if s["scenario"] == scenario and s["controller"] == controller]  # fmt: skip
        if metric == "rms_closeness_deg" or any(v is None for v in values):
            continue
        # the lake and path tables over 3 seeds, the deterministic ones over their one run
        assert row["n"] == len(values) == (3 if scenario.startswith(("lake", "path")) else 1)
        assert row["mean"] == pytest.approx(np.mean(values), rel=1e-12)
    # every ordering with its p-value where there are seeds
    lake = [o for o in mc["orderings"] if o["scenario"] == "lake_40"]
    assert lake and all(o["p_value"] >= 0.125 and not o["holds"] for o in lake)
    assert f"{lake[0]['better']} < {lake[0]['worse']}" in report


def test_the_figures_drawn_on_the_workers_are_those_drawn_here(quick_report, tmp_path):
    """Each figure group is a task on the workers: drawn here from the same runs' files, the
    PNGs are byte for byte the report's (Agg draws deterministically)."""
    from auvsim.experiments.paper_figures import draw_group
    from auvsim.sim.trajectory import load_npz

    runs = quick_report / "runs"
    heading = {c: load_npz(runs / f"heading_change_current__{c}.npz") for c in CONTROLLERS}
    parameters = {
        (r["scenario"], r["controller"]): r["parameters"]
        for r in json.loads((quick_report / "metrics.json").read_text())["runs"]
        if r["plant"] == "nominal"
    }
    draw_group("heading_change_current", heading, {}, "sailfish", tmp_path)
    eso = {"adrc-mfac": parameters[("heading_change_current", "adrc-mfac")]}
    draw_group("eso", {"adrc-mfac": heading["adrc-mfac"]}, eso, "sailfish", tmp_path)
    drawn = sorted(p.name for p in tmp_path.glob("*.png"))
    assert drawn == ["fig07_eso.png", "fig14_15_heading_change_current.png",
                     "fig14_15_heading_change_current_0-40s.png"]  # fmt: skip
    for name in drawn:
        assert (tmp_path / name).read_bytes() == (quick_report / "figures" / name).read_bytes()
    assert not list(runs.glob("figures")) and not list(runs.glob("*.auvsim-done.json"))


@pytest.mark.parametrize(
    ("ratio", "shown"),
    [(1.0 - 1e-9, "0.0 %"), (1.0 + 1e-9, "0.0 %"), (1.0, "0.0 %"), (0.9996, "0.0 %"),
     (0.9994, "-0.1 %"), (1.015, "+1.5 %"), (0.97, "-3.0 %")],
)  # fmt: skip
def test_the_current_effect_lines_print_a_change_that_rounds_to_zero_unsigned(ratio, shown):
    """The report's current-effect lines: an RMSE a hair below the still-water one printed
    "-0.0 %" (a newcomer's find); the change is tracking_current's RMSE over tracking's - 1."""
    from types import SimpleNamespace

    from auvsim.experiments.paper_report import current_effect_lines

    def run(rmse):
        return SimpleNamespace(metrics={"rmse_deg": rmse})

    by_key = {("tracking", "pid"): run(2.0), ("tracking_current", "pid"): run(2.0 * ratio)}
    paper = {"table4": {c: [0.0, 1.0] for c in CONTROLLERS},
             "table5": {c: [0.0, 1.5] for c in CONTROLLERS}}  # fmt: skip
    lines = current_effect_lines(by_key, paper, quick=False)
    assert f"- pid: tracking_current {shown}" in lines
