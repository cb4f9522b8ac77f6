"""One episode of a scenario, one control period a step: the core that the Gymnasium, dm_env
and vector environments wrap.

An episode is the scenario's run (auvsim.experiments.runner.run_scenario) with the rudder
source replaced by the caller: the same Simulation (physics, servos, speed and depth hold,
through its stepping API), the same desired-heading source (reference profile or LOS guidance)
and the same heading sensor. Randomisation draws the episode's water, start, plant and noise
seeds from the episode's generator. docs/envs.md states observations, reward and termination.
"""

import math
import weakref
from dataclasses import dataclass, replace

import numpy as np

from auvsim.envs.observation import observation_row
from auvsim.errors import InputError, SimulationDiverged, require_range
from auvsim.experiments.robustness import PlantError
from auvsim.experiments.runner import desired_heading, heading_sensor, scenario_simulation
from auvsim.experiments.scenarios import Scenario, WaveSpec, load_scenario
from auvsim.navigation.suite import Navigation
from auvsim.physics.currents import SEED_RANGE, CurrentSpec
from auvsim.physics.frames import wrap_pi
from auvsim.physics.plugin import HydrodynamicLayer
from auvsim.sim.sample import Sample
from auvsim.sim.simulation import MAX_RATE_RAD_S, MAX_SPEED_MPS, Simulation, control_substeps
from auvsim.sim.trajectory import Recorder, Trajectory
from auvsim.vehicles.vehicle import DEFAULT_VEHICLE, Vehicle, load_vehicle

# Reward scales (docs/envs.md): a 10 deg heading error costs 1 a step; errors are clipped at
# three scales so one bad start does not swamp the return.
HEADING_ERROR_SCALE_RAD = math.radians(10.0)
ERROR_CLIP = 3.0
# A path run that strays this many lookaheads off its leg has lost the path: terminated.
LOST_PATH_LOOKAHEADS = 10.0
WAVE_PEAK_PERIOD_S = 5.0  # the lake scenarios' sea, for waves added by randomisation


def rudder_action(action: np.ndarray | float) -> float:
    """The one normalised rudder command of an action of shape (1,) (or a plain number);
    any other shape is refused (reshape(-1)[0] took the first of (2,) silently)."""
    try:
        a = np.asarray(action, dtype=float)
    except (TypeError, ValueError):
        a = None
    if a is None or a.size != 1 or a.ndim > 1:
        shape = "not a number" if a is None else a.shape
        raise InputError(f"action must be an array of shape (1,): the normalised rudder "
                         f"command in [-1, 1], got {shape}")  # fmt: skip
    return float(a.reshape(1)[0])


@dataclass(frozen=True)
class RewardWeights:
    """reward = -(e^2 + effort u^2 + rate du^2 + cross_track c^2), e the heading error over
    HEADING_ERROR_SCALE_RAD and c the cross-track error over the lookahead (both clipped at
    ERROR_CLIP), u the normalised rudder command, du its change since the last step."""

    effort: float = 0.01
    rate: float = 0.1
    cross_track: float = 1.0


@dataclass(frozen=True)
class Randomisation:
    """What each episode draws from its seed. Zero widths and reseed=False: the scenario as
    written, with its own noise and wave seeds (`NOMINAL`)."""

    # a steady uniform current of speed U(lo, hi), toward a direction U(0, 360) deg, replaces
    # the scenario's current when hi > 0
    current_speed_mps: tuple[float, float] = (0.0, 0.0)
    # a wave yaw moment of this fraction U(lo, hi) of the full-rudder moment replaces the
    # scenario's waves when hi > 0 (WaveSpec.rudder_moment_fraction)
    wave_fraction: tuple[float, float] = (0.0, 0.0)
    initial_heading_deg: float = 0.0  # +- this, added to the scenario's start heading
    # +- this relative error on rudder effectiveness, yaw damping N_ur and N_uv, each drawn
    # independently (as auvsim.experiments.robustness.PlantError)
    plant: float = 0.0
    reseed: bool = False  # new sensor-noise and wave-phase seeds each episode

    def __post_init__(self) -> None:
        for name in ("current_speed_mps", "wave_fraction"):
            lo, hi = getattr(self, name)
            require_range(f"{name} low", lo, 0.0, None)
            require_range(f"{name} high", hi, lo, None)
        require_range("initial_heading_deg", self.initial_heading_deg, 0.0, 180.0)
        require_range("plant", self.plant, 0.0, 0.9)


NOMINAL = Randomisation()
# A stated moderate set for training: any steady current to 0.3 m/s, waves to 15 % of the
# full-rudder moment, +-30 deg start, +-20 % plant coefficients, fresh noise.
DOMAIN = Randomisation(
    current_speed_mps=(0.0, 0.3),
    wave_fraction=(0.0, 0.15),
    initial_heading_deg=30.0,
    plant=0.2,
    reseed=True,
)


def _seed(rng: np.random.Generator) -> int:
    return int(rng.integers(SEED_RANGE[0], SEED_RANGE[1], endpoint=True))


def episode_setup(
    scenario: Scenario, vehicle: Vehicle, randomisation: Randomisation, rng: np.random.Generator
) -> tuple[Scenario, Vehicle]:
    """The scenario and plant of one episode (draws in a fixed order: the same generator state,
    the same episode)."""
    r = randomisation
    changes: dict[str, object] = {}
    lo, hi = r.current_speed_mps
    if hi > 0.0:
        speed, direction = rng.uniform(lo, hi), rng.uniform(0.0, 360.0)
        changes["current"] = CurrentSpec(float(speed), float(direction))
    lo, hi = r.wave_fraction
    if hi > 0.0:
        changes["waves"] = WaveSpec(float(rng.uniform(lo, hi)), WAVE_PEAK_PERIOD_S, seed=_seed(rng))
    if r.initial_heading_deg > 0.0:
        offset = rng.uniform(-r.initial_heading_deg, r.initial_heading_deg)
        changes["initial_heading_deg"] = scenario.initial_heading_deg + float(offset)
    if r.reseed:
        changes["noise_seed"] = _seed(rng)
        waves = changes.get("waves", scenario.waves)
        if waves is not None:
            changes["waves"] = replace(waves, seed=_seed(rng))
    plant = vehicle
    if r.plant > 0.0:
        factors = 1.0 + rng.uniform(-r.plant, r.plant, 3)
        plant = PlantError(*(float(f) for f in factors)).plant(vehicle)
    return replace(scenario, **changes), plant


def _remove(layer: HydrodynamicLayer) -> None:
    if layer.installed:
        layer.remove()


class Task:
    """A scenario as an episodic control task; `kind` is "heading" or "path".

    reset(rng) starts an episode; then each step is begin_step(action) -> stepping the physics
    one control period (Simulation.advance, or the batch path of auvsim.envs.batch with
    `schedule`) -> end_step(). `observation` and `measurement` describe the current sample.
    """

    def __init__(
        self,
        scenario: str | Scenario,
        vehicle: str | Vehicle | None = None,
        randomisation: Randomisation = NOMINAL,
        reward: RewardWeights | None = None,
        duration_s: float | None = None,
        record: bool = False,
    ):
        self.scenario = scenario if isinstance(scenario, Scenario) else load_scenario(scenario)
        guidance = self.scenario.guidance
        if guidance is not None and guidance.waypoints_ned_m is not None:
            # the task's loop holds depth; it does not yet pass the 3-D guidance's pitch on
            raise InputError(
                f"scenario {self.scenario.name}: a 3-D path (guidance.waypoints_ned_m) is not "
                "supported as a learning task yet; run it with `auvsim run`"
            )
        name = vehicle if vehicle is not None else self.scenario.vehicle or DEFAULT_VEHICLE
        self.vehicle = name if isinstance(name, Vehicle) else load_vehicle(name)
        if not isinstance(randomisation, Randomisation):
            raise TypeError(f"randomisation must be a Randomisation, got {randomisation!r}")
        self.randomisation = randomisation
        self.weights = reward or RewardWeights()
        self.kind = "path" if self.scenario.guidance is not None else "heading"
        self.control_period_s = self.scenario.control_period_s
        self.substeps = control_substeps(self.control_period_s, self.scenario.dt_s)
        duration = self.scenario.duration_s if duration_s is None else duration_s
        require_range("duration_s", duration, 0.0, self.scenario.duration_s, low_open=True)
        # as Simulation.run: samples 0 .. n-1, one step per control period between them
        self.steps_per_episode = math.floor(duration / self.control_period_s + 1e-9)
        if self.steps_per_episode < 1:
            raise InputError(f"duration_s {duration} is shorter than one control period")
        self.record = record
        self.limit_rad = self.vehicle.spec.rudder.limit_rad
        self.bounds = np.concatenate([np.full(n, b) for n, b in self.observation_layout().values()])
        self.sim: Simulation | None = None
        self._close: weakref.finalize | None = None
        self.persistent = False

    # -- episode -----------------------------------------------------------------------------
    def reset(self, rng: np.random.Generator) -> None:
        scenario, plant = episode_setup(self.scenario, self.vehicle, self.randomisation, rng)
        self.episode_scenario, self.plant = scenario, plant
        self.guidance, self._desired = desired_heading(scenario)
        # with [sensors], the navigation sensors (their columns recorded, as run_scenario's)
        self._navigation = Navigation(scenario.sensors) if scenario.sensors is not None else None
        self._measure = heading_sensor(scenario, self._navigation)
        self.close()
        sim = scenario_simulation(scenario, plant)
        self.sim = sim
        speed = scenario.speed_mps or plant.spec.nominal_speed_mps
        # MuJoCo's callback is global: a Python one left installed between calls would serve
        # (and break) every other model the process compiles, so a layer that needs Python
        # is installed for each period only. A compiled one stays (installing costs about as
        # much as the period's Python), removed by close() or when the task is collected.
        # the gains' design may compile the vehicle's model: before any callback is installed
        self._holds = sim.holds(self.control_period_s, speed, scenario.depth_m, None)
        sim.layer.install()
        self._close = weakref.finalize(self, _remove, sim.layer)
        sim.reset(math.radians(scenario.initial_heading_deg), speed, scenario.depth_m)
        self.persistent = sim.layer.native
        if not self.persistent:
            self.close()
        self._recorder = (
            Recorder(self.steps_per_episode + 1, sim.record_meta(self.control_period_s))
            if self.record else None
        )  # fmt: skip
        self.k = 0
        self.last_action = 0.0
        self.diverged = False
        self.stop_reason: str | None = None  # why Simulation.check stopped the episode
        self._read_sample()

    def begin_step(self, action: float) -> tuple[float, float]:
        """Take the normalised rudder command (1 = the rudder's limit) for this control period;
        returns the servo commands (rudder, stern plane, rad) and sets the thrust (speed and
        depth hold)."""
        asked = self.take_action(action)
        stern_cmd = self.sim.hold(self._hold_sample(), self._holds)
        self._store(asked)
        return min(max(asked, -self.limit_rad), self.limit_rad), stern_cmd

    def take_action(self, action: float) -> float:
        """begin_step's part before the holds: checks the action, keeps it for the reward and
        returns the rudder command asked (rad; the servo saturates it at the limit). The batch
        path (auvsim.envs.kernels) runs the holds itself, then the physics."""
        if self.sim is None or self.done:
            raise RuntimeError("reset the task before stepping it")
        asked = float(action) * self.limit_rad
        if not math.isfinite(asked):
            raise InputError(  # float(): a numpy scalar's repr would read np.float64(nan)
                f"rudder action at t = {self.sample.time_s:.2f} s is {float(action)}; it must "
                "be a finite number (1 = the rudder's limit)"
            )
        # beyond +-1 the servo saturates, as Simulation.run; the record keeps what was asked
        u = min(max(float(action), -1.0), 1.0)
        self._du = u - self.last_action
        self.last_action = u
        return asked

    def hold_inputs(self) -> tuple[float, float, float, float, float, float]:
        """What this sample's speed and depth holds start from (Simulation.hold's arguments):
        their integrators, then the surge speed through the water, the depth, the pitch and
        the pitch rate of what they read (the navigation sensors' view, else the truth)."""
        s, h = self._hold_sample(), self._holds
        return (h.speed_int, h.depth_int, float(s.nu_r[0]), float(s.position_ned_m[2]),
                s.pitch_rad, float(s.nu[4]))  # fmt: skip

    def hold_constants(self) -> np.ndarray:
        """The episode's speed and depth holds' constants packed for state_kernel.hold_step
        (the depth loop's own pitch set point: the task gives none)."""
        return self.sim._hold_params(self._holds)

    def set_integrators(self, speed_int: float, depth_int: float) -> None:
        """The holds' integrators after a period the batch path ran."""
        self._holds.speed_int, self._holds.depth_int = speed_int, depth_int

    def advance(self, command: float, stern_cmd: float) -> None:
        """The physics of one control period on this process's thread."""
        if self.persistent:
            self.sim.advance(command, stern_cmd, self.substeps)
        else:
            with self.sim.layer:
                self.sim.advance(command, stern_cmd, self.substeps)

    def close(self) -> None:
        """Remove the episode's layer if installed (a compiled one stays between steps)."""
        if self._close is not None:
            self._close()

    def end_step(
        self, sample: Sample | None = None, healthy: bool = True
    ) -> tuple[float, bool, bool]:
        """After the period's physics: the new sample's reward, terminated, truncated. The
        sample is read here unless given (read by the batch path, with read_sample's flag: not
        healthy asks Simulation.check, which also knows the surface)."""
        self.k += 1
        self._read_sample(sample, healthy)
        if self.diverged:
            return -self.worst_reward, True, False
        lost = self._lost
        return self.reward(), lost, self.k >= self.steps_per_episode and not lost

    @property
    def done(self) -> bool:
        return self.diverged or self.k >= self.steps_per_episode or self._lost

    @property
    def _lost(self) -> bool:
        g = self.guidance
        return g is not None and abs(g.cross_track_m) > LOST_PATH_LOOKAHEADS * g.lookahead_m

    # -- what the sample shows ---------------------------------------------------------------
    def _read_sample(self, s: Sample | None = None, healthy: bool = True) -> None:
        if s is None:
            s, healthy = self.sim.sample(), False  # check's look every sample
        if not healthy:  # or the batch kernel's flag (maybe near the surface): check decides
            try:
                self.sim.check(s)
            except SimulationDiverged as e:  # out of the water, at the bottom or diverged
                self.diverged = True
                self.stop_reason = str(e)
        self.sample = s
        # once a sample, as run_scenario: the LOS state and the noise draws advance here
        self.desired_rad = self._desired(s)
        self.measured_heading_rad, self.measured_rate_rad_s = (
            (s.heading_rad, s.nu[5]) if self._measure is None else self._measure(s)
        )

    def _hold_sample(self) -> Sample:
        """What the speed and depth holds read: the navigation sensors' view, else the truth."""
        nav = self._navigation
        return self.sample if nav is None else nav.hold_sample(self.sample)

    def _store(self, asked_rad: float) -> None:
        if self._recorder is None:
            return
        s, sim = self.sample, self.sim
        extras = {
            "desired_heading_deg": math.degrees(self.desired_rad),
            "measured_heading_deg": math.degrees(self.measured_heading_rad),
        }
        if self.guidance is not None:
            extras["cross_track_m"] = self.guidance.cross_track_m
            extras["los_integral_s"] = self.guidance.integral_s
        if self._navigation is not None:
            extras.update(self._navigation.signals())
        thrust = float(sim.data.ctrl[sim.model.actuator("thrust").id])
        self._recorder.store(self.k, self.k * self.control_period_s, s, asked_rad, thrust,
                             sim.layer, extras)  # fmt: skip

    def finish_record(self, action: float | None = None) -> Trajectory:
        """The episode's trajectory; the last sample records `action` (as Simulation.run asks
        its rudder source at the last sample without applying it), else the last command."""
        if self._recorder is None:
            raise RuntimeError("this task does not record (record=False)")
        if self.k < len(self._recorder.trajectory):
            self.sim.hold(self._hold_sample(), self._holds)  # that sample's thrust, as recorded
            self._store((self.last_action if action is None else float(action)) * self.limit_rad)
        traj = self._recorder.trajectory
        if self.k + 1 < len(traj):  # ended early: keep the samples reached
            traj.columns = {name: c[: self.k + 1] for name, c in traj.columns.items()}
        return traj

    def measurement(self) -> dict[str, float]:
        """What a heading controller reads this sample (the controller protocol's inputs), each
        a Python float (docs/envs.md; the gyro's reading is a numpy scalar until here)."""
        return {
            "desired_heading_rad": float(self.desired_rad),
            "heading_rad": float(self.measured_heading_rad),
            "yaw_rate_rad_s": float(self.measured_rate_rad_s),
            "rudder_rad": float(self.sample.rudder_rad),
        }

    def observation_layout(self) -> dict[str, tuple[int, float]]:
        """The observation's parts in order: (size, bound); each value lies in +-bound."""
        layout = {
            "heading_error": (2, 1.0),
            "yaw_rate": (1, MAX_RATE_RAD_S),
            "rudder": (2, 1.0),
            "speed": (1, MAX_SPEED_MPS),
        }
        return (
            {**layout, "cross_track": (1, LOST_PATH_LOOKAHEADS)} if self.kind == "path" else layout
        )

    def observation_vector(self) -> np.ndarray:
        """Heading error (sin, cos; measured heading), yaw rate (rad/s), rudder (actual and
        last command over the limit), speed through the water (m/s), and for paths the
        cross-track error over the lookahead, in one vector. Each is clipped to its bound
        (observation_layout) and non-finite values (a diverged state) read 0."""
        out = np.empty(len(self.bounds))
        observation_row(*self.observation_inputs(), self.bounds, out)
        return out

    def observation_inputs(self) -> tuple[float, ...]:
        """What the observation is made of (observation.observation_row's first eight arguments;
        a vector env makes all its vehicles' observations in one call from these)."""
        s, g = self.sample, self.guidance
        cross, lookahead = (0.0, 1.0) if g is None else (g.cross_track_m, g.lookahead_m)
        return (wrap_pi(self.desired_rad - self.measured_heading_rad),
                float(self.measured_rate_rad_s),
                s.rudder_rad, self.limit_rad, self.last_action, float(s.nu_r[0]), cross,
                lookahead)  # fmt: skip

    def observation(self) -> dict[str, np.ndarray]:
        """observation_vector's parts by name (observation_layout)."""
        vector, out, start = self.observation_vector(), {}, 0
        for name, (size, _) in self.observation_layout().items():
            out[name] = vector[start : start + size]
            start += size
        return out

    def reward(self) -> float:
        """The step's reward (RewardWeights) on the true heading, not the measured one."""
        w = self.weights
        e = wrap_pi(self.desired_rad - self.sample.heading_rad) / HEADING_ERROR_SCALE_RAD
        e = min(abs(e), ERROR_CLIP)
        cost = e * e + w.effort * self.last_action**2 + w.rate * self._du**2
        if self.guidance is not None:
            c = min(abs(self.guidance.cross_track_m) / self.guidance.lookahead_m, ERROR_CLIP)
            cost += w.cross_track * c * c
        return float(-cost)  # a Python float for every task: the cross-track term is numpy's

    @property
    def worst_reward(self) -> float:
        """The largest cost a step can have; a diverged step costs it."""
        w = self.weights
        worst = ERROR_CLIP**2 + w.effort + 4.0 * w.rate
        return worst + (w.cross_track * ERROR_CLIP**2 if self.kind == "path" else 0.0)
