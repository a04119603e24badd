"""The settings of the controlled resonant flapping (CRF) servo, :class:`ResonantServo`, in a
module of their own (no xarray, no numba): the ``[flapping]`` section of a CRF configuration
reads its defaults; the servo itself runs in :mod:`flexwing.resonance`."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .validation import is_finite_number

#: The ways the servo sets the frequency: it stays, or a phase-locked loop follows the resonance.
TRACKING = ("none", "phase")


@dataclass(frozen=True)
class ResonantServo:
    """Settings of the CRF servo (SI units, angles in degrees).

    ``target_tip_amplitude`` [m]: half the peak-to-peak of the tip height to reach and hold.
    ``max_amplitude_deg``: the largest input amplitude; ``max_change_deg`` the largest change
    per cycle (default a quarter of the largest amplitude). ``frequency_tracking``: ``"none"``
    (the frequency stays) or ``"phase"``. ``damping_ratio``: the envelope model's ratio (None: the first bending
    mode's, from :func:`flexwing.modal.damped_modes`).
    """

    target_tip_amplitude: float
    max_amplitude_deg: float = 5.0
    max_change_deg: float | None = None
    frequency_tracking: str = "none"
    damping_ratio: float | None = None
    deadbeat: float = 0.2
    phase_gain: float = 0.2
    max_frequency_change: float = 0.01
    frequency_range: float = 0.2

    def __post_init__(self) -> None:
        def positive(name, lo=0.0, hi=math.inf, closed=False):
            v = getattr(self, name)
            ok = is_finite_number(v) and (lo <= v if closed else lo < v) and v <= hi
            if not ok:
                raise ValueError(f"servo.{name} = {v!r}: must be a finite number in "
                                 f"{'[' if closed else '('}{lo}, {hi}]")

        positive("target_tip_amplitude")
        positive("max_amplitude_deg", hi=45.0)
        if self.max_change_deg is not None:
            positive("max_change_deg", hi=self.max_amplitude_deg)
        if self.damping_ratio is not None:
            positive("damping_ratio", hi=0.5)
        positive("deadbeat", hi=1.0, closed=True)
        positive("phase_gain", hi=5.0, closed=True)
        positive("max_frequency_change", hi=0.2)
        positive("frequency_range", hi=0.9)
        if self.frequency_tracking not in TRACKING:
            raise ValueError(f"servo.frequency_tracking = {self.frequency_tracking!r}: allowed "
                             f"{', '.join(TRACKING)}")

    @property
    def change_deg(self) -> float:
        return self.max_amplitude_deg / 4 if self.max_change_deg is None else self.max_change_deg
