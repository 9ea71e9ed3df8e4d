"""How a collision world steps: ``WorldSettings``, kept in a trace's metadata. The world
(``world.py``) and its trace (``record.py``) both read it; it imports neither."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from rtgp_lab.collision.broad import METHODS, BroadPhaseMethod
from rtgp_lab.collision.response import ResponseSettings


@dataclass(frozen=True)
class WorldSettings:
    """How the world steps.

    Attributes:
        gravity: (3,) m/s², the world is y-up (default (0, −9.81, 0)).
        broad_phase: "brute", "sap" or "grid".
        sap_axis: sweep axis for "sap" (None: the axis of largest variance each step).
        cell_size: cell edge for "grid" (None: the largest box edge).
        response: impulse solver and positional correction settings.
        record: keep every step's tables in ``World.trace``.
    """

    gravity: tuple[float, float, float] = (0.0, -9.81, 0.0)
    broad_phase: BroadPhaseMethod = "sap"
    sap_axis: int | None = None
    cell_size: float | None = None
    response: ResponseSettings = field(default_factory=ResponseSettings)
    record: bool = True

    @classmethod
    def from_dict(cls, d: Mapping[str, Any]) -> WorldSettings:
        """The settings ``dataclasses.asdict`` wrote (trace metadata); ValueError if bad."""
        known = {f.name for f in fields(cls)}
        unknown = set(d) - known
        if unknown:
            raise ValueError(f"settings: unknown keys {sorted(unknown)}")
        values = dict(d)
        if "gravity" in values:
            gravity = tuple(float(g) for g in values["gravity"])
            if len(gravity) != 3:
                raise ValueError(f"settings: gravity must have 3 components, got {gravity}")
            values["gravity"] = gravity
        if "broad_phase" in values and values["broad_phase"] not in METHODS:
            raise ValueError(
                f"settings: broad_phase must be one of {', '.join(METHODS)}, "
                f"got {values['broad_phase']!r}"
            )
        if "response" in values:
            values["response"] = ResponseSettings(**values["response"])
        return cls(**values)

    def restitution_threshold(self, dt: float) -> float:
        """The approach speed (m/s) below which a step of ``dt`` gives e = 0: the response's
        threshold, raised to 2 |g| dt (a body resting on another approaches it at |g| dt
        every step, gravity having just been applied: that is no impact to bounce from)."""
        resting = 2.0 * float(np.linalg.norm(self.gravity)) * dt
        return max(self.response.restitution_threshold, resting)
