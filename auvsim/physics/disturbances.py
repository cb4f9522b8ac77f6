"""Environmental disturbances beyond currents: a wave-induced yaw moment and heading noise.

The lake trials ran in "sea condition grade 3". The paper gives no disturbance model, so this
is a stated stand-in: a yaw moment that is a sum of sinusoids whose amplitudes follow a
Pierson-Moskowitz spectrum shape with the given peak period, with seeded random phases, scaled
to a stated standard deviation; and white Gaussian noise on the measured heading. It is not a
wave-load model of any particular hull.
"""

import math
from dataclasses import dataclass

import numpy as np

from auvsim.errors import require_range

# Allowed ranges, shared with the scenario validator (auvsim/experiments/scenarios.py).
PEAK_PERIOD_RANGE_S = (0.5, 60.0)  # wind sea to long swell
COMPONENTS_RANGE = (1, 1000)


@dataclass(frozen=True)
class WaveYawMoment:
    std_nm: float
    peak_period_s: float
    components: int = 30
    seed: int = 0

    def __post_init__(self) -> None:
        require_range("wave yaw moment std_nm", self.std_nm, 0.0, None, unit="N m")
        require_range("wave peak_period_s", self.peak_period_s, *PEAK_PERIOD_RANGE_S, unit="s")
        require_range("wave components", self.components, *COMPONENTS_RANGE)

    def sampler(self) -> "WaveSampler":
        return WaveSampler(self)


class WaveSampler:
    """N(t) = sum a_i sin(w_i t + phi_i); fills a body-frame (FRD) wrench's yaw component.

    A layer given a WaveSampler as its disturbance evaluates `rows` in its compiled kernel
    (`layer_kernel.apply_layer`), so the compiled callback serves it; `yaw_moment` is the
    same sum in numpy (the reference the kernel is tested against)."""

    def __init__(self, spec: WaveYawMoment):
        rng = np.random.default_rng(spec.seed)
        wp = 2.0 * math.pi / spec.peak_period_s
        w = np.linspace(0.5 * wp, 3.0 * wp, spec.components)
        # Pierson-Moskowitz shape S(w) ~ w^-5 exp(-1.25 (wp/w)^4)
        s = w**-5 * np.exp(-1.25 * (wp / w) ** 4)
        a = np.sqrt(s / s.sum())  # sum a_i^2 / 2 = 1/2 -> std 1/sqrt(2), rescaled below
        self.amplitudes = a * spec.std_nm * math.sqrt(2.0)
        self.frequencies = w
        self.phases = rng.uniform(0.0, 2.0 * math.pi, spec.components)
        # (n, 3) contiguous rows amplitude, angular frequency, phase: the kernel's input
        self.rows = np.ascontiguousarray(
            np.column_stack([self.amplitudes, self.frequencies, self.phases])
        )

    def yaw_moment(self, t: float) -> float:
        return float(np.dot(self.amplitudes, np.sin(self.frequencies * t + self.phases)))

    def __call__(self, t: float, wrench_frd: np.ndarray) -> None:
        wrench_frd[5] = self.yaw_moment(t)
