"""A run that stops (its hull broke the surface or reached the bottom) is a result of its batch,
not the batch's failure. The known answers: which seeds stop, when and why, is what each run
says when run alone (run_scenario, no batch); the aggregates are numpy's over the finished
runs' own summaries; the all-stopped cell and the pairing over common seeds are built here by
hand. A divergence (a non-finite state) still fails the batch, and a re-run of the failed
batch runs the divergence again but not the stop."""

import csv
import json
import math

import numpy as np
import pytest

from auvsim.errors import SimulationDiverged
from auvsim.experiments import montecarlo as mc
from auvsim.experiments.paper_report import paper_tables
from auvsim.experiments.runner import RunResult, run_or_stop, run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.jsonio import json_safe
from auvsim.vehicles.vehicle import load_vehicle
from auvsim.workers import DONE_SUFFIX, BatchError
from tests.batch_tasks import broach_scenario
from tests.helpers import vehicle_variant

CONTROLLERS = ("pid", "mfac")
SEEDS = 4


def alone(path, controller: str, seed: int) -> dict:
    """One run outside any batch: {"stopped": (time_s, reason)} or {"metrics": ...}."""
    try:
        result = run_scenario(mc.seeded(load_scenario(str(path)), seed), controller)
    except SimulationDiverged as e:
        assert e.stopped, str(e)  # the scenario stops runs, it never diverges one
        return {"stopped": (round(e.time_s, 9), e.reason)}  # as recorded: to the ns
    return {"metrics": json_safe(mc.with_closeness(result.metrics))}


def test_a_compare_records_the_seeds_that_stop_and_aggregates_the_finished(tmp_path):
    from auvsim.cli import main

    path = broach_scenario(tmp_path)
    known = {(c, k): alone(path, c, k) for c in CONTROLLERS for k in range(SEEDS)}
    stopped = {key for key, r in known.items() if "stopped" in r}
    # teeth: each controller both finishes and stops on some seeds
    for c in CONTROLLERS:
        assert 0 < sum((c, k) in stopped for k in range(SEEDS)) < SEEDS, known
    out = tmp_path / "cmp"
    assert main(["compare", str(path), "--seeds", str(SEEDS), "--controllers", *CONTROLLERS,
                 "--workers", "1", "--out", str(out)]) == 0  # fmt: skip
    doc = json.loads((out / "comparison.json").read_text())
    assert doc["stopped_runs"] == len(stopped)
    got = {(s["controller"], s["seed"]): (s["time_s"], s["reason"]) for s in doc["stops"]}
    assert got == {key: known[key]["stopped"] for key in stopped}
    # each run's own summary: a stop has no metric; a finished run the metrics it has alone
    own = [json.loads(p.read_text()) for p in (out / "runs").glob("*.json")]
    assert len(own) == len(known)
    for s in own:
        key = (s["controller"], s["seed"])
        if key in stopped:
            assert s["metrics"] == {} and s["stopped"]["time_s"] == known[key]["stopped"][0]
        else:
            assert "stopped" not in s and s["metrics"] == known[key]["metrics"]
    # the table: n over the finished, n_stopped, and numpy's mean over the finished runs
    rows = list(csv.DictReader((out / "summary.csv").open()))
    assert rows
    for row in rows:
        c = row["controller"]
        finished = [s["metrics"][row["metric"]] for s in own
                    if s["controller"] == c and "stopped" not in s]  # fmt: skip
        assert int(row["n"]) == len(finished) == SEEDS - int(row["n_stopped"])
        assert int(row["n_stopped"]) == sum((c, k) in stopped for k in range(SEEDS))
        if all(v is not None for v in finished):
            assert float(row["mean"]) == pytest.approx(np.mean(finished), rel=1e-12)
    samples = list(csv.DictReader((out / "samples.csv").open()))
    for s in samples:
        if (s["controller"], int(s["seed"])) in stopped:
            assert float(s["stopped_at_s"]) > 0 and "the hull left the water" in s["stop_reason"]
            assert s["overshoot_deg"] == ""  # no metric over a partial run
        else:
            assert s["stopped_at_s"] == "" and math.isfinite(float(s["overshoot_deg"]))
    counts = [f"{sum((c, k) in stopped for k in range(SEEDS))} of {SEEDS}" for c in CONTROLLERS]
    report = (out / "report.md").read_text()
    assert "| stopped runs | " + " | ".join(counts) + " |" in report
    assert report.count("the hull left the water") == len(stopped)


def by_hand() -> list[dict]:
    """Summaries of a cell with three finished runs and a stop (pid), and one whose four
    runs all stopped (mfac); as run_case writes them (a stop's has "stopped", no metrics)."""
    runs = []
    for k in range(4):
        stop = {"metrics": {}, "stopped": {"time_s": 1.0 + k, "reason": f"reason {k}"}}
        run = {"scenario": "heading_change", "seed": k, "plant": None}
        runs.append({**run, "controller": "pid",
                     **({"metrics": {"sse_deg": 0.5 * k}} if k != 2 else stop)})  # fmt: skip
        runs.append({**run, "controller": "mfac", **stop})
    return runs


def test_a_cell_whose_every_run_stopped_says_so_and_the_others_count_their_stops():
    by_key = mc.samples(by_hand())
    table = {r["controller"]: r for r in mc.summary_table(by_key)}
    assert table["pid"]["n"] == 3 and table["pid"]["n_stopped"] == 1
    assert table["pid"]["mean"] == pytest.approx(np.mean([0.0, 0.5, 1.5]), rel=1e-15)
    assert table["mfac"]["metric"] == "sse_deg"  # the scenario's metric, not a missing row
    assert table["mfac"]["n"] == 0 and table["mfac"]["n_stopped"] == 4
    assert math.isnan(table["mfac"]["mean"])
    stops = mc.stops_list(by_key)
    assert [(s["controller"], s["seed"]) for s in stops] == (
        [("mfac", k) for k in range(4)] + [("pid", 2)])
    report = mc.report_markdown(["heading_change"], {"heading_change": "sailfish"}, 4, 0,
                                mc.summary_table(by_key), [], stops)  # fmt: skip
    assert "| sse_deg | all 4 stopped |" in report
    assert "| stopped runs | 4 of 4 | 1 of 4 |" in report
    assert "- pid, seed 2, plant nominal: at 3.00 s, reason 2" in report
    section = mc.paper_section(by_key, paper_tables(), [], 4)
    # sse_deg, the fourth column: the mean of 0, 0.5, 1.5 (the 3 finished runs)
    assert "| PID | - | - | - | 0.6667 [" in section.split("### Table 2")[1]
    assert "| MFAC | " + "all 4 stopped | " * 4 + "4 of 4 |" in section
    assert "- PID, seed 2: at 3.00 s, reason 2" in section


def test_an_ordering_pairs_only_the_seeds_both_controllers_finished():
    a = mc.Sample({"m": np.array([1.0, 2.0, 3.0])}, [("n", 0), ("n", 1), ("n", 2)], [])
    b = mc.Sample({"m": np.array([20.0, 30.0, 40.0])}, [("n", 1), ("n", 2), ("n", 3)], [])
    x, y = mc.paired(a, b, "m")
    np.testing.assert_array_equal(x, [2.0, 3.0])  # seeds 1 and 2
    np.testing.assert_array_equal(y, [20.0, 30.0])
    assert mc.paired(a, mc.Sample({}, [], [{"seed": 0}]), "m") is None


def test_one_common_run_of_many_decides_no_ordering():
    """Stops that leave one seed both controllers finished, of a scenario with random parts:
    one draw of the waves cannot order them (an attacker's find: it was taken as exact, as
    one deterministic run is); one run of a deterministic scenario still orders exactly."""
    tables = {"table9": {"scenario": "s", "columns": ["rmse_deg"], "pid": [0.2], "mfac": [0.1]}}
    stops = [{"seed": k, "plant": None, "time_s": 1.0, "reason": "r"} for k in range(1, 10)]

    def by_key(stopped):
        return {("s", "pid"): mc.Sample({"rmse_deg": np.array([2.0])}, [("nominal", 0)],
                                        stopped),
                ("s", "mfac"): mc.Sample({"rmse_deg": np.array([1.0])}, [("nominal", 0)],
                                         [])}  # fmt: skip

    (one_of_ten,) = mc.paper_orderings(by_key(stops), tables)
    assert not one_of_ten["holds"] and not one_of_ten["reversed"]
    assert math.isnan(one_of_ten["p_value"]) and one_of_ten["n"] == 1
    assert "too few runs finished by both" in mc.ordering_line(one_of_ten)
    assert tuple(one_of_ten) == mc.ORDERING_COLUMNS  # an empty orderings.csv's header
    three = {**one_of_ten, "n": 3, "p_value": 0.125, "reverse_p_value": 1.0}
    assert "with 3 pairs no p below 0.125 is possible" in mc.ordering_line(three)
    (deterministic,) = mc.paper_orderings(by_key([]), tables)
    assert deterministic["holds"] and deterministic["p_value"] is None
    assert "one deterministic run, exact" in mc.ordering_line(deterministic)


def test_a_divergence_fails_the_batch_a_stop_does_not_and_a_rerun_reruns_only_the_failure(
    tmp_path,
):
    path = broach_scenario(tmp_path)
    seed = next(k for k in range(SEEDS) if "stopped" in alone(path, "pid", k))
    # N_r|r| = +1e5: yaw "damping" that pumps energy in (tests/test_divergence.py)
    remus = load_vehicle("remus100")
    coefficients = {**remus.coefficients.values, "N_r|r|": 1.0e5}
    absurd = vehicle_variant(tmp_path, coefficients=coefficients)
    with pytest.raises(SimulationDiverged, match="non-finite") as caught:  # alone it diverges
        run_scenario(load_scenario(str(path)), "pid", absurd)
    assert not caught.value.stopped
    cases = [mc.Case(str(path), "pid", "sailfish", seed, None),
             mc.Case(str(path), "pid", str(absurd.folder), 0, None)]  # fmt: skip
    runs = tmp_path / "runs"
    runs.mkdir()
    for attempt in range(2):  # the second: the same batch again, as --resume runs it
        with pytest.raises(BatchError) as failed:
            mc.run_cases(cases, runs, 1, None)
        assert [spec["vehicle"] for spec, _ in failed.value.failures] == [str(absurd.folder)]
        assert "1 of 2 runs failed" in str(failed.value) and "non-finite" in str(failed.value)
        (mark,) = runs.glob(f"*{DONE_SUFFIX}")  # the stop's, the divergence has none
        summary = json.loads(json.loads(mark.read_text())["summary"])
        assert summary["seed"] == seed and summary["stopped"]["reason"].startswith(
            "the hull left the water")  # fmt: skip
        if attempt == 0:
            written = {p.name: p.stat().st_mtime_ns for p in runs.iterdir()}
    # the stop was adopted, not run again: its files are the first attempt's
    assert {p.name: p.stat().st_mtime_ns for p in runs.iterdir()} == written


def test_run_or_stop_gives_the_stop_alone_gives_and_raises_a_divergence(tmp_path):
    path = broach_scenario(tmp_path)
    seed = next(k for k in range(SEEDS) if "stopped" in alone(path, "pid", k))
    result = run_or_stop(mc.seeded(load_scenario(str(path)), seed), "pid")
    time_s, reason = alone(path, "pid", seed)["stopped"]
    assert result.stopped == {"time_s": time_s, "reason": reason}
    assert result.metrics == {} and result.trajectory is None
    remus = load_vehicle("remus100")
    absurd = vehicle_variant(tmp_path, coefficients={**remus.coefficients.values, "N_r|r|": 1e5})
    with pytest.raises(SimulationDiverged, match="non-finite"):
        run_or_stop(load_scenario(str(path)), "pid", absurd)


def test_a_robustness_run_that_stops_is_a_result_of_the_study(tmp_path, monkeypatch):
    """`auvsim paper`'s robustness corners: a run that stops writes its stop (no trajectory)
    and the section counts it per controller, its worst cases over the finished plants (by
    hand: three plants, one stopped)."""
    from auvsim.experiments import paper, paper_report, robustness

    path = broach_scenario(tmp_path)
    seed = next(k for k in range(SEEDS) if "stopped" in alone(path, "pid", k))
    monkeypatch.setattr(robustness, "robustness_scenario",
                        lambda: mc.seeded(load_scenario(str(path)), seed))  # fmt: skip
    error = robustness.PlantError(1.0, 1.0, 1.0)
    folder = tmp_path / "runs"
    folder.mkdir()
    result = paper._job(("heading_change", "pid", "sailfish", False, error), folder)
    assert result.stopped["time_s"] == alone(path, "pid", seed)["stopped"][0]
    written = json.loads((folder / f"{paper.run_stem(result)}.stopped.json").read_text())
    assert written == result.stopped and len(list(folder.iterdir())) == 1

    def run(plant: str, adjusting: float, overshoot: float, stopped=None):
        metrics = {} if stopped else {"adjusting_time_s": adjusting, "overshoot_deg": overshoot,
                                      "sse_deg": overshoot / 10}  # fmt: skip
        return RunResult("heading_change", "pid", "sailfish", {}, None, metrics, plant, stopped)

    robust = [run("a", 12.0, 1.0), run("b", 30.0, 0.5),
              run("c", 0.0, 0.0, {"time_s": 7.5, "reason": "the hull left the water"})]  # fmt: skip
    nominal = {("heading_change", "pid"): run("nominal", 10.0, 0.2)}
    labels = paper_tables()["controllers"]["labels"]
    section = paper_report.robustness_section(nominal, robust, labels)
    # over a and b: the worst adjusting b's 30 s, the worst overshoot a's 1 deg, SSE 0.1 deg
    f = paper_report._fmt
    assert f"| PID | {f(10.0)} | {f(30.0)} | {f(1.0)} | {f(0.1)} | 0 | 1 of 3 | b |" in section
    assert "- PID, c: at 7.50 s, the hull left the water" in section
    everything = paper_report.robustness_section(nominal, robust[2:], labels)
    assert f"| PID | {f(10.0)} | " + "all 1 stopped | " * 4 + "1 of 1 | - |" in everything


def test_a_resumed_compare_adopts_its_stopped_runs_and_reruns_only_its_failures(
    tmp_path, capsys
):
    """The sea scenario on the Sailfish (some seeds stop) beside the same scenario on a
    diverging vehicle: the batch fails on the divergences only, keeps the rest for --resume,
    and the resume adopts every stopped and finished run (their files untouched) and runs the
    divergences again."""
    from auvsim.cli import main

    path = broach_scenario(tmp_path)
    remus = load_vehicle("remus100")
    absurd = vehicle_variant(tmp_path, coefficients={**remus.coefficients.values, "N_r|r|": 1e5})
    diverging = tmp_path / "broach_absurd.toml"
    diverging.write_text(f'vehicle = "{absurd.folder}"\n' + path.read_text())
    stops = sum("stopped" in alone(path, "pid", k) for k in range(SEEDS))
    assert 0 < stops < SEEDS
    out = tmp_path / "cmp"
    args = ["compare", str(path), str(diverging), "--seeds", str(SEEDS), "--controllers", "pid",
            "--workers", "1", "--out", str(out)]  # fmt: skip
    assert main(args) == 2
    err = capsys.readouterr().err
    assert f"{SEEDS} of {2 * SEEDS} runs failed" in err and "--resume" in err, err
    # each a divergence (non-finite, or an absurd speed where the stops' look after every
    # physics step ended the period as the flung hull crossed the surface), none a stop
    assert err.count("simulation diverged at t = ") == SEEDS, err
    assert "the hull left the water" not in err and "simulation stopped" not in err
    (staging,) = tmp_path.glob(".cmp.auvsim-staging-*")
    kept = {p.name: p.stat().st_mtime_ns for p in (staging / "runs").glob("*.json")
            if not p.name.endswith(DONE_SUFFIX)}  # fmt: skip
    summaries = [json.loads((staging / "runs" / name).read_text()) for name in kept]
    assert len(kept) == SEEDS and sum("stopped" in s for s in summaries) == stops
    assert main([*args, "--resume"]) == 2
    err = capsys.readouterr().err
    assert f"{SEEDS} of {2 * SEEDS} runs failed" in err and "not adopted" not in err, err
    (again,) = tmp_path.glob(".cmp.auvsim-staging-*")
    assert {p.name: p.stat().st_mtime_ns for p in (again / "runs").glob("*.json")
            if not p.name.endswith(DONE_SUFFIX)} == kept  # fmt: skip


def test_where_stops_differ_the_report_compares_the_runs_every_controller_finished():
    """A controller that stops on the hard seed must not look better for it (a newcomer's
    find): the means over the runs every controller finished are reported beside the
    cells', equal to numpy's over those runs; a run every controller stopped is named as
    shared."""
    hard, easy = 9.0, [1.0, 2.0, 3.0]
    runs = [("nominal", k) for k in range(4)]
    stop = {"seed": 0, "plant": None, "time_s": 2.0, "reason": "r"}
    by_key = {
        ("s", "pid"): mc.Sample({"m": np.array([hard, *easy]) + 0.5}, runs, []),
        ("s", "mfac"): mc.Sample({"m": np.array(easy) + 1.0}, runs[1:], [stop]),
    }
    table = {r["controller"]: r for r in mc.summary_table(by_key)}
    assert table["mfac"]["mean"] < table["pid"]["mean"]  # over different seeds: misleading
    assert table["pid"]["n_common"] == table["mfac"]["n_common"] == 3
    assert table["pid"]["mean_common"] == pytest.approx(np.mean(easy) + 0.5, rel=1e-15)
    assert table["mfac"]["mean_common"] == pytest.approx(np.mean(easy) + 1.0, rel=1e-15)
    stops = mc.stops_list(by_key)
    assert stops[0]["plant"] == "nominal"
    named = "heading_change"  # report_markdown reads the scenario's random parts
    rows = [{**r, "scenario": named} for r in mc.summary_table(by_key)]
    report = mc.report_markdown([named], {named: "sailfish"}, 4, 0, rows, [],
                                [{**s, "scenario": named} for s in stops])  # fmt: skip
    assert "Over the 3 run(s) every controller finished" in report
    assert f"| m | {np.mean(easy) + 1.0:.4g} | {np.mean(easy) + 0.5:.4g} |" in report
    assert "stopped for every controller" not in report
    both = {key: mc.Sample({}, [], [stop]) for key in by_key}
    assert mc.shared_stops(mc.stops_list(both), 2) == {("nominal", 0)}


def test_a_box_says_its_runs_and_its_stops():
    assert mc.box_label("pid", 7, 1) == "pid\nn = 7, 1 stopped"
    assert mc.box_label("mfac", 8, 0) == "mfac\nn = 8"
