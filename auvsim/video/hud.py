"""What the text of a video says at each frame, and the top view's scale bar.

Numbers only: drawing is auvsim.video.overlay's job.
"""

import math
from dataclasses import dataclass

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


def header_text(t_s: float, speed: float, current_ne_mps=None, degree: str = "°") -> str:
    """The first line: time, playback speed (if not 1) and the current's speed and direction
    (if any); degree is the sign written after an angle (the live viewer's font has no °)."""
    header = f"t {t_s:6.1f} s"
    if speed != 1.0:
        header += f"  x{speed:g}"
    if current_ne_mps is not None:
        n, e = current_ne_mps
        current = math.hypot(n, e)
        if current > 0.005:
            to = angle_text(math.degrees(math.atan2(e, n)))
            header += f"  current {current:.2f} m/s to {to:>5}{degree}"
    return header


def vehicle_text(
    label: str, heading_rad: float, desired_rad: float | None, rudder_rad: float,
    degree: str = "°",
) -> str:  # fmt: skip
    """One vehicle's line: heading, desired heading (--- if none) and rudder angle; the label
    as given (padded by the caller to line up several)."""
    heading = angle_text(math.degrees(heading_rad))
    desired = "  --- "
    if desired_rad is not None and math.isfinite(desired_rad):
        desired = f"{angle_text(math.degrees(desired_rad)):>5}{degree}"
    rudder = math.degrees(rudder_rad)
    return (f"{label}  heading {heading:>5}{degree}  desired {desired}  "
            f"rudder {rudder:+5.1f}{degree}")  # fmt: skip


def text_lines(job: RenderJob, k: int) -> list[tuple[str, tuple]]:
    """The lines of text of frame k, each with its colour (rgb 0-1): time, playback speed and
    current; one line per vehicle; in a comparison, how far apart the runs are drawn."""
    current = job.current_ne_mps[k] if job.current_ne_mps is not None else None
    lines = [(header_text(job.times_s[k], job.speed, current), HEADER_RGB)]
    width = max(len(t.label) for t in job.tracks)
    for track in job.tracks:
        desired = None if track.desired_heading_rad is None else track.desired_heading_rad[k]
        text = vehicle_text(f"{track.label:<{width}}", track.euler_rad[k, 2], desired,
                            track.rudder_rad[k])  # fmt: skip
        lines.append((text, lighter(track.rgba, 0.35)))
    if job.spacing_m > 0:
        lines.append((f"runs drawn {job.spacing_m:.1f} m apart sideways", SPACING_RGB))
    return lines
