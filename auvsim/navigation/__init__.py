"""Navigation sensors between the vehicle and the controllers: an AHRS, a gyro, a depth
sensor, a DVL and a GNSS receiver, each sampling the simulator's truth at its own rate with
its own noise, bias and latency (held between samples, seeded), and dead reckoning from the
AHRS and the DVL with its drift against the truth (docs/navigation.md).

May import: auvsim.sim, auvsim.vehicles, auvsim.physics and the base modules.
"""
