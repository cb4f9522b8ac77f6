"""The interactive viewer (`auvsim view`): a scenario run live in MuJoCo's window, paced to
real time, with keys that change the desired heading and depth, and the videos' text.

May import: auvsim.experiments, auvsim.video, auvsim.sim, auvsim.vehicles, auvsim.physics and the
base modules.
"""
