"""The report of `auvsim paper`: our tables beside the paper's, whether its orderings hold, and
the sections beyond the paper, as Markdown."""

import itertools
import math
import tomllib
from importlib import resources
from pathlib import Path

import numpy as np

import controllers
from auvsim.experiments import robustness
from auvsim.experiments.guidance import los_steady_offset_m
from auvsim.experiments.paper_plan import (
    BEYOND_SCENARIOS,
    CONTROLLERS,
    LABELS,
    PHYSICAL_VARIANTS,
    QUICK_MAX_DURATION_S,
)
from auvsim.experiments.runner import RunResult
from auvsim.experiments.scenarios import Scenario, load_scenario
from auvsim.experiments.tuned import load_tuned


def paper_tables() -> dict:
    path = Path(str(resources.files("auvsim"))) / "data" / "paper_tables.toml"
    return tomllib.loads(path.read_text())


def radius_text(radius: float) -> str:
    """A spectral radius with six decimals, or as 1 - margin where six decimals would print
    1.000000: a slow integral mode sits at 0.9999999, stable, and must not read as 1 (found by
    a newcomer)."""
    text = f"{radius:.6f}"
    if text != "1.000000" or radius == 1.0:
        return text
    return f"1 {'-' if radius < 1.0 else '+'} {abs(1.0 - radius):.1e}"


def _fmt(x: float) -> str:
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "n/a"
    return f"{x:.4g}" if abs(x) < 100 else f"{x:.2f}"


def printed_decimals(values: list[float]) -> int:
    """How many decimals the paper prints in a column (its resolution)."""
    return max((len(repr(float(v)).split(".")[1].rstrip("0")) for v in values), default=0)


def ordering_holds(
    paper: dict[str, float], ours: dict[str, float], decimals: int = 12
) -> tuple[bool, int, int]:
    """For every pair the paper ranks strictly, does ours rank them the same way, at the
    paper's printed resolution (a tie in ours where the paper has none disagrees)?"""
    ours = {k: round(v, decimals) for k, v in ours.items()}
    names = [n for n in paper if n in ours]
    strict = agree = 0
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            if paper[a] == paper[b]:
                continue
            strict += 1
            pa, oa = paper[a] - paper[b], ours[a] - ours[b]
            agree += (pa > 0 and oa > 0) or (pa < 0 and oa < 0)
    return strict == agree, agree, strict


def rms_closeness(
    paper_desired: float,
    paper_vals: dict[str, float],
    ours: dict[str, dict[str, float]],
    our_vals: dict[str, float],
) -> tuple[dict[str, float], dict[str, float]]:
    """The paper ranks RMS by closeness to the desired heading's RMS (section 5): the distances
    |RMS - desired RMS|, the paper's against its desired RMS, ours against our run's."""
    paper_d = {c: abs(v - paper_desired) for c, v in paper_vals.items()}
    our_d = {c: abs(v - ours[c]["desired_rms_deg"]) for c, v in our_vals.items()}
    return paper_d, our_d


def table_markdown(key: str, spec: dict, labels: dict, results: dict) -> tuple[str, dict]:
    columns = spec["columns"]
    ours = {
        c: results[(spec["scenario"], c)].metrics
        for c in CONTROLLERS
        if (spec["scenario"], c) in results
    }
    lines = [f"### {spec['title']}", "", f"Scenario `{spec['scenario']}`.", ""]
    header = "| method | " + " | ".join(f"{c} ours | paper" for c in columns) + " |"
    lines += [header, "|---" * (1 + 2 * len(columns)) + "|"]
    for c in CONTROLLERS:
        if c not in ours:
            continue
        paper_row = spec.get(c)
        cells = []
        for i, col in enumerate(columns):
            paper_cell = _fmt(float(paper_row[i])) if paper_row is not None else "-"
            cells.append(f"{_fmt(ours[c].get(col))} | {paper_cell}")
        lines.append(f"| {labels.get(c, c)} | " + " | ".join(cells) + " |")
    verdicts = {}
    lines += [
        "",
        "Does the paper's ordering of the methods hold in our run (ours rounded to the "
        "paper's printed resolution)?",
        "",
    ]
    for i, col in enumerate(columns):
        paper_vals = {c: float(spec[c][i]) for c in controllers.REGISTRY if c in spec}
        our_vals = {c: ours[c][col] for c in paper_vals if c in ours}
        if col == "rms_deg" and "desired_rms" in spec:
            paper_vals, our_vals = rms_closeness(spec["desired_rms"], paper_vals, ours, our_vals)
        if any(v is None or math.isnan(v) for v in our_vals.values()):
            verdicts[col] = None
            lines.append(f"- {col}: not comparable (a value is n/a)")
            continue
        decimals = printed_decimals(list(paper_vals.values()))
        holds, agree, strict = ordering_holds(paper_vals, our_vals, decimals)
        if strict == 0:
            verdicts[col] = None
            lines.append(f"- {col}: the paper ranks no pair strictly (all equal)")
            continue
        verdicts[col] = holds
        word = "holds" if holds else "does not hold"
        lines.append(f"- {col}: {word} ({agree} of {strict} strictly ranked pairs agree)")
    return "\n".join(lines) + "\n", verdicts


STATIC_NOTES = """\
## How to read this report

- Vehicle: **{vehicle}** for every table (the paper's own Sailfish AUV has no published
  coefficients; see docs/experiments.md). The paper's numbers are copied as printed.
- Every controller was tuned by the same procedure (`auvsim tune`: same scenario, cost, optimiser
  and budget of evaluations; docs/experiments.md) and runs here with those parameters unchanged
  in every scenario, as the paper keeps its parameters between scenarios.
- Metric definitions (the paper gives none for the step metrics): overshoot = largest excursion
  beyond the target in the step direction; rising time = 10 % to 90 % of the step; adjusting
  time = last entry into a band of +-2 % of the step; steady-state error = mean |error| over the
  last 5 s of the window, or over the paper's steady window in the lake tables; RMS, RMSE, MAE
  as Eqs. 56-58; "RMS error" of Table 15 = |RMS(actual) - RMS(desired)|.
- A uniform steady current changes nothing in the motion relative to the water (the relative
  form of Eqs. 7-14 is Galilean invariant), so the "with current" runs switch the current on
  (Table 3: at the step; Tables 5-6: at 250 s and off at 280 s) with a 2 s smoothstep ramp; the
  heading loop sees the transient. The paper reports larger effects of a steady current, which
  its misprinted Eqs. 8 and 10-12 would produce; we do not reproduce that.
- The lake tables are simulated "lake-trial conditions" (0.5 m/s, 4 Hz, a stated sea-state
  stand-in and sensor noise), not a lake.
"""


def write_report(
    out: Path,
    vehicle: str,
    results: list[RunResult],
    robust: list[RunResult],
    quick: bool,
    seconds: float,
    workers: int,
    monte_carlo_section: str = "",
) -> dict:
    tables = paper_tables()
    labels = tables["controllers"]["labels"]
    by_key = {(r.scenario, r.controller): r for r in results}
    tuned = load_tuned()
    parts = [
        "# auvsim paper: Li, He et al., Electronics 2019, reproduced\n",
        f"Generated by `auvsim paper{' --quick' if quick else ''}` in {seconds:.0f} s with "
        f"{workers} worker process(es).\n",
    ]
    if quick:
        parts.append(
            f"**Quick mode**: every scenario cut to {QUICK_MAX_DURATION_S:g} s, so the "
            "tracking tables miss their current windows; numbers are for CI only.\n"
        )
    if vehicle not in tuned:
        parts.append(f"**Untuned**: no tuned parameters for {vehicle}; controller defaults used.\n")
    parts.append(STATIC_NOTES.format(vehicle=vehicle))
    parts.append(tuning_section(tuned.get("meta", {}).get(vehicle, {})))
    verdicts = {}
    parts.append("## Tables\n")
    for key, spec in tables.items():
        if not key.startswith("table"):
            continue
        text, verdict = table_markdown(key, spec, labels, by_key)
        parts.append(text)
        verdicts[key] = verdict
    parts.append(commentary(verdicts, by_key, tables, quick))
    parts.append(physical_section(tables, labels, by_key, quick))
    parts.append(beyond_section(by_key, labels, quick))
    parts.append(robustness_section(by_key, robust, labels))
    if monte_carlo_section:
        parts.append(monte_carlo_section)
    parts.append("## Figures\n")
    for fig in sorted((out / "figures").glob("*.png")):
        parts.append(f"![{fig.stem}](figures/{fig.name})\n")
    (out / "report.md").write_text("\n".join(parts))
    return verdicts


def tuning_section(meta: dict) -> str:
    """The cost each controller reached in each tuning profile (lower is better)."""
    lines = [
        "## Tuning\n",
        "Cost J reached by `auvsim tune` (same scenario, cost, optimiser and "
        "budget for every controller; lower is better):",
        "",
    ]
    profiles = sorted(meta)
    lines += ["| method | " + " | ".join(profiles) + " |", "|---" * (1 + len(profiles)) + "|"]
    for c in CONTROLLERS:
        cells = [_fmt(meta[p]["cost"].get(c, float("nan"))) for p in profiles]
        lines.append(f"| {LABELS[c]} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "J differs by profile (docs/experiments.md, Fair tuning), so compare within a column: "
        "`simulation` adds to its step a run of the tracking sine; `lake` weighs its noisy "
        "step's rudder travel more and adds the same step without waves and noise (its rudder "
        "spread and time at the limit).",
    ]
    checked = [p for p in profiles if "radius" in meta[p]]
    for p in checked:
        m = meta[p]
        lines += [
            "",
            f"Profile {p}: spectral radius of the linearised closed loop (the tuner's stability "
            "screen, < 1 is stable) and, on a clean step (no waves, no noise), the share of the "
            "second half at the rudder limit and the rudder's standard deviation over the last "
            "quarter (a limit cycle shows in both):",
            "",
            "| method | radius | clean step: time at limit | clean step: rudder std deg |",
            "|---|---|---|---|",
        ]
        for c in CONTROLLERS:
            radius = m["radius"].get(c)
            cells = ["n/a" if radius is None else radius_text(radius)]
            cells += [
                _fmt(m.get(key, {}).get(c, float("nan")))
                for key in ("clean_step_at_limit", "clean_step_rudder_std_deg")
            ]
            lines.append(f"| {LABELS[c]} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Fuzzy+ADRC+MFAC is tuned over its five fuzzy parameters on top of ADRC+MFAC's tuned "
        "ones (k_a -> 0 gives ADRC+MFAC back), so the difference of the two rows is what the "
        "fuzzy layer adds.",
        "",
    ]
    return "\n".join(lines)


def signed_percent(fraction: float) -> str:
    """100 fraction with its sign and one decimal, "+1.5 %"; one that rounds to zero reads
    "0.0 %" (Python prints a tiny negative "-0.0", and a sign says nothing at zero)."""
    text = f"{100.0 * fraction:+.1f}"
    return f"{'0.0' if float(text) == 0.0 else text} %"


def current_effect_lines(by_key: dict, paper: dict, quick: bool) -> list[str]:
    """How much the current windows change our tracking RMSE, beside the paper's change."""
    if quick:
        return [
            "",
            "Quick mode: the tracking runs end before the 250-280 s current windows, so the "
            "effect of the currents is not measured here.",
        ]
    lines = ["", "Effect of the current windows on heading tracking (RMSE, ours):", ""]
    for controller in CONTROLLERS:
        base = by_key.get(("tracking", controller))
        if base is None:
            continue
        cells = []
        for scenario in ("tracking_current", "tracking_current_change"):
            other = by_key.get((scenario, controller))
            if other is not None:
                change = other.metrics["rmse_deg"] / base.metrics["rmse_deg"] - 1.0
                cells.append(f"{scenario} {signed_percent(change)}")
        lines.append(f"- {controller}: " + ", ".join(cells))
    rise = {
        c: paper["table5"][c][1] / paper["table4"][c][1] - 1.0 for c in ("pid", "fuzzy-adrc-mfac")
    }
    return [
        *lines,
        "",
        f"The paper's RMSE rises by {100 * rise['pid']:.0f} % (PID) and "
        f"{100 * rise['fuzzy-adrc-mfac']:.0f} % (fuzzy) with the 250-280 s current. Ours barely "
        "moves, and that is the physics of a uniform current: a steady one changes nothing "
        "relative to the water, and while one speeds up, the Froude-Krylov force and the added "
        "mass carry a (nearly) neutrally buoyant hull along with the water, so the relative "
        "velocity, and with it every hydrodynamic force, hardly changes. Heading disturbances "
        "from currents need shear (a current varying in space), which the paper's model does "
        "not have either.",
    ]


def rudder_limit_lines(by_key: dict) -> list[str]:
    """Share of time at the rudder limit in the lake scenarios: bang-bang rudder motion."""
    lake = [s for s in ("lake_40", "lake_15", "path_tracking") if (s, "pid") in by_key]
    lines = [
        "",
        "Share of the time with the rudder at its limit (within 0.5 deg), lake conditions; a "
        "large share is bang-bang rudder motion, which the heading error alone does not show:",
        "",
    ]
    for controller in CONTROLLERS:
        shares = [
            f"{s} {100 * by_key[(s, controller)].metrics['rudder_at_limit_fraction']:.0f} %"
            for s in lake
            if (s, controller) in by_key
        ]
        lines.append(f"- {controller}: " + ", ".join(shares))
    return [*lines, ""]


def commentary(verdicts: dict, by_key: dict, paper: dict, quick: bool) -> str:
    held = [(t, c) for t, v in verdicts.items() for c, ok in v.items() if ok]
    failed = [(t, c) for t, v in verdicts.items() for c, ok in v.items() if ok is False]
    lines = [
        "## Agreement and disagreement\n",
        f"The paper's ordering of the methods holds in {len(held)} of "
        f"{len(held) + len(failed)} comparable columns.",
        "",
    ]
    if held:
        lines.append("Holds: " + ", ".join(f"{t} {c}" for t, c in held) + ".")
    if failed:
        lines.append("")
        lines.append("Does not hold: " + ", ".join(f"{t} {c}" for t, c in failed) + ".")
    best = {}
    for (scenario, controller), r in by_key.items():
        key = "rmse_deg" if "rmse_deg" in r.metrics else "adjusting_time_s"
        value = r.metrics[key]
        if value == value and (scenario not in best or value < best[scenario][1]):
            best[scenario] = (controller, value, key)
    lines += [
        "",
        "Best method per scenario in our runs (lowest RMSE where defined, else lowest "
        "adjusting time):",
        "",
    ]
    for scenario, (controller, value, key) in sorted(best.items()):
        lines.append(f"- {scenario}: {controller} ({key} {value:.4g})")
    lines += current_effect_lines(by_key, paper, quick)
    lines += rudder_limit_lines(by_key)
    return "\n".join(lines) + "\n"


def cross_current_on_last_leg(scenario: Scenario) -> float:
    """The steady current's component across the last leg (m/s, positive to starboard)."""
    c = scenario.current
    north, east = np.diff(np.array(scenario.guidance.waypoints_ne_m)[-2:], axis=0)[0]
    return c.speed_mps * math.sin(math.radians(c.direction_deg) - math.atan2(east, north))


def predicted_los_offset_m(scenario: Scenario) -> float:
    return los_steady_offset_m(
        scenario.guidance.lookahead_m, cross_current_on_last_leg(scenario), scenario.speed_mps
    )


def beyond_section(by_key: dict, labels: dict, quick: bool) -> str:
    """Path tracking in a cross current: the offset plain LOS must leave, and integral LOS."""
    plain, integral = (load_scenario(name) for name in BEYOND_SCENARIOS)
    c = plain.current
    cross, offset = cross_current_on_last_leg(plain), predicted_los_offset_m(plain)
    lines = [
        "## Beyond the paper: the right-angle path in a cross current\n",
        f"Scenarios `{plain.name}` (LOS) and `{integral.name}` (integral LOS, sigma = "
        f"{integral.guidance.integral_gain_mps:g} m/s): the path of Table 15 in the same lake "
        f"conditions with a steady current of {c.speed_mps:g} m/s toward "
        f"{c.direction_deg:g} deg, {cross:.3f} m/s across the last leg. Unlike the heading "
        "tables, here a uniform current matters: the ground track drifts. Holding a leg needs a "
        "crab angle; plain LOS makes it only from the cross-track error, so it must settle "
        f"{offset:.2f} m off the leg (lookahead tan(asin(V_cross / U)); "
        "tests/test_path_current.py holds a straight-leg run to that formula within 2 %, "
        "measured 0.02 %), while the integral state of integral LOS takes the crab angle up. "
        "Steady offset = mean cross-track error over the scenario's steady window (the end of "
        "the last leg; positive to starboard).",
        "",
        "| method | cross-track RMS m, LOS | steady offset m, LOS | cross-track RMS m, integral "
        "LOS | steady offset m, integral LOS |",
        "|---|---|---|---|---|",
    ]
    if quick:
        lines.insert(2, f"**Quick mode**: the runs end at {QUICK_MAX_DURATION_S:g} s, on the first "
                     "leg, before the steady window: the table shows transients only.\n")
    for controller in CONTROLLERS:
        runs = [by_key.get((s, controller)) for s in BEYOND_SCENARIOS]
        if any(r is None for r in runs):
            continue
        los, ilos = (r.metrics for r in runs)
        cells = [
            los["cross_track_rms_m"],
            los.get("cross_track_steady_mean_m"),
            ilos["cross_track_rms_m"],
            ilos.get("cross_track_steady_mean_m"),
        ]
        label = labels.get(controller, controller)
        lines.append(f"| {label} | " + " | ".join(map(_fmt, cells)) + " |")
    return "\n".join(lines) + "\n"


def _adjusting_or_never(r: RunResult) -> float:
    a = r.metrics["adjusting_time_s"]
    return math.inf if math.isnan(a) else a


def robustness_section(by_key: dict, robust: list[RunResult], labels: dict) -> str:
    """Worst cases of each controller over the perturbed plants, beside its nominal run."""
    errors = robustness.plant_errors()
    step = robustness.robustness_scenario().analysis
    lines = [
        "## Beyond the paper: robustness to model error\n",
        f"Each controller, with the parameters tuned for the nominal vehicle, steers the "
        f"{robustness.DURATION_S:g} s, {step.start_deg:g} -> {step.target_deg:g} deg heading "
        f"change of `{robustness.SCENARIO}` on "
        f"{len(errors)} plants whose coefficients are off: rudder effectiveness (Y_uudr and "
        f"N_uudr) x{' or x'.join(f'{f:g}' for f in robustness.RUDDER_FACTORS)}, yaw damping N_ur "
        f"x{' or x'.join(f'{f:g}' for f in robustness.YAW_DAMPING_FACTORS)}, sway-yaw moment N_uv "
        f"x{' or x'.join(f'{f:g}' for f in robustness.MUNK_FACTORS)} (every corner; "
        "auvsim/experiments/robustness.py). "
        "Worst = over those plants whose runs finished; not settled = no entry into the +-2 % "
        f"band that lasts to {robustness.DURATION_S:g} s; stopped = the hull broke the surface "
        "or reached the bottom (a result, without metrics).",
        "",
        "| method | adjusting s, nominal | worst adjusting s | worst overshoot deg | worst SSE deg "
        "| plants not settled | plants stopped | worst plant (adjusting) |",
        "|---|---|---|---|---|---|---|---|",
    ]
    stops = []
    for controller in CONTROLLERS:
        every = [r for r in robust if r.controller == controller]
        runs = [r for r in every if r.stopped is None]  # the worst cases: of the whole runs
        nominal = by_key.get((robustness.SCENARIO, controller))
        if not every or nominal is None:
            continue
        stopped = [r for r in every if r.stopped is not None]
        stops += stopped
        if runs:
            worst = max(runs, key=_adjusting_or_never)
            cells = [
                _fmt(worst.metrics["adjusting_time_s"]),
                _fmt(max(r.metrics["overshoot_deg"] for r in runs)),
                _fmt(max(r.metrics["sse_deg"] for r in runs)),
                str(sum(math.isnan(r.metrics["adjusting_time_s"]) for r in runs)),
                worst.plant,
            ]
        else:
            cells = [f"all {len(every)} stopped"] * 4 + ["-"]
        cells = [_fmt(nominal.metrics["adjusting_time_s"]), *cells[:4],
                 f"{len(stopped)} of {len(every)}", cells[4]]  # fmt: skip
        lines.append(f"| {labels.get(controller, controller)} | " + " | ".join(cells) + " |")
    if stops:
        lines += ["", "Worst cases over the plants whose runs finished; the runs that stopped "
                  "(no metric computed over a partial run):", ""]  # fmt: skip
        lines += [f"- {labels.get(r.controller, r.controller)}, {r.plant}: at "
                  f"{r.stopped['time_s']:.2f} s, {r.stopped['reason']}" for r in stops]  # fmt: skip
    return "\n".join(lines) + "\n"


PHYSICAL_INTRO = """\
## The paper's tables with physical disturbances

A uniform current cannot disturb the heading (above), and the lake tables' sea is a synthetic
yaw moment. Here each of those tables is run again in moving water that does (issue #13;
docs/experiments.md states and justifies every magnitude, docs/physics.md how each acts on
the hull):

- `*_shear`: the paper's current, plus a horizontal shear of 0.01 1/s whose flow is along the
  track and zero on it: it adds the current's gradient (the water turns at 0.005 rad/s), not
  a drift;
- `*_eddy`: the paper's current, plus a Lamb-Oseen eddy (50 m core, 250 m^2/s: 0.51 m/s at
  its peak, 0.016 rad/s of rotation at the centre) on the track, carried by the current where
  it flows from the start; its centre passed at about 27 s, in the first step's window (Table
  3), or at about 50 s (Tables 5-6);
- `*_sea`: the lake runs at 3 m in an irregular sea (JONSWAP, Hs 0.875 m, Tp 3.9 s, gamma 3.3,
  toward 150 deg, cos-2s spreading s = 10: the middle of sea state 3 for a 20 km fetch) in place
  of the synthetic yaw moment; the same heading-sensor noise.

For each version: our values (the paper's are in the tables above), whether the paper's
ordering holds (as above, at its printed resolution), our ranking (best first; RMS by
closeness to the desired RMS) and which pairs of methods swap against the paper-faithful run.
"""


def _our_column(spec: dict, col: str, metrics: dict[str, dict]) -> dict[str, float]:
    """Our values of a column as the paper ranks them (RMS: distance to the desired RMS)."""
    values = {c: m[col] for c, m in metrics.items() if col in m}
    if col == "rms_deg" and "desired_rms" in spec:
        _, values = rms_closeness(spec["desired_rms"], {}, metrics, values)
    return values


def _ranking(values: dict[str, float], labels: dict) -> str:
    """Best first; equal values (to 12 decimals, as ordering_holds) joined by '='."""
    if any(v is None or math.isnan(v) for v in values.values()):
        return "n/a"
    ranked = sorted(values, key=values.get)
    text = labels.get(ranked[0], ranked[0])
    for before, c in itertools.pairwise(ranked):
        tie = round(values[before], 12) == round(values[c], 12)
        text += (" = " if tie else " < ") + labels.get(c, c)
    return text


def _swaps(base: dict[str, float], other: dict[str, float], labels: dict) -> list[str]:
    """The pairs ranked one way in base and the other way (or tied) in other."""
    names = [c for c in CONTROLLERS if c in base and c in other]
    out = []
    for i, a in enumerate(names):
        for b in names[i + 1 :]:
            before, after = base[a] - base[b], other[a] - other[b]
            if before * after <= 0 and (before != 0 or after != 0):
                out.append(f"{labels.get(a, a)}/{labels.get(b, b)}")
    return out


def physical_section(tables: dict, labels: dict, by_key: dict, quick: bool) -> str:
    """Each table with physical variants: its paper-faithful and physical runs side by side,
    the paper's ordering in each and what changed in ours."""
    lines = [PHYSICAL_INTRO]
    if quick:
        lines += [
            f"Quick mode: every run cut to {QUICK_MAX_DURATION_S:g} s, so the tracking tables "
            "miss the current windows (250-280 s) and most of the eddy (its centre is passed at "
            "about 50 s, its core left at about 85 s).",
            "",
        ]
    for key, spec in tables.items():
        if not key.startswith("table"):
            continue
        variants = PHYSICAL_VARIANTS.get(spec["scenario"], ())
        versions = [v for v in (spec["scenario"], *variants) if (v, "pid") in by_key]
        if not variants or len(versions) < 2:
            continue
        metrics = {
            v: {c: by_key[(v, c)].metrics for c in CONTROLLERS if (v, c) in by_key}
            for v in versions
        }
        lines += [f"### {spec['title']}: paper-faithful and physical", ""]
        header = " | ".join(f"{col} {v}" for col in spec["columns"] for v in versions)
        rule = "|---" * (1 + len(versions) * len(spec["columns"])) + "|"
        lines += [f"| method | {header} |", rule]
        for c in CONTROLLERS:
            cells = [_fmt(metrics[v].get(c, {}).get(col, float("nan")))
                     for col in spec["columns"] for v in versions]  # fmt: skip
            lines.append(f"| {labels.get(c, c)} | " + " | ".join(cells) + " |")
        lines.append("")
        verdicts = {v: table_markdown(key, {**spec, "scenario": v}, labels, by_key)[1]
                    for v in versions}  # fmt: skip
        for col in spec["columns"]:
            words = []
            for v in versions:
                verdict = verdicts[v].get(col)
                word = {True: "holds", False: "does not hold", None: "not comparable"}[verdict]
                words.append(f"{v} {word}")
            lines.append(f"- {col}: the paper's ordering: " + "; ".join(words) + ".")
            base = _our_column(spec, col, metrics[versions[0]])
            ranks = [f"{v}: {_ranking(_our_column(spec, col, metrics[v]), labels)}"
                     for v in versions]  # fmt: skip
            lines.append("  Ours, best first: " + "; ".join(ranks) + ".")
            for v in versions[1:]:
                swapped = _swaps(base, _our_column(spec, col, metrics[v]), labels)
                change = ", ".join(swapped) if swapped else "nothing"
                lines.append(f"  Changed in {v} against {versions[0]}: {change}.")
        lines.append("")
    return "\n".join(lines) + "\n"
