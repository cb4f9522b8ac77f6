"""What the text of a video says at each frame, and the top view's scale bar.

Numbers only: drawing is auvsim.video.overlay's job.
"""

import math
from dataclasses import dataclass

import numpy as np

from auvsim.video.colors import lighter
from auvsim.video.job import RenderJob

HEADER_RGB = (0.95, 0.95, 0.95)
SPACING_RGB = (0.75, 0.75, 0.75)
SCALE_BAR_MAX_FRACTION = 0.2  # of the image width
NICE_STEPS = (5.0, 2.0, 1.0)  # scale-bar lengths are these times a power of ten metres


def angle_text(deg: float, decimals: int = 1) -> str:
    """An angle as a direction in [0, 360) degrees, rounded to decimals: -0.04 and 359.96
    read "0.0", not "360.0" (rounding can reach 360 after the wrap)."""
    text = f"{deg % 360.0:.{decimals}f}"
    return f"{0.0:.{decimals}f}" if float(text) >= 360.0 else text


@dataclass(frozen=True)
class ScaleBar:
    length_m: float
    length_px: int
    label: str


def scale_bar(metres_per_px: float, max_px: float) -> ScaleBar:
    """The longest bar of 1, 2 or 5 x 10^n metres that is at most max_px pixels long."""
    longest_m = max_px * metres_per_px
    power = 10.0 ** math.floor(math.log10(longest_m))
    # The tolerance keeps an exact fit (e.g. 10 m in 10.0 m) from being lost to rounding.
    length = next(s * power for s in NICE_STEPS if s * power <= longest_m * (1 + 1e-9))
    return ScaleBar(length, round(length / metres_per_px), f"{length:g} m")


def text_lines(job: RenderJob, k: int) -> list[tuple[str, tuple]]:
    """The lines of text of frame k, each with its colour (rgb 0-1): time, playback speed and
    current; one line per vehicle; in a comparison, how far apart the runs are drawn."""
    header = f"t {job.times_s[k]:6.1f} s"
    if job.speed != 1.0:
        header += f"  x{job.speed:g}"
    if job.current_ne_mps is not None:
        n, e = job.current_ne_mps[k]
        speed = math.hypot(n, e)
        if speed > 0.005:
            to = angle_text(math.degrees(math.atan2(e, n)))
            header += f"  current {speed:.2f} m/s to {to:>5}°"
    lines = [(header, HEADER_RGB)]
    width = max(len(t.label) for t in job.tracks)
    for track in job.tracks:
        heading = angle_text(math.degrees(track.euler_rad[k, 2]))
        desired = "  --- "
        if track.desired_heading_rad is not None and np.isfinite(track.desired_heading_rad[k]):
            desired = f"{angle_text(math.degrees(track.desired_heading_rad[k])):>5}°"
        rudder = math.degrees(track.rudder_rad[k])
        lines.append((f"{track.label:<{width}}  heading {heading:>5}°  desired {desired}  "
                      f"rudder {rudder:+5.1f}°", lighter(track.rgba, 0.35)))  # fmt: skip
    if job.spacing_m > 0:
        lines.append((f"runs drawn {job.spacing_m:.1f} m apart sideways", SPACING_RGB))
    return lines
