"""A scenario's run one control period at a time, as `auvsim run` makes it, with set points
that the viewer's keys change.

Each control period is the run's (auvsim.sim.simulation.Simulation.run): sample, check, the
heading autopilot (the scenario's controller, desired-heading source and heading sensor, from
auvsim.experiments.runner), the speed and depth holds (`Simulation.hold`), then the physics
with the servos slewing (`Simulation.servo_schedule`, one `mj_step` at a time so that the
window can be drawn between physics steps). Left alone, it is the same run:
tests/test_viewer.py compares it with `run_scenario` sample by sample.
"""

import math
from collections.abc import Callable
from dataclasses import replace

import mujoco

from auvsim.errors import InputError
from auvsim.experiments.autopilot import HeadingAutopilot
from auvsim.experiments.runner import (
    desired_heading,
    heading_sensor,
    make_controller,
    scenario_simulation,
)
from auvsim.experiments.scenarios import Scenario
from auvsim.physics.frames import wrap_pi
from auvsim.sim.sample import Sample
from auvsim.sim.simulation import MAX_DEPTH_M, MIN_DEPTH_M, control_substeps
from auvsim.vehicles.vehicle import Vehicle

HEADING_STEP_DEG = 10.0  # one key press
DEPTH_STEP_M = 1.0


class LiveRun:
    """One scenario with one named controller on one vehicle, stepped a control period at a
    time. `start()` (the layer installed) begins or restarts it."""

    def __init__(self, scenario: Scenario, controller: str, vehicle: Vehicle):
        if not isinstance(scenario, Scenario):
            raise TypeError(f"scenario must be a Scenario (load_scenario), got {scenario!r}")
        self.scenario, self.controller_name, self.vehicle = scenario, controller, vehicle
        make_controller(controller, vehicle, scenario.control_period_s)  # refuses a bad name now
        self.sim = scenario_simulation(scenario, vehicle)
        self.speed_mps = scenario.speed_mps or vehicle.spec.nominal_speed_mps
        self.substeps = control_substeps(scenario.control_period_s, scenario.dt_s)
        # before the layer goes in, as in Simulation.run: the gains' design may compile a model
        self._fresh_holds = self.sim.holds(
            scenario.control_period_s, self.speed_mps, scenario.depth_m, None
        )
        limit = vehicle.spec.rudder.limit_rad
        self._limit = limit
        self._act = [self.sim.model.actuator(n).id for n in ("rudder_servo", "stern_plane_servo")]
        self.sample: Sample | None = None

    def start(self) -> None:
        """The run from its start: the scenario's state, a fresh controller, guidance, sensor
        (its noise seeded again) and holds, and no manual set point."""
        sc = self.scenario
        self.controller = make_controller(
            self.controller_name, self.vehicle, sc.control_period_s, None, sc.tuning_profile
        )
        self.guidance, self._scenario_desired = desired_heading(sc)
        self.autopilot = HeadingAutopilot(self.controller, self._desired, heading_sensor(sc))
        self.holds = replace(self._fresh_holds)
        self.manual_heading_rad: float | None = None
        self.desired_rad = math.nan  # the last desired heading given to the controller
        self.rudder_cmd_rad = 0.0
        self.sim.reset(math.radians(sc.initial_heading_deg), self.speed_mps, sc.depth_m)
        self.sample = self.sim.sample()

    def _desired(self, s: Sample) -> float:
        # The scenario's source runs every sample even when a key has taken over, so that its
        # state (LOS leg, integral) stays that of the run.
        scenario_value = self._scenario_desired(s)
        value = scenario_value if self.manual_heading_rad is None else self.manual_heading_rad
        self.desired_rad = value
        return value

    # -- keys --------------------------------------------------------------------------------
    def turn(self, steps: int) -> None:
        """Desired heading +steps x HEADING_STEP_DEG (clockwise, to starboard), from the one
        in force; from then on the desired heading is held there instead of the scenario's."""
        base = self.desired_rad if math.isfinite(self.desired_rad) else self.sample.heading_rad
        if self.manual_heading_rad is not None:
            base = self.manual_heading_rad
        self.manual_heading_rad = wrap_pi(base + steps * math.radians(HEADING_STEP_DEG))

    def dive(self, steps: int) -> None:
        """Depth set point +steps x DEPTH_STEP_M (down); refused outside the simulation's
        depth range."""
        depth = self.holds.depth_m + steps * DEPTH_STEP_M
        if not MIN_DEPTH_M <= depth <= MAX_DEPTH_M:
            raise InputError(
                f"depth set point must be in [{MIN_DEPTH_M:g}, {MAX_DEPTH_M:g}] m, got {depth:g} m"
            )
        self.holds.depth_m = depth

    # -- stepping ----------------------------------------------------------------------------
    def step(self, after_physics_step: Callable[[], bool] | None = None) -> Sample:
        """One control period from the current sample; after_physics_step is called after
        each physics step (the viewer draws there), and a true return ends the period there
        (the run was restarted). Returns the next sample."""
        sim, s = self.sim, self.sample
        sim.check(s)
        asked = self.autopilot(s)
        self.rudder_cmd_rad = asked
        command = min(max(asked, -self._limit), self._limit)  # the servo saturates
        stern = sim.hold(s, self.holds)
        schedule = sim.servo_schedule(command, stern, self.substeps)
        ctrl, (ir, isp) = sim.data.ctrl, self._act
        for rudder, stern_plane in schedule.tolist():
            ctrl[ir], ctrl[isp] = rudder, stern_plane
            mujoco.mj_step(sim.model, sim.data)
            # a hull out of the water or at the bottom: the next step's check stops the run
            # with this physics step's state (Simulation.advance's look)
            if sim.stop_reached() or (after_physics_step is not None and after_physics_step()):
                break
        self.sample = sim.sample()
        return self.sample
