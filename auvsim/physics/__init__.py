"""The water and its forces on the hull: coefficients, the force model of the paper's
Eqs. 1-6, currents and disturbances, frames, and the MuJoCo layer (Python and compiled
callbacks) that applies them every physics step.

May import: auvsim.errors, auvsim.jsonio, auvsim.outputs (and numpy, numba, mujoco).
"""
