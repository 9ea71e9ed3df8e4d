"""Physics (notes: "Physics simulation"): integrators and where they fail.

    integrate(accel, x0, v0, h, steps, method)   x″ = a(x, x′, t) by one of six methods
                                                  (integrators.py); unpacks as (x, v)
    largest_stable_step(method, omega, zeta)     bisection on the damped spring
    amplification(method, h, omega, zeta)        measured one-step |λ| (stability.py)
    ParticleSystem(mass, terms)                  point masses under Gravity, LinearDrag,
                                                  QuadraticDrag, Springs (forces.py)

Arrows point down: physics uses geometry and trace, never the pipeline or the TUI.
"""

from rtgp_lab.physics.forces import (
    ANCHOR,
    ForceTerm,
    Gravity,
    LinearDrag,
    ParticleSystem,
    QuadraticDrag,
    Springs,
)
from rtgp_lab.physics.integrators import (
    EVALUATIONS_PER_STEP,
    METHODS,
    ORDER,
    Diverged,
    Method,
    Trajectory,
    evaluations,
    integrate,
)
from rtgp_lab.physics.stability import (
    STABILITY_LIMIT,
    amplification,
    is_stable,
    largest_stable_step,
    one_step_matrix,
    spectral_radius,
)
from rtgp_lab.physics.tolerances import TOLERANCES, PhysicsTolerances

__all__ = [
    "ANCHOR",
    "EVALUATIONS_PER_STEP",
    "METHODS",
    "ORDER",
    "STABILITY_LIMIT",
    "TOLERANCES",
    "Diverged",
    "ForceTerm",
    "Gravity",
    "LinearDrag",
    "Method",
    "ParticleSystem",
    "PhysicsTolerances",
    "QuadraticDrag",
    "Springs",
    "Trajectory",
    "amplification",
    "evaluations",
    "integrate",
    "is_stable",
    "largest_stable_step",
    "one_step_matrix",
    "spectral_radius",
]
