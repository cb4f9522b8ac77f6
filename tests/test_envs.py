"""The environments: an episode driven by a tuned controller is run_scenario's run; the
Gymnasium and dm_env conformance checkers pass; seeds give bit-identical episodes; the
randomisation draws what it states; termination and discounts follow docs/envs.md."""

import dataclasses
import math

import gymnasium
import numpy as np
import pytest
from absl.testing import absltest
from dm_env import test_utils
from gymnasium.utils.env_checker import check_env

import auvsim.envs  # noqa: F401 (registers the environments)
from auvsim.envs.dm import AuvDmEnv
from auvsim.envs.gym_env import AuvEnv, HeadingEnv, PathFollowingEnv
from auvsim.envs.observation import observation_row, observation_rows
from auvsim.envs.policies import ControllerPolicy, evaluate
from auvsim.envs.task import DOMAIN, NOMINAL, Randomisation, Task
from auvsim.envs.vector import AuvVectorEnv
from auvsim.errors import InputError
from auvsim.experiments.runner import run_scenario
from auvsim.experiments.scenarios import load_scenario
from auvsim.physics.frames import wrap_pi
from auvsim.sim.trajectory import Trajectory
from tests.helpers import python_water


def short(name: str, duration_s: float = 40.0):
    return dataclasses.replace(load_scenario(name), duration_s=duration_s)


@pytest.mark.parametrize(
    ("scenario", "controller"),
    [
        ("heading_change", "pid"),
        ("lake_40", "adrc-mfac"),
        ("path_tracking", "pid"),
        ("path_tracking_sensors", "pid"),
    ],
)
def test_a_controller_policy_reproduces_run_scenario(scenario, controller):
    """The same trajectory and metrics as run_scenario, within 1e-9 (relative or absolute):
    the policy's action is the command over the rudder limit and the env multiplies it back,
    which may differ from the command in its last bit. lake_40 has waves and heading noise,
    path_tracking LOS guidance, path_tracking_sensors the navigation sensors: their state
    (noise draws, LOS legs, sensor clocks, dead reckoning) must advance alike."""
    sc = short(scenario)
    expected = run_scenario(sc, controller)
    env = AuvEnv(sc, record=True)
    traj, metrics, _ = evaluate(env, ControllerPolicy.tuned(controller, env), seed=0)

    assert len(traj) == len(expected.trajectory)
    shared = [c for c in expected.trajectory.columns if not c.startswith("ctrl_")]
    assert set(shared) <= set(traj.columns)
    for column in shared:
        np.testing.assert_allclose(
            traj[column], expected.trajectory[column], rtol=1e-9, atol=1e-9, err_msg=column
        )
    assert metrics.keys() == expected.metrics.keys()
    for key, value in expected.metrics.items():
        assert metrics[key] == pytest.approx(value, rel=1e-9, abs=1e-9, nan_ok=True), key


@pytest.mark.parametrize("env_id", ["auvsim/Heading-v0", "auvsim/PathFollowing-v0"])
@pytest.mark.parametrize("randomisation", [NOMINAL, DOMAIN], ids=["nominal", "domain"])
def test_gymnasium_env_checker_passes(env_id, randomisation):
    env = gymnasium.make(env_id, randomisation=randomisation, duration_s=5.0)
    check_env(env.unwrapped, skip_render_check=True)


class DmEnvConformance(test_utils.EnvironmentTestMixin, absltest.TestCase):
    """dm_env's own conformance tests, over episodes that end (3 s, 30 steps)."""

    def make_object_under_test(self):
        return AuvDmEnv("tracking", duration_s=3.0, randomisation=DOMAIN, seed=1)

    def make_action_sequence(self):
        rng = np.random.default_rng(0)
        return [rng.uniform(-1.0, 1.0, 1) for _ in range(70)]


def rollout(env: gymnasium.Env, seed: int, steps: int) -> np.ndarray:
    actions = np.random.default_rng(99).uniform(-1.0, 1.0, (steps, 1))
    obs, _ = env.reset(seed=seed)
    rows = [obs]
    for a in actions:
        obs, reward, *_ = env.step(a)
        rows.append(np.append(obs, reward))
    return np.concatenate(rows)


def test_the_same_seed_gives_the_same_episode_to_the_bit():
    make = lambda: PathFollowingEnv(randomisation=DOMAIN, duration_s=10.0)  # noqa: E731
    a, b = make(), make()
    first = rollout(a, 5, 40)
    assert np.array_equal(first, rollout(b, 5, 40))
    assert not np.array_equal(first, rollout(b, 6, 40))  # the seed matters


def test_nominal_episodes_are_the_scenario_as_written():
    task = Task("lake_40", randomisation=NOMINAL)
    task.reset(np.random.default_rng(3))
    assert task.episode_scenario == task.scenario
    assert task.plant is task.vehicle


def test_randomisation_draws_within_its_stated_ranges():
    r = Randomisation(
        current_speed_mps=(0.1, 0.2), wave_fraction=(0.05, 0.1), initial_heading_deg=20.0,
        plant=0.1, reseed=True,
    )  # fmt: skip
    task = Task("tracking", randomisation=r)
    base = task.vehicle.coefficients
    seen = set()
    for seed in range(6):
        task.reset(np.random.default_rng(seed))
        sc = task.episode_scenario
        assert 0.1 <= sc.current.speed_mps <= 0.2
        assert 0.0 <= sc.current.direction_deg <= 360.0 and sc.current.is_constant
        assert 0.05 <= sc.waves.rudder_moment_fraction <= 0.1
        assert abs(sc.initial_heading_deg - task.scenario.initial_heading_deg) <= 20.0
        for name in ("N_uudr", "N_ur", "N_uv"):
            ratio = task.plant.coefficients.get(name) / base.get(name)
            assert 0.9 - 1e-12 <= ratio <= 1.1 + 1e-12
        assert task.plant.coefficients.get("N_uudr") / base.get("N_uudr") == pytest.approx(
            task.plant.coefficients.get("Y_uudr") / base.get("Y_uudr")
        )
        seen.add(sc.noise_seed)
        seen.add(sc.waves.seed)
        # the start heading drawn is the one simulated
        assert math.degrees(task.sample.heading_rad) == pytest.approx(
            (sc.initial_heading_deg + 180.0) % 360.0 - 180.0, abs=1e-9
        )

    assert len(seen) == 12  # fresh noise and wave seeds each episode


def test_observation_reward_and_info_are_as_stated():
    env = HeadingEnv(duration_s=2.0)
    obs, info = env.reset(seed=0)
    # heading_change: 0 -> 30 deg at t = 0, still water, no noise
    assert obs[:2] == pytest.approx([math.sin(math.radians(30)), math.cos(math.radians(30))])
    assert info["desired_heading_rad"] == pytest.approx(math.radians(30.0))
    assert obs[5] == pytest.approx(env.task.scenario.speed_mps, rel=1e-6)
    # tracking: a small error (no clip), no noise, so the observed error is the true one
    env = HeadingEnv("tracking", duration_s=2.0)
    env.reset(seed=0)
    obs, reward, terminated, truncated, _ = env.step(np.array([0.5]))
    e = math.degrees(math.atan2(obs[0], obs[1])) / 10.0
    assert 0.0 < abs(e) < 3.0
    # effort 0.01 * 0.5^2, rate 0.1 * 0.5^2
    assert reward == pytest.approx(-(e * e + 0.0025 + 0.025), rel=1e-9)
    assert obs[4] == 0.5 and not terminated and not truncated
    # beyond +-1 the command saturates (what the observation and the reward see)
    obs, reward, *_ = env.step(np.array([3.0]))
    e = math.degrees(math.atan2(obs[0], obs[1])) / 10.0
    assert obs[4] == 1.0 and reward == pytest.approx(-(e * e + 0.01 + 0.1 * 0.25), rel=1e-9)


# docs/envs.md: what info holds, each a Python float (the vector env: float64 arrays)
INFO = ("time_s", "desired_heading_rad", "heading_rad", "yaw_rate_rad_s", "rudder_rad")


@pytest.mark.parametrize(
    "scenario", ["heading_change", "lake_40", "path_tracking", "path_tracking_sensors"]
)
def test_every_info_value_is_a_python_float(scenario):
    """Heading noise (lake_40), LOS guidance (path_tracking) and the navigation sensors
    (path_tracking_sensors) each make their own readings; randomised."""
    env = AuvEnv(short(scenario, 1.0), randomisation=DOMAIN)
    infos = [env.reset(seed=3)[1]] + [env.step(np.array([0.3]))[4] for _ in range(3)]
    for info in infos:
        assert list(info) == list(INFO)
        assert {k: type(v) for k, v in info.items()} == dict.fromkeys(INFO, float)


@pytest.mark.parametrize(
    "scenario", ["heading_change", "tracking", "lake_40", "path_tracking", "path_tracking_sensors"]
)
def test_evaluate_returns_the_documented_types_for_every_task(scenario):
    """docs/envs.md: (Trajectory, dict[str, float], float) for a step, a tracking, a lake and
    a path task (a path's return was a numpy scalar), and every step's reward a float."""
    env = AuvEnv(short(scenario, 3.0), record=True)
    traj, metrics, total = evaluate(env, ControllerPolicy.tuned("pid", env), seed=0)
    assert type(traj) is Trajectory and type(total) is float
    assert metrics and {type(v) for v in metrics.values()} == {float}
    env.reset(seed=0)
    assert type(env.step(np.array([0.3]))[1]) is float
    dm = AuvDmEnv(short(scenario, 3.0), seed=0)
    dm.reset()
    assert type(dm.step(np.array([0.3])).reward) is float


def test_every_vector_info_value_is_an_array_of_one_float_per_env():
    vector = AuvVectorEnv(3, short("lake_40", 1.0), nthread=0)
    for _, info in (vector.reset(seed=1), vector.step(np.full((3, 1), 0.3))[::4]):
        assert set(info) == {*INFO, *(f"_{k}" for k in INFO)}
        for key in INFO:
            assert type(info[key]) is np.ndarray and info[key].dtype == np.float64
            assert info[key].shape == (3,), key
            assert info[f"_{key}"].dtype == bool and info[f"_{key}"].all()
    vector.close()


def test_an_episode_truncates_at_the_scenario_length():
    env = HeadingEnv("tracking", duration_s=1.0)  # 10 control periods of 0.1 s
    env.reset(seed=0)
    ends = [env.step(np.zeros(1))[2:4] for _ in range(10)]
    assert ends[-1] == (False, True) and all(e == (False, False) for e in ends[:-1])
    with pytest.raises(RuntimeError, match="reset"):
        env.step(np.zeros(1))


def test_a_lost_path_terminates_with_discount_zero():
    """Heading east with the rudder amidships on a northward leg, 1 m lookahead: lost at
    10 m off the leg, i.e. after about 20 s at 0.5 m/s."""
    sc = short("path_tracking", 60.0)
    sc = dataclasses.replace(
        sc, initial_heading_deg=90.0, waves=None, heading_noise_deg=0.0,
        guidance=dataclasses.replace(sc.guidance, lookahead_m=1.0),
    )  # fmt: skip
    env = AuvDmEnv(sc, seed=0)
    step = env.reset()
    n = 0
    while not step.last():
        step = env.step(np.zeros(1))
        n += 1
    assert step.discount == 0.0 and 15.0 <= n * 0.25 <= 30.0
    assert env.task.guidance.cross_track_m > 10.0


def test_wrong_kind_of_scenario_is_refused():
    with pytest.raises(InputError, match="path scenario"):
        HeadingEnv("path_tracking")
    with pytest.raises(InputError, match="heading scenario"):
        PathFollowingEnv("tracking")


def test_envs_leave_no_python_callback_installed_and_release_their_layers():
    """A layer needing Python (a Gauss-Markov current) is installed for its periods only: one
    left installed would break compiling any other model. A compiled one stays until close or
    collection."""
    from auvsim.physics.plugin import DISPATCHER

    before = DISPATCHER.active
    waves = HeadingEnv(python_water("lake_40"), duration_s=5.0)
    waves.reset(seed=0)
    waves.step(np.array([0.1]))
    assert DISPATCHER.active == before
    still = HeadingEnv("tracking", duration_s=5.0)  # compiles a model mid-episode
    still.reset(seed=0)
    assert DISPATCHER.active == before + 1
    waves.step(np.array([0.1]))  # both served: the Python callback for the period
    still.step(np.array([0.1]))
    del still  # collected: its layer goes
    assert DISPATCHER.active == before
    other = HeadingEnv("tracking", duration_s=5.0)
    other.reset(seed=0)
    other.close()
    assert DISPATCHER.active == before


def test_the_compiled_observation_is_the_python_formula_to_the_bit():
    """observation.observation_row (what every env's observation now is) against the Python it
    replaced, on random and edge values (the heading error wrapped, as the task gives it, from
    small and huge angles; values at and beyond the bounds, signed zeros, NaN and infinities):
    the same bits."""
    rng = np.random.default_rng(0)
    bounds = np.array([1.0, 1.0, 20.0, 1.0, 1.0, 50.0, 10.0])
    edges = [0.0, -0.0, 1.0, -1.0, 20.0, -20.0, 50.0, 1e300, -1e300, np.nan, np.inf, -np.inf]

    def pick(spread: float) -> float:  # a value within +-spread, or an edge value
        return float(rng.choice(edges)) if rng.random() < 0.3 else rng.uniform(-spread, spread)

    def heading_error() -> float:  # wrapped, as the task gives it (never infinite)
        if rng.random() < 0.2:
            return float(rng.choice([0.0, -0.0, math.pi, -math.pi, np.nan]))
        return wrap_pi(rng.uniform(-1e6, 1e6) if rng.random() < 0.2 else rng.uniform(-4, 4))

    rows = [
        (heading_error(), pick(60.0), pick(0.6),
         rng.uniform(0.1, 0.6), pick(1.5), pick(60.0), pick(30.0), rng.uniform(1.0, 20.0))
        for _ in range(20_000)
    ]  # fmt: skip

    def python(e, rate, rudder, limit, last, speed, cross, lookahead):
        values = [math.sin(e), math.cos(e), rate, rudder / limit, last, speed, cross / lookahead]
        pairs = zip(values, bounds.tolist(), strict=True)
        return [min(max(v, -b), b) if math.isfinite(v) else 0.0 for v, b in pairs]

    out = np.empty(len(bounds))
    for row in rows:
        row = tuple(float(v) for v in row)
        observation_row(*row, bounds, out)
        assert out.tobytes() == np.array(python(*row)).tobytes(), row
    # the batch form, rows at once, and the six-part (heading) observation
    inputs = np.array(rows, dtype=float)
    batch = np.empty((len(rows), 6))
    observation_rows(inputs, bounds[:6], batch)
    expected = np.array([python(*r)[:6] for r in inputs.tolist()])
    assert batch.tobytes() == expected.tobytes()


@pytest.mark.parametrize("make", [lambda: AuvEnv("tracking", duration_s=2.0),
                                  lambda: AuvDmEnv("tracking", duration_s=2.0)])  # fmt: skip
def test_an_action_of_another_shape_than_one_rudder_command_is_refused(make):
    env = make()
    env.reset(seed=0) if isinstance(env, AuvEnv) else env.reset()
    for bad in (np.array([0.3, 0.9]), np.zeros((2, 1)), np.zeros((1, 1)), "x", []):
        with pytest.raises(InputError, match=r"action must be an array of shape \(1,\)"):
            env.step(bad)
    env.step(np.array([0.3]))
    env.step(0.3)  # a plain number is one command
