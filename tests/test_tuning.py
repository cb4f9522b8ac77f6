"""Fair tuning: the search space, reproducibility and the tuned-parameters file."""

import math
import tomllib

import numpy as np
import pytest

from auvsim.errors import InputError
from auvsim.experiments.tuning import SearchSpace, TuningSetup, tune_controller, write_tuned


def test_search_space_maps_the_unit_cube_to_the_ranges():
    space = SearchSpace({"kp": (0.1, 10.0), "ki": (0.0, 1.0), "rho": (0.5, 1.0)})
    low, high, mid = (
        space.params(np.zeros(3)),
        space.params(np.ones(3)),
        space.params(np.full(3, 0.5)),
    )
    assert low == pytest.approx({"ki": 0.0, "kp": 0.1, "rho": 0.5})
    assert high == pytest.approx({"ki": 1.0, "kp": 10.0, "rho": 1.0})
    assert mid["kp"] == pytest.approx(1.0)  # log scale: the geometric mean of 0.1 and 10
    assert mid["ki"] == pytest.approx(0.125)  # cubic from zero: 1.0 * 0.5^3
    assert mid["rho"] == pytest.approx(0.75)  # linear


def test_tuning_is_reproducible_and_improves_on_its_first_sample(tmp_path):
    setup = TuningSetup("remus100", budget=6, initial=4, seed=1)
    seen = []
    a = tune_controller(setup, "pid", lambda n, k, c: seen.append(c))
    b = tune_controller(setup, "pid")
    assert a["parameters"] == b["parameters"] and a["cost"] == b["cost"]
    assert a["evaluations"] == 6 and len(seen) == 6
    assert a["cost"] == min(seen) <= seen[0]
    path = write_tuned(tmp_path / "tuned.toml", setup, [a], {})
    data = tomllib.loads(path.read_text())
    assert data["remus100"]["simulation"]["pid"] == pytest.approx(a["parameters"])
    assert math.isclose(data["meta"]["remus100"]["simulation"]["cost"]["pid"], a["cost"])


def test_tuning_rejects_a_budget_smaller_than_its_sample():
    with pytest.raises(InputError, match="initial"):
        tune_controller(TuningSetup("remus100", budget=4, initial=4), "pid")


@pytest.mark.parametrize("budget", [-1, 0, 2])
def test_a_budget_too_small_for_any_search_is_named(budget):
    """An attacker's find: --budget -1 --initial 2 blamed --initial."""
    with pytest.raises(InputError, match=r"budget \(--budget\) must be at least 3"):
        TuningSetup("remus100", budget=budget, initial=2)


def test_an_extending_controller_is_tuned_over_what_it_adds():
    from auvsim.experiments.tuned import tuned_parameters

    base = tuned_parameters("sailfish", "adrc-mfac")
    assert base
    r = tune_controller(
        TuningSetup("sailfish", budget=3, initial=2), "fuzzy-adrc-mfac", base_parameters=base
    )
    assert sorted(r["tuned_over"]) == ["a_max", "a_min", "k_a", "k_e", "k_ec"]
    assert {k: r["parameters"][k] for k in base} == base


def test_tuned_file_quotes_every_name(tmp_path):
    """A scenario file name with a quote, a backslash or a dot must read back unchanged."""
    setup = TuningSetup("sailfish", scenario='my "odd" \\ tun.ing.toml', budget=3, initial=2)
    result = {"controller": "pid", "parameters": {"kp": 1.5}, "cost": 0.25, "radius": 0.5}
    result["clean_step"] = {"at_limit_second_half": 0.0, "rudder_std_last_quarter_deg": 0.1}
    path = write_tuned(tmp_path / "tuned.toml", setup, [result], {})
    data = tomllib.loads(path.read_text())
    assert data["meta"]["sailfish"]["simulation"]["scenario"] == 'my "odd" \\ tun.ing.toml'
    assert data["sailfish"]["simulation"]["pid"] == {"kp": 1.5}


SHORT_STEP = """\
name = "short_step"
duration_s = 6.0
control_period_s = 0.25
speed_mps = 0.5
[reference]
kind = "steps"
steps = [[0.0, 10.0]]
[analysis]
kind = "step"
target_deg = 10.0
"""


def test_tune_a_vehicle_folder_tunes_that_folder_and_keys_it_by_its_name(tmp_path):
    """A copy of the Sailfish renamed `slowfin`, with its rudder limit cut to 2 deg: the tuning
    must run that vehicle (a rudder that weak cannot make the shipped Sailfish's costs) and
    write its results under `slowfin`."""
    import shutil

    from auvsim.cli import main
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.experiments.tuning import tuning_cost
    from auvsim.vehicles import build_models
    from auvsim.vehicles.vehicle import load_vehicle

    folder = tmp_path / "slowfin"
    shutil.copytree(load_vehicle("sailfish").folder, folder)
    toml = (folder / "vehicle.toml").read_text()
    toml = toml.replace('name = "sailfish"', 'name = "slowfin"').replace(
        "limit_deg = 30.0", "limit_deg = 2.0", 1
    )
    (folder / "vehicle.toml").write_text(toml)
    (folder / "sailfish.xml").unlink()
    assert build_models.main(["--vehicle-dir", str(folder)]) == 0
    scenario = tmp_path / "short_step.toml"
    scenario.write_text(SHORT_STEP)
    out = tmp_path / "tuned.toml"
    args = ["tune", "--vehicle", str(folder), "--controller", "pid", "--budget", "3"]
    args += ["--initial", "2", "--workers", "1", "--scenario", str(scenario), "--out", str(out)]
    assert main(args) == 0
    data = tomllib.loads(out.read_text())
    assert "sailfish" not in data and "sailfish" not in data["meta"]
    params = data["slowfin"]["simulation"]["pid"]
    short = load_scenario(str(scenario))
    on_folder = tuning_cost(short, load_vehicle(folder), "pid", params)
    on_shipped = tuning_cost(short, load_vehicle("sailfish"), "pid", params)
    assert on_folder != on_shipped  # the two vehicles are told apart by this cost
    assert data["meta"]["slowfin"]["simulation"]["cost"]["pid"] == pytest.approx(on_folder)


# the lake set the first tuner found for ADRC+MFAC on the Sailfish (issue #14): b0 = 3.53,
# about 91 times the hull's rudder gain at 0.5 m/s; it limit-cycles in every lake run
CYCLING_ADRC_MFAC = {
    "b0": 3.526501837025627,
    "eso_w0": 2.979595567001722,
    "eta": 0.10492482720345735,
    "lambda_": 0.016205120196595552,
    "lead_s": 9.999864102302238,
    "mu": 5.658886382003792,
    "phi1": 0.1253995217515664,
    "rho": 0.5142541387219097,
    "td_h0_factor": 3.142065886972775,
    "td_r": 0.047719486357782066,
}
# found by hand inside the tuning ranges, b0 half the hull's rudder gain: no cycle
HAND_ADRC_MFAC = {
    "b0": 0.01945,
    "eso_w0": 1.0,
    "lead_s": 5.0,
    "phi1": 0.1,
    "lambda_": 0.1,
    "rho": 0.806,
    "eta": 0.01,
    "mu": 1.0,
    "td_r": 0.005,
    "td_h0_factor": 1.0,
}


def test_b0_is_searched_around_the_vehicles_own_rudder_gain():
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.experiments.tuning import B0_FACTOR, b0_range
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle = load_vehicle("sailfish")
    model = vehicle.yaw_model(0.5)
    gain = abs(model.k1 / model.b2)  # yaw acceleration per rad of rudder, 0.0389 1/s^2
    low, high = b0_range(vehicle, load_scenario("tuning_lake"))
    assert (low, high) == pytest.approx((gain / B0_FACTOR, gain * B0_FACTOR))
    assert low < HAND_ADRC_MFAC["b0"] < high < CYCLING_ADRC_MFAC["b0"]


def test_the_cost_ranks_a_cycling_set_below_a_clean_one():
    """The cycling set is screened out (its linear closed loop has a radius above 1) and costs
    more than any simulated run; the hand-found set passes the screen and is simulated."""
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.experiments.tuning import UNSTABLE_COST, screen_plant, tuning_cost
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle, scenario = load_vehicle("sailfish"), load_scenario("tuning_lake")
    plant = screen_plant(vehicle, scenario)
    cycling = tuning_cost(scenario, vehicle, "adrc-mfac", CYCLING_ADRC_MFAC, plant)
    clean = tuning_cost(scenario, vehicle, "adrc-mfac", HAND_ADRC_MFAC, plant)
    assert cycling > UNSTABLE_COST + 1.0  # radius > 1
    assert clean < 5.0


def test_time_at_the_rudder_limit_is_counted_over_the_second_half_only():
    """Samples 0..10 s every 0.5 s (21); the second half is t >= 5 s (11 samples); the rudder is
    at 30 deg (limit 30, margin 0.5) for t <= 2 s (the turn) and for t >= 8.5 s (4 samples)."""
    from types import SimpleNamespace

    from auvsim.experiments.tuning import second_half_at_limit
    from auvsim.vehicles.vehicle import load_vehicle

    t = np.arange(0.0, 10.001, 0.5)
    rudder = np.where((t <= 2.0) | (t >= 8.5), -29.6, 3.0)
    result = SimpleNamespace(trajectory={"t_s": t, "rudder_deg": rudder})
    assert second_half_at_limit(result, load_vehicle("sailfish")) == pytest.approx(4 / 11)


def test_the_search_draws_b0_from_the_vehicles_range_and_spends_the_budget(tmp_path, monkeypatch):
    """Every point the optimiser asks for has b0 within g / 10 .. 10 g, and exactly the budget
    is spent (a stand-in cost: the search, not the simulation, is under test)."""
    from auvsim.experiments import tuning
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.vehicles.vehicle import load_vehicle

    scenario = tmp_path / "short_step.toml"
    scenario.write_text(SHORT_STEP)
    asked: list[float] = []

    def stand_in(scenario, vehicle, name, params, plant=None, tracking=None) -> float:
        asked.append(params["b0"])
        return (math.log(params["b0"]) + 3.0) ** 2

    monkeypatch.setattr(tuning, "tuning_cost", stand_in)
    setup = TuningSetup("sailfish", budget=40, initial=8, scenario=str(scenario))
    result = tune_controller(setup, "adrc")
    low, high = tuning.b0_range(load_vehicle("sailfish"), load_scenario(str(scenario)))
    assert len(asked) == 40 == result["evaluations"]
    assert all(low <= b <= high for b in asked)
    assert min(asked) < 0.1 * high and max(asked) > 10 * low  # spread over the range


def test_screened_out_points_do_not_count_against_the_budget(tmp_path, monkeypatch):
    """A stand-in cost screens out every b0 above 0.02: the budget (20) is spent on simulated
    points only, and every point asked for is counted, simulated or screened out."""
    from auvsim.experiments import tuning

    scenario = tmp_path / "short_step.toml"
    scenario.write_text(SHORT_STEP)
    asked: list[float] = []

    def stand_in(scenario, vehicle, name, params, plant=None, tracking=None) -> float:
        asked.append(params["b0"])
        return tuning.UNSTABLE_COST + 1.5 if params["b0"] > 0.02 else params["b0"]

    monkeypatch.setattr(tuning, "tuning_cost", stand_in)
    setup = TuningSetup("sailfish", budget=20, initial=8, scenario=str(scenario))
    result = tune_controller(setup, "adrc")
    simulated = [b for b in asked if b <= 0.02]
    assert len(simulated) == 20 == result["evaluations"]
    assert result["screened_out"] == len(asked) - 20 > 0


@pytest.mark.parametrize(
    ("args", "message"),
    [(["--budget", "0"], "budget (--budget) must be at least 3, got 0"),
     (["--budget", "10", "--initial", "1"], "initial (1) must be in [2, budget = 10)"),
     (["--scenario", "no_such_scenario"], "no_such_scenario")],
)  # fmt: skip
def test_tune_checks_every_input_before_it_starts(args, message, tmp_path):
    """A bad number or scenario is refused before the start line: nothing says it began."""
    import subprocess
    import sys

    proc = subprocess.run(
        [sys.executable, "-m", "auvsim.cli", "tune", "--out", str(tmp_path / "t.toml"), *args],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert proc.returncode == 2, proc.stderr
    assert message in proc.stderr
    assert proc.stderr.startswith("auvsim: error: "), proc.stderr
    assert list(tmp_path.iterdir()) == []


def _synthetic(t, desired, heading, rudder, overshoot_deg=0.0):
    from types import SimpleNamespace

    traj = {
        "t_s": np.asarray(t, dtype=float),
        "desired_heading_deg": np.asarray(desired, dtype=float),
        "heading_unwrapped_deg": np.asarray(heading, dtype=float),
        "rudder_deg": np.asarray(rudder, dtype=float),
    }
    return SimpleNamespace(trajectory=traj, metrics={"overshoot_deg": overshoot_deg})


def test_step_cost_parts_against_hand_computed_values():
    """t = 0..4 s, |error| 30, 20, 10, 0, 0 deg: ITAE = trapezoid of t |e| = 10 + 20 + 10 = 40
    deg s^2, / T^2 = 2.5; rudder travel 29.6 + 24.6 + 24.7 + 59.5 = 138.4 deg in 4 s; second
    half t >= 2 s: 2 of its 3 samples within 0.5 deg of the 30 deg limit."""
    from auvsim.experiments import tuning
    from auvsim.vehicles.vehicle import load_vehicle

    run = _synthetic(range(5), [30.0] * 5, [0, 10, 20, 30, 30], [0, 29.6, 5, 29.7, -29.8], 0.4)
    parts = tuning.step_cost_parts(run, load_vehicle("sailfish"))
    assert parts == pytest.approx({
        "itae": 2.5,
        "overshoot": 0.4,
        "rudder_travel": tuning.RUDDER_WEIGHT_PER_DEG_S * 138.4 / 4,
        "at_limit": tuning.LIMIT_WEIGHT * 2 / 3,
    })  # fmt: skip


def test_tracking_cost_parts_against_hand_computed_values():
    """Errors 0, 1, 1, -1, 0 deg: RMSE sqrt(3/5); rudder travel 2 + 4 + 4 + 27.8 = 37.8 deg in
    4 s; 1 sample of 5 within 0.5 deg of the limit (the whole run counts: no turn to exclude).
    The error is taken across the heading wrap (desired 359 deg, heading 1 deg: 2 deg)."""
    from auvsim.experiments import tuning
    from auvsim.vehicles.vehicle import load_vehicle

    run = _synthetic(range(5), [0, 1, 2, 1, 0], [0, 0, 1, 2, 0], [0, 2, -2, 2, 29.8])
    parts = tuning.tracking_cost_parts(run, load_vehicle("sailfish"))
    assert parts == pytest.approx({
        "tracking_rmse": tuning.TRACKING_RMSE_WEIGHT * math.sqrt(3 / 5),
        "tracking_rudder_travel": tuning.TRACKING_RUDDER_WEIGHT_PER_DEG_S * 37.8 / 4,
        "tracking_at_limit": tuning.LIMIT_WEIGHT * 1 / 5,
    })  # fmt: skip
    wrapped = _synthetic(range(2), [359.0, 359.0], [1.0, 1.0], [0.0, 0.0])
    rmse = tuning.tracking_cost_parts(wrapped, load_vehicle("sailfish"))["tracking_rmse"]
    assert rmse == pytest.approx(tuning.TRACKING_RMSE_WEIGHT * 2.0)


def test_a_chattering_rudder_costs_more_than_a_smooth_one_with_the_same_error():
    """The reverted retune's failure (rudder +-2.7 deg at a 0.8 s period on the sine): same
    heading error, the rudder smooth or with that chatter on top; both parts' rudder terms
    must tell them apart, by about the chatter's travel (4 * 2.7 deg per 0.8 s)."""
    from auvsim.experiments import tuning
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle = load_vehicle("sailfish")
    t = np.arange(0.0, 100.0 + 1e-9, 0.1)
    desired = 8.797 * np.sin(2 * np.pi * t / 100.0)
    heading = 8.797 * np.sin(2 * np.pi * (t - 0.5) / 100.0)
    smooth = 0.5 * np.cos(2 * np.pi * t / 100.0)
    chatter = smooth + 2.7 * np.sign(np.sin(2 * np.pi * t / 0.8 + 0.1))
    for parts in (tuning.tracking_cost_parts, tuning.step_cost_parts):
        calm = parts(_synthetic(t, desired, heading, smooth), vehicle)
        shaky = parts(_synthetic(t, desired, heading, chatter), vehicle)
        error_keys = {"tracking_rmse", "itae", "overshoot"}
        assert {k: v for k, v in calm.items() if k in error_keys} == pytest.approx(
            {k: v for k, v in shaky.items() if k in error_keys}
        )
        weight = (
            tuning.TRACKING_RUDDER_WEIGHT_PER_DEG_S
            if parts is tuning.tracking_cost_parts
            else tuning.RUDDER_WEIGHT_PER_DEG_S
        )
        extra = sum(shaky.values()) - sum(calm.values())
        assert extra == pytest.approx(weight * 4 * 2.7 / 0.8, rel=0.05)


def test_the_tracking_part_runs_one_period_of_the_tracking_scenarios_sine():
    from auvsim.experiments import tuning
    from auvsim.experiments.scenarios import load_scenario

    full = load_scenario("tracking")
    short = tuning.tracking_scenario("simulation")
    assert short.reference == full.reference
    assert short.duration_s == pytest.approx(tuning.TRACKING_PERIODS * full.reference.period_s)
    assert short.analysis.window_s == pytest.approx((0.0, short.duration_s))
    assert tuning.tracking_scenario("lake") is None  # the lake profile has no tracking part


# the reverted session-4 retune of the Sailfish simulation profile (git history, commit
# cb03e42's parent): ADRC+MFAC, and the fuzzy version on top of it, which chatters on the sine
REVERTED_ADRC_MFAC = {
    "b0": 0.11695990284060774,
    "eso_w0": 9.703814638202573,
    "eta": 0.5508134700414421,
    "lambda_": 0.11055248741032933,
    "lead_s": 8.756095200999717,
    "mu": 0.8410692216717597,
    "phi1": 0.425291802089695,
    "rho": 0.49107902534632963,
    "td_h0_factor": 3.002292337725988,
    "td_r": 0.024221319116661484,
}
REVERTED_FUZZY = {
    **REVERTED_ADRC_MFAC,
    "a_max": 1.7312809604637065,
    "a_min": 0.8762855753405815,
    "k_a": 0.037570745502452686,
    "k_e": 8.479613206823524,
    "k_ec": 118.81781848581362,
}


def test_the_tracking_part_ranks_the_reverted_chattering_set_below_its_base():
    """The step cost alone preferred the fuzzy set that chatters on the sine to its own
    ADRC+MFAC base (which is how the reverted retune picked it); with the tracking part it
    costs more, through the rudder travel on the sine."""
    from auvsim.experiments import tuning
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle, scenario = load_vehicle("sailfish"), load_scenario("tuning")
    plant, tracking = tuning.screen_plant(vehicle, scenario), tuning.tracking_scenario("simulation")
    base = tuning.tuning_cost_parts(
        scenario, vehicle, "adrc-mfac", REVERTED_ADRC_MFAC, plant, tracking
    )
    fuzzy = tuning.tuning_cost_parts(
        scenario, vehicle, "fuzzy-adrc-mfac", REVERTED_FUZZY, plant, tracking
    )
    step_keys = ("itae", "overshoot", "rudder_travel", "at_limit")
    assert sum(fuzzy[k] for k in step_keys) < sum(base[k] for k in step_keys)
    assert sum(fuzzy.values()) > sum(base.values())
    assert fuzzy["tracking_rudder_travel"] > 3 * base["tracking_rudder_travel"]


def test_clean_step_cost_parts_against_hand_computed_values():
    """0..40 s every 0.25 s (161 samples); last quarter t >= 30 s (41 samples): the rudder is a
    sine of 2 deg amplitude there, period 2.5 s (10 samples), so 30..39.75 s holds 4 whole
    periods (mean 0, mean square 2^2 / 2) and t = 40 s adds a zero: std^2 = 40 * 2 / 41.
    Second half t >= 20 s (81 samples): at the 30 deg limit (margin 0.5) for 20 <= t < 25 s
    (20 samples)."""
    from auvsim.experiments import tuning
    from auvsim.vehicles.vehicle import load_vehicle

    t = np.arange(0.0, 40.0 + 1e-9, 0.25)
    rudder = np.where((t >= 20.0) & (t < 25.0), 29.7, 0.0)
    rudder = np.where(t >= 30.0, 2.0 * np.sin(2 * np.pi * (t - 30.0) / 2.5), rudder)
    run = _synthetic(t, [30.0] * len(t), [30.0] * len(t), rudder)
    parts = tuning.clean_cost_parts(run, load_vehicle("sailfish"))
    assert parts == pytest.approx({
        "clean_rudder_std": tuning.CLEAN_STD_WEIGHT * math.sqrt(40 * 2.0 / 41),
        "clean_at_limit": tuning.LIMIT_WEIGHT * 20 / 81,
    })  # fmt: skip


def test_the_lake_profile_adds_its_clean_step_and_weighs_its_steps_rudder_travel():
    from auvsim.experiments import tuning
    from auvsim.experiments.scenarios import load_scenario

    lake, step = tuning.profile_terms("lake", load_scenario("tuning_lake")), load_scenario("tuning")
    assert lake["tracking"] is None and lake["rudder_weight"] == 0.05
    assert lake["clean"].waves is None and lake["clean"].heading_noise_deg == 0.0
    assert lake["clean"].reference == load_scenario("tuning_lake").reference
    simulation = tuning.profile_terms("simulation", step)
    assert simulation["clean"] is None and simulation["tracking"] is not None
    assert simulation["rudder_weight"] == tuning.RUDDER_WEIGHT_PER_DEG_S


# The Sailfish lake MFAC sets before and after the lake cost gained its clean step (issue #14,
# 2026-12-15): the earlier one rings on the clean step (rudder std 1.30 deg over its last
# quarter, decaying by about 3.5x per 30 s), the retuned one 0.47 deg (about 4.5x per 30 s).
RINGING_LAKE_MFAC = {
    "eta": 0.9919556749702026,
    "lambda_": 0.044234643869361816,
    "lead_s": 8.236808136200828,
    "mu": 0.10898768311907954,
    "phi1": 0.28127866740442753,
    "rate_damping_s": 4.937980830527032,
    "rho": 0.136036630386704,
}
RETUNED_LAKE_MFAC = {
    "eta": 0.11843974738648981,
    "lambda_": 0.20786751033777745,
    "lead_s": 9.991735669482791,
    "mu": 0.8305616820377875,
    "phi1": 0.3938723296161652,
    "rate_damping_s": 4.999338913546865,
    "rho": 0.20501519271169888,
}


def test_the_lake_cost_ranks_the_ringing_mfac_set_below_the_retuned_one():
    """The earlier lake cost (step only, rudder weight 0.01) preferred the set that rings on
    the clean step, which is how the earlier lake tuning picked it; with the clean step's part
    it costs more, through its rudder spread there."""
    from auvsim.experiments import tuning
    from auvsim.experiments.scenarios import load_scenario
    from auvsim.vehicles.vehicle import load_vehicle

    vehicle, scenario = load_vehicle("sailfish"), load_scenario("tuning_lake")
    terms = tuning.profile_terms("lake", scenario)
    ringing, retuned = (
        tuning.tuning_cost_parts(scenario, vehicle, "mfac", p, **terms)
        for p in (RINGING_LAKE_MFAC, RETUNED_LAKE_MFAC)
    )
    assert tuning.tuning_cost(scenario, vehicle, "mfac", RINGING_LAKE_MFAC) < tuning.tuning_cost(
        scenario, vehicle, "mfac", RETUNED_LAKE_MFAC
    )
    assert sum(ringing.values()) > sum(retuned.values())
    assert ringing["clean_rudder_std"] > 2 * retuned["clean_rudder_std"]
    assert ringing["clean_rudder_std"] > tuning.CLEAN_STD_WEIGHT * tuning.CYCLING_RUDDER_STD_DEG


def test_a_set_that_does_not_settle_is_warned_about():
    """An attacker's find: a 4-evaluation tune wrote an MFAC set whose clean-step rudder spread
    18 deg with 8.6 % at the limit, silently."""
    from auvsim.experiments.tuning import CYCLING_RUDDER_STD_DEG, cycling_warning

    def result(at_limit: float, spread: float) -> dict:
        step = {"at_limit_second_half": at_limit, "rudder_std_last_quarter_deg": spread}
        return {"controller": "mfac", "clean_step": step}

    assert cycling_warning(result(0.0, 1e-4)) is None
    assert cycling_warning(result(0.0, CYCLING_RUDDER_STD_DEG)) is None
    assert "8.6% of its second half" in cycling_warning(result(0.086, 18.1))
    assert "spread 0.6 deg" in cycling_warning(result(0.0, 0.6))


def test_a_retune_can_be_tried_before_it_is_installed(tmp_path, monkeypatch):
    """A newcomer's find: `auvsim tune --out FILE` was a dead end (only --install, which
    rewrites the package's file, made runs use a retune). AUVSIM_TUNED_FILE names the file the
    runs read; a missing one is refused, naming the variable."""
    from auvsim.experiments.tuned import tuned_parameters

    shipped = tuned_parameters("sailfish", "pid")
    mine = tmp_path / "tuned.toml"
    mine.write_text("[sailfish.simulation.pid]\nkp = 0.123\n")
    monkeypatch.setenv("AUVSIM_TUNED_FILE", str(mine))
    assert tuned_parameters("sailfish", "pid") == {"kp": 0.123} != shipped
    monkeypatch.setenv("AUVSIM_TUNED_FILE", str(tmp_path / "typo.toml"))
    with pytest.raises(InputError, match="AUVSIM_TUNED_FILE must name a tuned-parameters file"):
        tuned_parameters("sailfish", "pid")
    monkeypatch.delenv("AUVSIM_TUNED_FILE")
    assert tuned_parameters("sailfish", "pid") == shipped
