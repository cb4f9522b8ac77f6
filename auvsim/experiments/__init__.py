"""The paper's experiments and beyond: scenarios, guidance (references, LOS), the heading
autopilot that closes the loop with a controller, metrics, tuning, robustness, the paper's
report and its figures.

May import: controllers, auvsim.video, auvsim.sim, auvsim.vehicles, auvsim.physics and the base
modules.
"""
