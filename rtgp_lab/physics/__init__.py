"""Physics (notes: "Physics simulation"): integrators and where they fail.

    integrate(accel, x0, v0, h, steps, method)   x″ = a(x, x′, t) by one of six methods
                                                  (integrators.py); unpacks as (x, v)
    largest_stable_step(method, omega, zeta)     bisection on the damped spring
    amplification(method, h, omega, zeta)        measured one-step |λ| (stability.py)
    ParticleSystem(mass, terms)                  point masses under Gravity, LinearDrag,
                                                  QuadraticDrag, Springs (forces.py)
    PhysicsWorld(bodies, terms, joints, settings) rigid bodies (rigid.py) under force and
                                                  torque terms, joints (joints.py) solved by
                                                  sequential impulses or relaxation, traced
                                                  (world.py, record.py); built-in worlds in
                                                  worlds.py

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
from rtgp_lab.physics.joints import JOINT_KINDS, Joint, cone, distance, hinge, point, slider
from rtgp_lab.physics.record import PhysicsTrace
from rtgp_lab.physics.rigid import (
    BodyForce,
    Drag,
    RigidBody,
    Torque,
    UniformGravity,
    box,
    particle,
    sphere,
)
from rtgp_lab.physics.rigid import Springs as BodySprings
from rtgp_lab.physics.stability import (
    STABILITY_LIMIT,
    amplification,
    is_stable,
    largest_stable_step,
    one_step_matrix,
    spectral_radius,
)
from rtgp_lab.physics.tolerances import TOLERANCES, PhysicsTolerances
from rtgp_lab.physics.world import SOLVERS, PhysicsSettings, PhysicsWorld, replay

__all__ = [
    "ANCHOR",
    "EVALUATIONS_PER_STEP",
    "JOINT_KINDS",
    "METHODS",
    "ORDER",
    "SOLVERS",
    "STABILITY_LIMIT",
    "TOLERANCES",
    "BodyForce",
    "BodySprings",
    "Diverged",
    "Drag",
    "ForceTerm",
    "Gravity",
    "Joint",
    "LinearDrag",
    "Method",
    "ParticleSystem",
    "PhysicsSettings",
    "PhysicsTolerances",
    "PhysicsTrace",
    "PhysicsWorld",
    "QuadraticDrag",
    "RigidBody",
    "Springs",
    "Torque",
    "Trajectory",
    "UniformGravity",
    "amplification",
    "box",
    "cone",
    "distance",
    "evaluations",
    "hinge",
    "integrate",
    "is_stable",
    "largest_stable_step",
    "one_step_matrix",
    "particle",
    "point",
    "replay",
    "slider",
    "spectral_radius",
    "sphere",
]
