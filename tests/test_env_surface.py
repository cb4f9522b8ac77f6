"""The environments end an episode whose hull leaves the water as Simulation.run stops a run
(docs/physics.md, "The hull must stay under the surface"): terminated, the worst step's
reward, info["stop_reason"] saying why, at the same step in the Gymnasium env, the dm_env and
the vector env (whose still-water batch reads the sample in compiled code), and not at all
for an episode that stays below.

The known answer shares no code with the stop: the hull's ends and radius come from the
vehicle's geometry file and its highest point in still water is written out (the cylinder's
top at an end: x sin(pitch) + r cos(pitch) above the CB; roll does not move it); the episode
must end at the first step whose sample has it above z = 0, not one earlier."""

import copy
import dataclasses
import math

import dm_env
import numpy as np
import pytest

from auvsim.envs.dm import AuvDmEnv
from auvsim.envs.gym_env import AuvEnv
from auvsim.envs.task import Randomisation
from auvsim.envs.vector import AuvVectorEnv
from auvsim.experiments.scenarios import load_scenario
from auvsim.vehicles.vehicle import load_vehicle
from tests import test_surface

DURATION_S = 10.0  # 100 steps of heading_change's 0.1 s
# start at the shallowest depth allowed (its top 0.84 m under the mean level); 100 N more
# buoyancy than the Sailfish's own (4 % of its weight) the depth hold cannot hold: it rises
SHALLOW = dataclasses.replace(load_scenario("heading_change"), depth_m=1.0)
EXTRA_BUOYANCY_N = 100.0
# the vector env's vehicles differ: start headings drawn from each one's seed
HEADINGS = Randomisation(initial_heading_deg=30.0)
# lake_15_sea 2 m higher (test_surface: its run stops there): the troughs uncover the hull;
# each vehicle its own wave phases (the sea's read is Python's, after the batch)
SHALLOW_SEA = dataclasses.replace(load_scenario("lake_15_sea"), depth_m=1.0)
SEAS = Randomisation(reseed=True)
hull = test_surface.hull  # the fixture: (nose x, tail x, radius) from the geometry file


@pytest.fixture(scope="module")
def buoyant():
    v = load_vehicle("sailfish")
    b = copy.copy(v)
    b.spec = dataclasses.replace(v.spec, buoyancy_n=v.spec.buoyancy_n + EXTRA_BUOYANCY_N)
    return b


def top_above_mean_level(hull, depth_m: float, pitch_rad: float) -> float:
    nose, tail, r = hull
    s, c = math.sin(pitch_rad), math.cos(pitch_rad)
    return max(nose * s, tail * s) + r * abs(c) - depth_m


def gym_episode(env: AuvEnv, seed: int, actions: np.ndarray):
    """Per step until the end: (observation, reward, terminated, truncated, info), and the
    top's height above the mean level of every sample (the start's first)."""
    env.reset(seed=seed)
    steps, heights = [], []
    for a in actions:
        s = env.task.sample
        heights.append((s.position_ned_m[2], s.pitch_rad))
        steps.append(env.step(a))
        if steps[-1][2] or steps[-1][3]:
            break
    s = env.task.sample
    heights.append((s.position_ned_m[2], s.pitch_rad))
    return steps, heights


def actions(n_steps: int) -> np.ndarray:
    return np.random.default_rng(3).uniform(-1.0, 1.0, (n_steps, 1))


def test_a_rising_hull_ends_the_episode_where_it_leaves_the_water(buoyant, hull):
    """The Gymnasium env ends at the first sample whose hull top (written out) is above the
    mean level, terminated with the worst reward and the reason in info; the samples before
    were all under."""
    env = AuvEnv(SHALLOW, vehicle=buoyant, duration_s=DURATION_S)
    steps, poses = gym_episode(env, 0, actions(env.task.steps_per_episode))
    heights = [top_above_mean_level(hull, z, p) for z, p in poses]
    _, reward, terminated, truncated, info = steps[-1]
    assert terminated and not truncated
    assert len(steps) < env.task.steps_per_episode  # ended early
    assert heights[-1] > 0.0 and max(heights[:-1]) <= 0.0
    assert reward == -env.task.worst_reward
    assert "the hull left the water" in info["stop_reason"]
    assert f"t = {info['time_s']:.3f} s" in info["stop_reason"]
    assert all("stop_reason" not in i for *_, i in steps[:-1])
    env.close()


def test_a_hull_held_under_runs_the_whole_episode(hull):
    """The same start and actions with the vehicle's own buoyancy: held at 1 m, the episode
    runs to its length (truncated), no stop reason."""
    env = AuvEnv(SHALLOW, vehicle="sailfish", duration_s=DURATION_S)
    steps, poses = gym_episode(env, 0, actions(env.task.steps_per_episode))
    assert len(steps) == env.task.steps_per_episode
    assert steps[-1][3] and not any(t for _, _, t, _, _ in steps)
    assert max(top_above_mean_level(hull, z, p) for z, p in poses) < 0.0
    assert all("stop_reason" not in i for *_, i in steps)
    env.close()


def test_the_dm_env_terminates_at_the_same_step(buoyant):
    """dm_env: LAST with discount 0 (termination) at the Gymnasium env's step, the same
    reward and observation; the task names why."""
    env = AuvEnv(SHALLOW, vehicle=buoyant, duration_s=DURATION_S)
    a = actions(env.task.steps_per_episode)
    steps, _ = gym_episode(env, 0, a)
    dm = AuvDmEnv(SHALLOW, vehicle=buoyant, duration_s=DURATION_S, seed=0)
    dm.reset()
    for k, (obs, reward, *_) in enumerate(steps):
        ts = dm.step(a[k])
        assert ts.reward == reward
        assert np.array_equal(np.concatenate(list(ts.observation.values())), obs)
        if k < len(steps) - 1:
            assert ts.step_type == dm_env.StepType.MID
    assert ts.step_type == dm_env.StepType.LAST and ts.discount == 0.0
    assert dm.task.stop_reason == steps[-1][4]["stop_reason"]
    env.close()
    dm.close()


@pytest.mark.parametrize("nthread", [0, 2])
@pytest.mark.parametrize("sea", [False, True])
def test_the_vector_env_ends_each_vehicle_at_its_single_env_step(buoyant, nthread, sea):
    """Three vehicles batched (every layer compiled) that leave the water: buoyant in still
    water (the sample read in the kernel), or uncovered by lake_15_sea's troughs (read after
    the batch). Each ends at its single env's step to the bit (observation, reward,
    terminated, truncated, stop reason); the step after only resets it (NEXT_STEP)."""
    n = 3
    scenario, vehicle, randomisation, duration = (
        (SHALLOW_SEA, "sailfish", SEAS, None) if sea else (SHALLOW, buoyant, HEADINGS, DURATION_S)
    )
    vector = AuvVectorEnv(n, scenario, vehicle=vehicle, randomisation=randomisation,
                          duration_s=duration, nthread=nthread)  # fmt: skip
    singles = [AuvEnv(scenario, vehicle=vehicle, randomisation=randomisation, duration_s=duration)
               for _ in range(n)]  # fmt: skip
    a = np.random.default_rng(5).uniform(-1.0, 1.0, (vector.tasks[0].steps_per_episode, n, 1))
    obs, _ = vector.reset(seed=20)
    for i, env in enumerate(singles):
        assert np.array_equal(obs[i], env.reset(seed=20 + i)[0])
    # batched; in still water read in the kernel, in the sea after it
    assert all(t.persistent and vector._table.read[i] != sea for i, t in enumerate(vector.tasks))
    ended = np.zeros(n, dtype=bool)
    stopped = np.zeros(n, dtype=bool)
    for step in a:
        obs, rewards, terminated, truncated, info = vector.step(step)
        for i, env in enumerate(singles):
            if ended[i]:  # the autoreset step, then its next episode (not compared)
                if vector.tasks[i].k == 0:
                    assert rewards[i] == 0.0 and not (terminated[i] or truncated[i])
                    assert not info.get("_stop_reason", np.zeros(n, bool))[i]
                continue
            expected, reward, term, trunc, single_info = env.step(step[i])
            assert np.array_equal(obs[i], expected) and rewards[i] == reward
            assert (terminated[i], truncated[i]) == (term, trunc)
            if term:
                assert info["_stop_reason"][i]
                assert info["stop_reason"][i] == single_info["stop_reason"]
                assert "the hull left the water" in info["stop_reason"][i]
                stopped[i] = True
            elif "stop_reason" in info:
                assert not info["_stop_reason"][i]
            ended[i] = term or trunc
        if stopped.all():
            break
    assert stopped.all()
    vector.close()
    for env in singles:
        env.close()
