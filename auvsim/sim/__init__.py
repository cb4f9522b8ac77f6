"""The stepping loop: a vehicle in MuJoCo with its hydrodynamic layer, the speed and depth
autopilots, what the sensors report each control sample, and the recorded trajectory.

May import: auvsim.vehicles, auvsim.physics and the base modules.
"""
