"""The box of coefficient factors that robustness (its corners) and compare (a Latin hypercube
inside it) put on the plant: light, so the CLI's help can state it without loading a model.

Each factor scales the design vehicle's coefficients in the simulated plant: the rudder's
effectiveness (Y_uudr and N_uudr together), the yaw damping N_ur and the sway-yaw moment N_uv
(Munk moment included). Why these ranges: docs/experiments.md (robustness).
"""

RUDDER_FACTORS = (0.7, 1.3)
YAW_DAMPING_FACTORS = (0.7, 1.3)
MUNK_FACTORS = (0.8, 1.2)


def box_text() -> str:
    """The box in words, for help texts and reports."""
    return (
        f"rudder effectiveness (Y_uudr, N_uudr) x{RUDDER_FACTORS[0]:g}-{RUDDER_FACTORS[1]:g}, "
        f"yaw damping N_ur x{YAW_DAMPING_FACTORS[0]:g}-{YAW_DAMPING_FACTORS[1]:g}, "
        f"sway-yaw moment N_uv x{MUNK_FACTORS[0]:g}-{MUNK_FACTORS[1]:g}"
    )
