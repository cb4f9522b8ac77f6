"""The Monte Carlo comparison against known answers: bootstrap intervals cover a known mean as
often as they claim, the Wilcoxon decision against an exact enumeration and a known shift,
seeds that change the random parts and only them, a Latin hypercube, bit-identical reruns."""

import itertools
import json
import math
import re
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from auvsim.experiments import montecarlo as mc
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.currents import SEED_RANGE
from auvsim.vehicles.vehicle import load_vehicle
from tests.batch_tasks import short_scenario


def test_the_bootstrap_interval_covers_a_known_mean_about_95_percent_of_the_time():
    rng = np.random.default_rng(12)
    trials, covered, widths = 100, 0, []
    for _ in range(trials):
        sample = rng.exponential(2.0, 40)  # skewed: mean 2, sd 2
        mean, low, high = mc.mean_interval(sample)
        assert low <= mean <= high
        covered += low <= 2.0 <= high
        widths.append(high - low)
    # binomial(100, 0.95): 0.88 is more than 3 standard deviations below
    assert covered >= 88
    # and it is not just wide: about 2 * 1.96 * sd / sqrt(n) = 1.24
    assert 0.9 < np.mean(widths) < 1.6


def test_a_sample_without_spread_has_the_point_as_interval():
    assert mc.mean_interval(np.array([1.5, 1.5, 1.5])) == (1.5, 1.5, 1.5)
    assert mc.mean_interval(np.array([2.0])) == (2.0, 2.0, 2.0)


def _exact_lower_p(a: np.ndarray, b: np.ndarray) -> float:
    """The signed-rank test by hand: the share of the 2^n sign patterns whose positive rank
    sum is at most the observed one (no ties, no zeros)."""
    d = a - b
    ranks = np.argsort(np.argsort(np.abs(d))) + 1
    observed = ranks[d > 0].sum()
    sums = [sum(r for r, s in zip(ranks, signs, strict=True) if s)
            for signs in itertools.product((0, 1), repeat=len(d))]  # fmt: skip
    return sum(s <= observed for s in sums) / len(sums)


def test_the_paired_test_matches_an_exact_enumeration():
    rng = np.random.default_rng(3)
    for _ in range(5):
        a = rng.normal(0.0, 1.0, 9)
        b = a + rng.normal(0.4, 1.0, 9)
        assert mc.lower_p_value(a, b) == pytest.approx(_exact_lower_p(a, b), abs=1e-12)


def test_a_known_shift_is_decided_and_no_shift_is_not():
    rng = np.random.default_rng(5)
    a = rng.normal(1.0, 0.2, 10)
    shifted = a + 0.5 + rng.normal(0.0, 0.05, 10)  # every pair: b above a
    assert mc.lower_p_value(a, shifted) == pytest.approx(1 / 2**10)  # the exact minimum
    assert mc.lower_p_value(shifted, a) == pytest.approx(1.0)
    same = a + rng.normal(0.0, 0.2, 10) * np.array([1, -1] * 5)
    assert mc.lower_p_value(a, same) > mc.ALPHA
    assert mc.lower_p_value(a, a) == 1.0
    # one deterministic run each: the ordering is exact
    assert mc.lower_p_value(np.array([1.0]), np.array([2.0])) == 0.0


def test_three_seeds_can_never_decide_at_five_percent():
    # why --quick's N = 3 reports p-values but decides nothing: the exact minimum is 1/8
    assert mc.lower_p_value(np.array([1.0, 2, 3]), np.array([2.0, 3, 4])) == pytest.approx(0.125)


def test_the_paper_orderings_follow_the_papers_direction():
    tables = {"table9": {"scenario": "s", "columns": ["rmse_deg", "rms_deg"], "desired_rms": 5.0,
                         "pid": [0.2, 5.5], "mfac": [0.1, 5.1]}}  # fmt: skip
    n = 8
    base = np.linspace(1.0, 2.0, n)
    runs = [("nominal", k) for k in range(n)]
    by_key = {
        ("s", "pid"): mc.Sample({"rmse_deg": base + 1.0, "rms_closeness_deg": base}, runs, []),
        ("s", "mfac"): mc.Sample({"rmse_deg": base, "rms_closeness_deg": base + 1.0}, runs, []),
    }
    got = {o["metric"]: o for o in mc.paper_orderings(by_key, tables)}
    # the paper: mfac has the lower RMSE; ours agrees on every seed
    assert got["rmse_deg"]["better"] == "mfac" and got["rmse_deg"]["holds"]
    assert got["rmse_deg"]["p_value"] == pytest.approx(1 / 2**n)
    # the paper: mfac's RMS is closer to the desired 5.0; ours is farther on every seed
    assert got["rms_closeness_deg"]["better"] == "mfac" and not got["rms_closeness_deg"]["holds"]


def test_seed_zero_is_the_scenario_and_other_seeds_change_each_random_part():
    s = load_scenario("lake_40")
    assert mc.random_parts(s) == ("waves", "heading noise")
    assert mc.seeded(s, 0) == s
    s1, s2 = mc.seeded(s, 1), mc.seeded(s, 2)
    seeds = {(x.waves.seed, x.noise_seed) for x in (s, s1, s2)}
    assert len(seeds) == 3 and s1.waves.seed != s1.noise_seed
    assert all(SEED_RANGE[0] <= v <= SEED_RANGE[1] for pair in seeds for v in pair)
    # nothing but the seeds changes
    assert replace(s1, waves=s.waves, noise_seed=s.noise_seed) == s
    assert mc.random_parts(load_scenario("heading_change")) == ()


def test_seeds_change_the_irregular_sea_and_the_navigation_sensors_too():
    """Found by attack: a seed left the sea's phases and the sensors' noise as they were, so a
    Monte Carlo over them measured one sea and one noise sequence N times."""
    sea = load_scenario("path_tracking_sea")
    assert "irregular sea" in mc.random_parts(sea)
    assert mc.seeded(sea, 0) == sea
    phases = {tuple(p.seed for p in mc.seeded(sea, k).water.parts) for k in range(3)}
    assert len(phases) == 3
    sensed = load_scenario("path_tracking_sensors")
    assert "navigation sensors" in mc.random_parts(sensed)
    assert mc.seeded(sensed, 0) == sensed
    assert len({mc.seeded(sensed, k).sensors.seed for k in range(3)}) == 3


def test_the_latin_hypercube_puts_one_plant_in_each_stratum_of_each_factor():
    m = 7
    plants = mc.latin_plants(m)
    for values, (low, high) in zip(
        zip(*[(p.rudder, p.yaw_damping, p.sway_yaw) for p in plants], strict=True),
        mc.PLANT_BOX,
        strict=True,
    ):
        strata = sorted(math.floor((v - low) / (high - low) * m) for v in values)
        assert strata == list(range(m))
    assert mc.latin_plants(m) == plants  # seeded


def test_a_seed_gives_a_bit_identical_rerun_and_another_seed_another_run(tmp_path):
    path = short_scenario(tmp_path)
    vehicle = load_vehicle("sailfish")

    def metrics(k: int) -> str:
        s = mc.seeded(load_scenario(path), k)
        return json.dumps(run_scenario(s, "pid", vehicle).metrics, sort_keys=True)

    first = metrics(4)
    assert metrics(4) == first
    assert metrics(5) != first


def test_a_scenario_without_random_parts_runs_once_per_plant():
    cases = mc.cases(["heading_change", "lake_15"], ["pid", "mfac"], "sailfish", 3, 2)
    counts = {}
    for c in cases:
        counts[c.scenario] = counts.get(c.scenario, 0) + 1
    assert counts == {"heading_change": 2 * 2, "lake_15": 2 * 2 * 3}


@pytest.mark.parametrize(
    ("flag", "value", "message"),
    [("--seeds", "0", "--seeds must be in [1, 1000]"),
     ("--plant-uncertainty", "-1", "--plant-uncertainty must be in [0, 1000]"),
     ("--plant-uncertainty", "1001", "--plant-uncertainty must be in [0, 1000]"),
     ("--controllers", "lqr", "--controllers must be among"),
     ("--workers", "0", "--workers must be in [1, 64]")],
)  # fmt: skip
def test_bad_compare_options_stop_before_any_work(tmp_path, capsys, flag, value, message):
    from auvsim.cli import main

    out = tmp_path / "o"
    assert main(["compare", "lake_15", flag, value, "--out", str(out)]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_the_plant_uncertainty_help_states_the_box_the_plants_are_drawn_from(capsys):
    """Found by a newcomer: the help did not say what varies. Each range it states must be
    the one the Latin hypercube fills (its extreme samples come within 1 % of the ends)."""
    from auvsim.cli import main

    with pytest.raises(SystemExit) as caught:
        main(["compare", "--help"])
    assert caught.value.code == 0
    text = " ".join(capsys.readouterr().out.split())
    help_text = text[text.index("--plant-uncertainty PLANT_UNCERTAINTY"):]
    assert "0-1000" in help_text and "Latin hypercube" in help_text
    plants = mc.latin_plants(400)
    for name, field in (("(Y_uudr, N_uudr)", "rudder"), ("N_ur", "yaw_damping"),
                        ("N_uv", "sway_yaw")):  # fmt: skip
        values = [getattr(p, field) for p in plants]
        stated = re.search(re.escape(name) + r" x([0-9.]+)-([0-9.]+)", help_text)
        assert stated, (name, help_text)
        low, high = map(float, stated.groups())
        assert low <= min(values) < low * 1.01 and high / 1.01 < max(values) <= high


def test_compare_writes_a_result_set_whose_summary_is_its_samples(tmp_path, capsys):
    import csv

    from auvsim.cli import main
    from auvsim.outputs import read_manifest

    path = short_scenario(tmp_path)
    out = tmp_path / "cmp"
    args = ["compare", str(path), "--seeds", "3", "--controllers", "pid", "mfac",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    assert read_manifest(out) is not None
    samples = list(csv.DictReader((out / "samples.csv").open()))
    summary = list(csv.DictReader((out / "summary.csv").open()))
    assert len(samples) == 6 and len(list((out / "runs").glob("*.json"))) == 6
    for row in summary:
        values = [float(s[row["metric"]]) for s in samples if s["controller"] == row["controller"]]
        if all(math.isfinite(v) for v in values):
            assert float(row["mean"]) == pytest.approx(np.mean(values), rel=1e-12)
            assert float(row["ci_low"]) <= float(row["mean"]) <= float(row["ci_high"])
    assert (out / "figures" / "short_lake__rmse_deg.png").is_file()
    assert "| rmse_deg |" in (out / "report.md").read_text()
    # the same command again: refused without --force, identical numbers with it
    assert main(args) == 2
    assert main([*args, "--force"]) == 0
    assert list(csv.DictReader((out / "samples.csv").open())) == samples


def test_cases_run_each_scenarios_own_vehicle_unless_one_is_given(tmp_path):
    """A newcomer's find: compare ran a scenario written for REMUS 100 on the Sailfish. Now, as
    `auvsim run`: the scenario's vehicle, else the default; an explicit vehicle for all."""
    import auvsim

    shipped = Path(auvsim.__file__).parent / "data" / "scenarios" / "heading_change.toml"
    remus = tmp_path / "hc_remus.toml"
    remus.write_text(f'vehicle = "remus100"\n{shipped.read_text()}')
    own = mc.cases([str(remus), "heading_change"], ["pid"], None, 2, 0)
    folders = {c.scenario: c.vehicle for c in own}
    assert folders == {str(remus): str(load_vehicle("remus100").folder),
                       "heading_change": str(load_vehicle("sailfish").folder)}  # fmt: skip
    given = mc.cases([str(remus)], ["pid"], "sailfish", 2, 0)
    assert {c.vehicle for c in given} == {"sailfish"}


def test_the_report_says_when_no_ordering_can_be_decided():
    """The exact one-sided Wilcoxon p on N pairs is at least 1/2^N: with N = 4 (1/16) nothing
    can hold at 5 %, with N = 5 (1/32) it can; the report says so for the first only."""
    def text(n: int) -> str:
        return mc.report_markdown([], {}, n, 0, [], [])

    assert "smallest possible p is 1/2^4 = 0.0625" in text(4) and "--seeds 5 or more" in text(4)
    assert "smallest possible p" not in text(5)


def test_a_scenario_named_twice_runs_once(tmp_path):
    """As a controller named twice does: one scenario, one controller, two seeds: two runs."""
    import csv

    from auvsim.cli import main

    path = short_scenario(tmp_path)
    out = tmp_path / "cmp"
    args = ["compare", str(path), str(path), "--seeds", "2", "--controllers", "pid", "pid",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(args) == 0
    assert len(list(csv.DictReader((out / "samples.csv").open()))) == 2
    assert len(list((out / "runs").glob("*.json"))) == 2


def test_a_refused_compare_does_not_say_that_nothing_was_kept(tmp_path, monkeypatch, capsys):
    """Refused before any run (a bad AUVSIM_NO_WORKER_TIMEOUT_S, a second writer): the error
    only, not 'no run had finished', which would mislead while another writer holds runs."""
    from auvsim.cli import main
    from auvsim.outputs import single_writer

    path = short_scenario(tmp_path)
    out = tmp_path / "cmp"
    args = ["compare", str(path), "--seeds", "1", "--controllers", "pid", "--workers", "1",
            "--out", str(out)]  # fmt: skip
    monkeypatch.setenv("AUVSIM_NO_WORKER_TIMEOUT_S", "soon")
    assert main(args) == 2
    err = capsys.readouterr().err
    assert "AUVSIM_NO_WORKER_TIMEOUT_S must be" in err and "nothing was kept" not in err, err
    monkeypatch.delenv("AUVSIM_NO_WORKER_TIMEOUT_S")
    with single_writer(out):  # the first writer
        assert main(args) == 2
    err = capsys.readouterr().err
    assert "another auvsim process is writing" in err and "nothing was kept" not in err, err


def test_box_figures_skip_a_metric_no_controller_spreads_on(tmp_path):
    from auvsim.experiments.montecarlo import box_figures

    runs = [("nominal", k) for k in range(3)]
    by_key = {
        ("s.toml", "pid"): mc.Sample({"rmse_deg": [1.0, 1.2, 0.9], "sse_deg": [0.5, 0.5, 0.5],
                                      "settle_s": [math.nan, math.nan, 3.0]}, runs, []),
        ("s.toml", "mfac"): mc.Sample({"rmse_deg": [2.0, 2.0, 2.0], "sse_deg": [0.7, 0.7, 0.7],
                                       "settle_s": [math.nan, 4.0, math.nan]}, runs, []),
    }  # fmt: skip
    box_figures(tmp_path / "figures", by_key, ["pid", "mfac"])
    assert sorted(p.name for p in (tmp_path / "figures").iterdir()) == ["s__rmse_deg.png"]


def test_compare_refuses_a_scenario_whose_start_is_below_the_bottom_before_any_run(
    tmp_path, capsys
):
    from auvsim.cli import main

    lake = (Path(__file__).parents[1] / "auvsim/data/scenarios/lake_15.toml").read_text()
    bad = tmp_path / "deep.toml"
    bad.write_text(lake.replace('name = "lake_15"', 'name = "deep"\ndepth_m = 35.0')
                   + '\n[[water.depth_profile]]\nkind = "power_law"\nsurface_speed_mps = 0.2\n'
                   "direction_deg = 0.0\nwater_depth_m = 30.0\n")  # fmt: skip
    out = tmp_path / "cmp"
    rc = main(["compare", "lake_15", str(bad), "--seeds", "2", "--controllers", "pid",
               "--workers", "1", "--out", str(out)])  # fmt: skip
    err = capsys.readouterr().err
    assert rc == 2 and f"{bad}: depth_m 35 m puts the hull" in err and "runs failed" not in err, err
    assert not out.exists()
