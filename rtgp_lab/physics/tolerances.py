"""The one tolerance record of the physics package.

Every threshold that decides a branch of the physics code (stable or not, a direction or
none) lives here, named, with the reason for its value.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class PhysicsTolerances:
    """Thresholds used by ``rtgp_lab.physics``.

    Attributes:
        stable_margin: a one-step amplification |λ| ≤ 1 + stable_margin counts as stable.
            The measured |λ| of a method that conserves energy exactly (Euler-Cromer and
            Verlet below their limit: |λ|² = det M = 1) comes out within a few ulps of 1
            (ε = 2.2e-16), so the margin is 8 ε. A method that gains energy at every step
            then reads as unstable from the smallest step on: explicit Euler
            (|λ| − 1 ≈ y²/2) above y ≈ 6e-8, Euler-Richardson (|λ| − 1 ≈ y⁴/8) above
            y ≈ 4e-4, both 0 to three digits, as the theory says.
        zero_length: a spring whose two ends are closer than this (metres) has no
            direction; its force then acts along +x (a documented default, not physics).
            Scenes are metre-scale, so 1e-12 m is pure round-off.
    """

    stable_margin: float = 8 * 2.220446049250313e-16
    zero_length: float = 1e-12


TOLERANCES = PhysicsTolerances()
