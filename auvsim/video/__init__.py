"""Video of recorded trajectories: the underwater scene, cameras and overlay, off-screen GL
backends (EGL, OSMesa) and MP4 encoding. Replays records; never simulates.

May import: auvsim.sim, auvsim.vehicles, auvsim.physics and the base modules.
"""
