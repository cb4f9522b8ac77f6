"""The learned baseline: PPO (stable-baselines3) trained on the heading task, one policy per
tuning profile, then evaluated with the paper's metrics beside the tuned classical controllers
on the same environments and seeds (docs/envs.md reports the result).

Needs the optional extra: `.venv/bin/python -m pip install torch==2.13.0` (this machine's CPU
build; see docs/envs.md), then `.venv/bin/python -m pip install -e '.[rl]'`. Run:

    .venv/bin/python -m auvsim.envs.train --timesteps 100000 --out renders/rl

Writes <out>/results.json, <out>/results.md (the metrics tables), <out>/learning_curve.png
and each profile's policy (<out>/ppo_<profile>.zip). Not part of CI: it takes minutes.
"""

import argparse
import dataclasses
import json
import math
import time
from pathlib import Path

import numpy as np

import controllers
from auvsim.envs.gym_env import AuvEnv
from auvsim.envs.policies import ControllerPolicy, evaluate
from auvsim.envs.task import Randomisation
from auvsim.experiments.scenarios import load_scenario

# Training episodes per profile: (scenario, episode length s); a start heading +-45 deg about
# the scenario's makes the step sizes vary; plant +-20 %, a steady current, fresh noise seeds.
# Trained without the lake's wave moment, evaluated with it: the wave callback needs Python
# in every physics step, which made lake training about three times slower.
TRAINING = {
    "simulation": (("heading_change", 40.0), ("tracking", 100.0)),
    "lake": (("lake_40", 50.0), ("lake_15", 50.0)),
}
EVALUATION = {"simulation": ("heading_change", "tracking"), "lake": ("lake_40", "lake_15")}
RANDOMISATION = Randomisation(
    current_speed_mps=(0.0, 0.3), initial_heading_deg=45.0, plant=0.2, reseed=True
)
ENVS_PER_SCENARIO = 2
# the metrics shown per analysis kind (all are in results.json)
SHOWN = {
    "step": ("overshoot_deg", "adjusting_time_s", "sse_deg", "rmse_deg", "rudder_travel_deg",
             "rudder_at_limit_fraction"),
    "tracking": ("rmse_deg", "mae_deg", "rudder_travel_deg", "rudder_at_limit_fraction"),
}  # fmt: skip


def train(profile: str, timesteps: int, out: Path, seed: int):
    """PPO on the profile's training envs; returns the model, its wall time and monitor log."""
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.monitor import Monitor
    from stable_baselines3.common.vec_env import DummyVecEnv

    torch.set_num_threads(1)  # small networks: threads cost more than they give here
    log = out / f"monitor_{profile}"
    log.mkdir(parents=True, exist_ok=True)

    def make(i: int, scenario: str, duration_s: float):
        sc = dataclasses.replace(load_scenario(scenario), duration_s=duration_s, waves=None)
        return lambda: Monitor(AuvEnv(sc, randomisation=RANDOMISATION), str(log / str(i)))

    fns = [
        make(i, name, duration)
        for i, (name, duration) in enumerate(
            [spec for spec in TRAINING[profile] for _ in range(ENVS_PER_SCENARIO)]
        )
    ]
    venv = DummyVecEnv(fns)
    venv.seed(seed)
    model = PPO("MlpPolicy", venv, n_steps=512, batch_size=256, seed=seed, verbose=0)
    start = time.perf_counter()
    model.learn(total_timesteps=timesteps)
    seconds = time.perf_counter() - start
    model.save(out / f"ppo_{profile}.zip")
    venv.close()
    return model, seconds, log


def learning_curve(logs: dict[str, Path], path: Path) -> None:
    """Mean reward per step of each training episode against env steps, per profile."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import pandas

    fig, axes = plt.subplots(1, len(logs), figsize=(5 * len(logs), 3.5), squeeze=False)
    for ax, (profile, log) in zip(axes[0], logs.items(), strict=True):
        frames = [pandas.read_csv(f, skiprows=1) for f in sorted(log.glob("*.monitor.csv"))]
        episodes = pandas.concat(frames).sort_values("t")
        steps = episodes["l"].cumsum()
        per_step = episodes["r"] / episodes["l"]
        ax.plot(steps, per_step, ".", ms=2, alpha=0.4)
        ax.plot(steps, per_step.rolling(20, min_periods=1).mean(), "-")
        ax.set_xlabel("environment steps")
        ax.set_ylabel("reward per step")
        ax.set_title(f"PPO, {profile} profile")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def evaluate_all(profile: str, model, seed: int) -> dict[str, dict[str, dict[str, float]]]:
    """Every scenario of the profile: the PPO policy and each tuned controller, nominal."""

    def ppo(observation: np.ndarray, info: dict) -> np.ndarray:
        return model.predict(observation, deterministic=True)[0]

    results: dict[str, dict[str, dict[str, float]]] = {}
    for scenario in EVALUATION[profile]:
        env = AuvEnv(scenario, record=True)
        rows = {"ppo": evaluate(env, ppo, seed)[1]}
        for name in controllers.REGISTRY:
            rows[name] = evaluate(env, ControllerPolicy.tuned(name, env), seed)[1]
        env.close()
        results[scenario] = rows
    return results


def table(results: dict[str, dict[str, dict[str, float]]]) -> str:
    lines = []
    for scenario, rows in results.items():
        kind = load_scenario(scenario).analysis.kind
        keys = [k for k in SHOWN[kind] if k in rows["ppo"]]  # rmse_deg: steady windows only
        lines += [f"\n{scenario}\n", "| policy | " + " | ".join(keys) + " |"]
        lines.append("| --- " * (len(keys) + 1) + "|")
        for name, metrics in rows.items():
            cells = ["n/a" if not math.isfinite(metrics[k]) else f"{metrics[k]:.3g}" for k in keys]
            lines.append(f"| {name} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--timesteps", type=int, default=100_000, help="per profile")
    parser.add_argument("--profiles", nargs="+", default=list(TRAINING), choices=list(TRAINING))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("renders/rl"))
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    summary: dict[str, dict] = {}
    logs = {}
    for profile in args.profiles:
        model, seconds, logs[profile] = train(profile, args.timesteps, args.out, args.seed)
        summary[profile] = {
            "env_steps": args.timesteps,
            "wall_time_s": seconds,
            "results": evaluate_all(profile, model, args.seed),
        }
        print(f"{profile}: {args.timesteps} env steps in {seconds:.0f} s")
    learning_curve(logs, args.out / "learning_curve.png")
    (args.out / "results.json").write_text(json.dumps(summary, indent=2))
    report = "".join(
        f"\n## {p}: {s['env_steps']} env steps, {s['wall_time_s']:.0f} s\n{table(s['results'])}"
        for p, s in summary.items()
    )
    (args.out / "results.md").write_text(report)
    print(report)


if __name__ == "__main__":
    main()
