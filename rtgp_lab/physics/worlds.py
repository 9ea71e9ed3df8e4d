"""Built-in physics worlds: ``make_world(name, settings)`` and their default frames.

pendulum   three boxes hung from the world by point joints (a pendulum of joints)
chain      12 particles on distance joints from a fixed point; ``mass_ratio`` makes the
           last one that many times heavier (Solver2D's hard chain: 1:100)
cloth      a 10 × 10 spring-mass cloth (structural and shear springs), two corners
           pinned by point joints
ragdoll    11 boxes: point joints with cone (swing) limits at the neck, shoulders and
           hips, hinges at the elbows and knees; hung by the head, kicked sideways
tumble     one box spun near its intermediate axis, no forces: the tennis-racket flip
           (angular momentum constant, ω not)
hinge      a door on a hinge and a block on a slider, under gravity and a torque
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, field

from rtgp_lab.physics.joints import Joint, cone, distance, hinge, point, slider
from rtgp_lab.physics.rigid import (
    BodyForce,
    Drag,
    RigidBody,
    Springs,
    Torque,
    UniformGravity,
    box,
    particle,
)
from rtgp_lab.physics.world import PhysicsSettings, PhysicsWorld

Parts = tuple[list[RigidBody], list[BodyForce], list[Joint]]


def pendulum_parts(links: int = 3, length: float = 0.6) -> Parts:
    bodies = [
        box(f"link {i}", 1.0, (0.05, length / 2, 0.05),
            (length * (i + 0.5), 1.5, 0.0),
            orientation=(math.cos(math.pi / 4), 0.0, 0.0, -math.sin(math.pi / 4)))
        for i in range(links)
    ]  # fmt: skip
    top, bottom = (0.0, -length / 2, 0.0), (0.0, length / 2, 0.0)
    joints = [point(0, -1, top, (0.0, 1.5, 0.0), name="pivot")]
    joints += [point(i + 1, i, top, bottom, name=f"elbow {i}")
               for i in range(links - 1)]  # fmt: skip
    return bodies, [UniformGravity()], joints


def chain_parts(links: int = 12, spacing: float = 0.25, mass_ratio: float = 1.0) -> Parts:
    bodies = [
        particle(f"bead {i}", mass_ratio if i == links - 1 else 1.0,
                 (spacing * (i + 1), 2.0, 0.0))
        for i in range(links)
    ]  # fmt: skip
    joints = [distance(0, -1, spacing, local_b=(0.0, 2.0, 0.0), name="pin")]
    joints += [distance(i + 1, i, spacing, name=f"rod {i}") for i in range(links - 1)]
    return bodies, [UniformGravity()], joints


def cloth_parts(size: int = 10, spacing: float = 0.15, stiffness: float = 400.0,
                damping: float = 0.5) -> Parts:  # fmt: skip
    def idx(i: int, j: int) -> int:
        return i * size + j

    bodies = [particle(f"p{i},{j}", 0.05, (spacing * j, 2.0, spacing * i), radius=0.02)
              for i in range(size) for j in range(size)]  # fmt: skip
    ends, rests = [], []
    diag = spacing * math.sqrt(2.0)
    for i in range(size):
        for j in range(size):
            for di, dj, rest in ((0, 1, spacing), (1, 0, spacing), (1, 1, diag), (1, -1, diag)):
                if 0 <= i + di < size and 0 <= j + dj < size:
                    ends.append((idx(i, j), idx(i + di, j + dj)))
                    rests.append(rest)
    terms: list[BodyForce] = [UniformGravity(), Springs.of(ends, rests, stiffness, damping),
                              Drag(0.01)]  # fmt: skip
    joints = [
        point(idx(0, 0), -1, (0, 0, 0), bodies[idx(0, 0)].position, name="pin left"),
        point(idx(0, size - 1), -1, (0, 0, 0), bodies[idx(0, size - 1)].position,
              name="pin right"),
    ]  # fmt: skip
    return bodies, terms, joints


def ragdoll_parts() -> Parts:
    """Boxes in a T-pose standing on y; the head's top is fixed to the world."""
    b: list[RigidBody] = []

    def add(name: str, mass: float, half: tuple[float, float, float],
            centre: tuple[float, float, float]) -> int:  # fmt: skip
        b.append(box(name, mass, half, centre, velocity=(1.5, 0.0, 0.5)))
        return len(b) - 1

    head = add("head", 4.0, (0.1, 0.12, 0.1), (0.0, 1.70, 0.0))
    torso = add("torso", 20.0, (0.18, 0.28, 0.1), (0.0, 1.30, 0.0))
    pelvis = add("pelvis", 10.0, (0.16, 0.1, 0.1), (0.0, 0.92, 0.0))
    joints: list[Joint] = [point(head, -1, (0.0, 0.12, 0.0), (0.0, 1.82, 0.0), name="hook")]
    joints += [point(head, torso, (0.0, -0.12, 0.0), (0.0, 0.28, 0.0), name="neck"),
               cone(torso, head, (0, 1, 0), (0, 1, 0), math.radians(35), name="neck cone"),
               point(torso, pelvis, (0.0, -0.28, 0.0), (0.0, 0.1, 0.0), name="waist"),
               cone(pelvis, torso, (0, 1, 0), (0, 1, 0), math.radians(25),
                    name="waist cone")]  # fmt: skip
    for side, sx in (("left", -1.0), ("right", 1.0)):
        upper = add(f"{side} upper arm", 2.5, (0.14, 0.045, 0.045), (sx * 0.34, 1.52, 0.0))
        lower = add(f"{side} forearm", 1.5, (0.13, 0.04, 0.04), (sx * 0.61, 1.52, 0.0))
        thigh = add(f"{side} thigh", 7.0, (0.065, 0.21, 0.065), (sx * 0.09, 0.61, 0.0))
        shin = add(f"{side} shin", 4.0, (0.055, 0.2, 0.055), (sx * 0.09, 0.20, 0.0))
        joints += [
            point(torso, upper, (sx * 0.2, 0.22, 0.0), (-sx * 0.14, 0.0, 0.0),
                  name=f"{side} shoulder"),
            cone(torso, upper, (sx, 0, 0), (sx, 0, 0), math.radians(70),
                 name=f"{side} shoulder cone"),
            hinge(upper, lower, (sx * 0.14, 0.0, 0.0), (-sx * 0.13, 0.0, 0.0), (0, 0, 1),
                  (0, 0, 1), name=f"{side} elbow"),
            point(pelvis, thigh, (sx * 0.09, -0.1, 0.0), (0.0, 0.21, 0.0), name=f"{side} hip"),
            cone(pelvis, thigh, (0, -1, 0), (0, -1, 0), math.radians(60), name=f"{side} hip cone"),
            hinge(thigh, shin, (0.0, -0.21, 0.0), (0.0, 0.2, 0.0), (1, 0, 0), (1, 0, 0),
                  name=f"{side} knee"),
        ]  # fmt: skip
    return b, [UniformGravity(), Drag(0.05, 0.02)], joints


def ground() -> RigidBody:
    return box("ground", math.inf, (6.0, 0.5, 2.0), (0.0, -0.5, 0.0))


def pyramid_parts(base: int = 6, half: float = 0.25, gap: float = 0.002) -> Parts:
    """Rows of base, base − 1, …, 2 boxes (20 for base 6), each row on the gaps of the one
    below, a hair apart so that they settle into contact."""
    bodies = [ground()]
    for row in range(base - 1):
        count = base - row
        for k in range(count):
            x = (k - (count - 1) / 2) * (2 * half + gap)
            y = half + row * (2 * half + gap) + gap
            bodies.append(box(f"box {row}.{k}", 1.0, (half, half, half), (x, y, 0.0)))
    return bodies, [UniformGravity()], []


def stack_parts(height: int = 10, half: float = 0.25, gap: float = 0.002) -> Parts:
    """A tower of ``height`` boxes, a hair apart."""
    bodies = [ground()]
    bodies += [box(f"box {k}", 1.0, (half, half, half), (0.0, half + k * (2 * half + gap) + gap,
                                                         0.0)) for k in range(height)]  # fmt: skip
    return bodies, [UniformGravity()], []


def tumble_parts() -> Parts:
    body = box("racket", 1.0, (0.4, 0.2, 0.05), (0.0, 1.0, 0.0), omega=(0.02, 4.0, 0.0))
    return [body], [], []


def hinge_parts() -> Parts:
    frame = box("frame", math.inf, (0.05, 0.5, 0.05), (0.0, 1.0, 0.0))
    door = box("door", 5.0, (0.4, 0.5, 0.02), (0.45, 1.0, 0.0))
    rail = box("rail", math.inf, (1.0, 0.02, 0.02), (0.0, 0.3, 0.5))
    block = box("block", 1.0, (0.1, 0.1, 0.1), (0.0, 0.3, 0.5), velocity=(1.0, 0.0, 0.0))
    joints = [
        hinge(1, 0, (-0.45, 0.0, 0.0), (0.0, 0.0, 0.0), (0, 1, 0), (0, 1, 0), name="hinge"),
        slider(3, 2, (0.0, 0.0, 0.0), (0.0, 0.0, 0.0), (1, 0, 0), name="slider"),
    ]
    terms: list[BodyForce] = [UniformGravity(), Torque(1, (0.0, 2.0, 0.0), name="push"),
                              Drag(0.0, 0.5)]  # fmt: skip
    return [frame, door, rail, block], terms, joints


@dataclass(frozen=True)
class BuiltinWorld:
    """A world's parts and the frames it runs by default."""

    name: str
    summary: str
    parts: Callable[[], Parts]
    steps: int
    dt: float
    settings: PhysicsSettings = field(default_factory=PhysicsSettings)


WORLDS: dict[str, BuiltinWorld] = {
    w.name: w
    for w in (
        BuiltinWorld("pendulum", "three boxes on point joints, hung from the world",
                     pendulum_parts, 240, 1 / 120),
        BuiltinWorld("chain", "12 beads on distance joints from a fixed point",
                     chain_parts, 240, 1 / 60),
        BuiltinWorld("cloth", "10 × 10 spring-mass cloth pinned at two corners",
                     cloth_parts, 180, 1 / 240, PhysicsSettings(method="euler_cromer")),
        BuiltinWorld("ragdoll", "11 boxes: cones and hinges, hung by the head",
                     ragdoll_parts, 180, 1 / 120, PhysicsSettings(iterations=20)),
        BuiltinWorld("pyramid", "20 boxes in rows of 6 to 2 on the ground (contacts)",
                     pyramid_parts, 120, 1 / 60, PhysicsSettings(contacts=True)),
        BuiltinWorld("stack", "a tower of 10 boxes on the ground (contacts)",
                     stack_parts, 120, 1 / 60, PhysicsSettings(contacts=True)),
        BuiltinWorld("tumble", "a box spun near its intermediate axis (no forces)",
                     tumble_parts, 600, 1 / 120, PhysicsSettings(method="rk4")),
        BuiltinWorld("hinge", "a door on a hinge pushed by a torque, a block on a slider",
                     hinge_parts, 240, 1 / 120),
    )
}  # fmt: skip


def make_world(name: str, settings: PhysicsSettings | None = None) -> PhysicsWorld:
    """The built-in world ``name`` (its own settings unless given)."""
    if name not in WORLDS:
        raise ValueError(f"world {name!r}: expected one of {', '.join(WORLDS)}")
    spec = WORLDS[name]
    bodies, terms, joints = spec.parts()
    return PhysicsWorld(bodies, terms, joints, settings or spec.settings, name)


def simulate(world: PhysicsWorld, steps: int, dt: float) -> PhysicsWorld:
    for _ in range(steps):
        world.step(dt)
    return world


__all__ = ["WORLDS", "BuiltinWorld", "make_world", "simulate"]
