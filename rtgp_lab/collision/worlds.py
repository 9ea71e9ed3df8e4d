"""Built-in collision worlds: small scenes that each show something of the chapter.

    chain    eleven bodies placed so that every outcome of broad → mid → narrow phase shows at
             the first step (lesson 09, part 1): AABBs apart, spheres apart, OBBs apart, a
             gap only the exact test finds, box, sphere and mesh contacts, a static pair
    pile     thirty boxes, balls and two mesh rocks dropped in layers into a bin of static
             walls: impacts all along the timeline, then a pile that friction brings to rest
             (and static pairs)
    bounce   one ball of restitution e = 0.8 dropped from 1 m: its impulses and the
             bounce heights h = e² H of the notes

    world = make_world("pile", WorldSettings(broad_phase="grid"))
    simulate(world, WORLDS["pile"].steps, WORLDS["pile"].dt)   # world.trace holds it all

Each world is rebuilt from scratch by its function (no state is kept between calls), so two
calls give the same bodies bit for bit.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import trimesh

from rtgp_lab.collision.bodies import DEFAULT_FRICTION, Body, box_body, mesh_body, sphere_body
from rtgp_lab.collision.world import World, WorldSettings
from rtgp_lab.geometry import quat_from_axis_angle

INF = math.inf
#: progress(message, done, total), called while a world is stepped.
Progress = Callable[[str, int, int], None]


def ground(restitution: float = 1.0, friction: float = DEFAULT_FRICTION) -> Body:
    """A static 12 m × 1 m × 12 m slab whose top face is y = 0."""
    return box_body([6, 0.5, 6], INF, [0, -0.5, 0], restitution=restitution, friction=friction,
                    name="ground")  # fmt: skip


def chain_bodies() -> list[Body]:
    """Eleven bodies, each placed to show one outcome of the chain at the first step."""
    plank_q = quat_from_axis_angle([0, 1, 0], math.pi / 4)
    normal = np.array([1.0, 0.0, 1.0]) / math.sqrt(2.0)  # the planks' z axis, turned 45° about y
    rock = trimesh.creation.icosphere(subdivisions=1, radius=1.0)
    rock.apply_scale([0.4, 0.25, 0.3])
    return [
        ground(),
        # A crate sunk 2 cm into the ground, a ball sunk 1 cm into the crate: contacts.
        box_body([0.3, 0.3, 0.3], 1.0, [0, 0.28, 0], name="crate"),
        sphere_body(0.25, 1.0, [0.05, 0.82, 0], name="ball"),
        # Two balls whose AABBs overlap but whose bounding spheres do not (diagonal).
        sphere_body(0.3, 1.0, [2.0, 0.35, 2.0], name="ball-a"),
        sphere_body(0.3, 1.0, [2.5, 0.35, 2.5], name="ball-b"),
        # Two parallel planks turned 45°: boxes and spheres overlap, the OBBs do not.
        box_body([1.0, 0.05, 0.1], 1.0, [-2.5, 1.5, 0], orientation=plank_q, name="plank-a"),
        box_body(
            [1.0, 0.05, 0.1],
            1.0,
            [-2.5, 1.5, 0] + 0.35 * normal,
            orientation=plank_q,
            name="plank-b",
        ),
        # A ball near a beam's edge: it passes spheres and OBBs, the exact test finds a gap.
        box_body([0.6, 0.3, 0.3], 1.0, [0, 0.3, -2.5], name="beam"),
        # Its centre is 0.2475 m beyond the top and the side: 0.35 m from the edge (r = 0.3).
        sphere_body(0.3, 1.0, [0, 0.6 + 0.2475, -2.5 + 0.3 + 0.2475], name="ball-c"),
        # A mesh rock sunk 2 cm into the ground: BVH + triangle tests.
        mesh_body(rock.vertices, rock.faces, 1.0, [-1.5, 0.23, 1.5], name="rock"),
        # A static post standing on the static ground: the mid phase drops the pair untested.
        box_body([0.1, 0.5, 0.1], INF, [2.5, 0.5, -2.0], name="post"),
    ]


#: The pile: PILE_BODIES dynamic bodies in layers of six, every PILE_ROCK_EVERY-th a mesh
#: rock, dropped into a bin of four static walls. Every body has the default friction
#: (bodies.DEFAULT_FRICTION): the boxes stop sliding and the pile settles, but Coulomb
#: friction does not stop a ball that rolls without slipping (there is no rolling
#: resistance), so without the walls the balls would roll off the ground.
PILE_BODIES = 30
PILE_ROCK_EVERY = 15
PILE_LAYER_GAP = 0.5  # metres between layers (no two bodies overlap at the start)
PILE_BIN = 1.5  # half width of the bin (m)


def _bin_walls(half_width: float) -> list[Body]:
    """Four static walls 0.8 m high around the square |x|, |z| ≤ half_width."""
    w, t, h = half_width, 0.1, 0.4
    walls = {
        "wall-x−": ([-w - t, h, 0.0], [t, h, w + 2 * t]),
        "wall-x+": ([w + t, h, 0.0], [t, h, w + 2 * t]),
        "wall-z−": ([0.0, h, -w - t], [w, h, t]),
        "wall-z+": ([0.0, h, w + t], [w, h, t]),
    }
    return [
        box_body(half, INF, centre, restitution=0.3, name=name)
        for name, (centre, half) in walls.items()
    ]


def pile_bodies() -> list[Body]:
    """Boxes, balls and mesh rocks in layers of six, PILE_LAYER_GAP apart, over a bin: the
    lowest layer lands first, the others on top of it."""
    rng = np.random.default_rng(6)
    rock = trimesh.creation.icosphere(subdivisions=1, radius=0.22)
    rock.apply_scale([1.0, 0.7, 0.85])
    cells = [(x, z) for z in (-0.55, 0.55) for x in (-0.8, 0.0, 0.8)]
    bodies: list[Body] = [ground(0.3), *_bin_walls(PILE_BIN)]
    for k in range(PILE_BODIES):
        cx, cz = cells[k % len(cells)]
        x, z = cx + rng.uniform(-0.2, 0.2), cz + rng.uniform(-0.2, 0.2)
        y = 0.5 + PILE_LAYER_GAP * (k // len(cells))
        q = quat_from_axis_angle(rng.normal(size=3), float(rng.uniform(0, math.pi)))
        if k % PILE_ROCK_EVERY == PILE_ROCK_EVERY - 1:
            bodies.append(mesh_body(rock.vertices, rock.faces, 1.0, [x, y, z], orientation=q,
                                    restitution=0.3, name=f"rock-{k}"))  # fmt: skip
        elif k % 2 == 0:
            half = rng.uniform(0.1, 0.2, 3)
            bodies.append(box_body(half, 1.0, [x, y, z], orientation=q, restitution=0.3,
                                   name=f"crate-{k}"))  # fmt: skip
        else:
            r = float(rng.uniform(0.1, 0.18))
            bodies.append(sphere_body(r, 1.0, [x, y, z], restitution=0.5, name=f"ball-{k}"))
    return bodies


#: The bouncing ball: restitution and drop height (its bottom above the ground).
BOUNCE_E = 0.8
BOUNCE_DROP = 1.0


def bounce_bodies() -> list[Body]:
    """A ball of radius 0.1 m and e = BOUNCE_E, BOUNCE_DROP above a ground of e = 1 (a
    contact uses the smaller e, so the ball's)."""
    r = 0.1
    ball = sphere_body(r, 1.0, [0, r + BOUNCE_DROP, 0], restitution=BOUNCE_E, name="ball")
    return [ground(1.0), ball]


@dataclass(frozen=True)
class BuiltinWorld:
    """A built-in world: what it shows, its bodies and how long to step it by default.

    Attributes:
        name: the name ``rtgp collide`` takes.
        summary: one line on what it shows.
        bodies: builds the bodies (a fresh list each call).
        dt: default time step (s).
        steps: default number of steps.
    """

    name: str
    summary: str
    bodies: Callable[[], list[Body]]
    dt: float
    steps: int


_CHAIN = BuiltinWorld(
    "chain",
    "every outcome of broad → mid → narrow phase at step 0 (lesson 09)",
    chain_bodies,
    1 / 120,
    120,
)
_PILE = BuiltinWorld(
    "pile", f"{PILE_BODIES} boxes, balls and rocks dropped into a bin", pile_bodies, 1 / 60, 150
)
_BOUNCE = BuiltinWorld(
    "bounce",
    f"a ball of restitution e = {BOUNCE_E} dropped from {BOUNCE_DROP:g} m",
    bounce_bodies,
    1 / 240,
    480,
)
#: The built-in worlds by name, in the order ``rtgp collide --list`` prints them.
WORLDS: dict[str, BuiltinWorld] = {w.name: w for w in (_CHAIN, _PILE, _BOUNCE)}


def make_world(name: str, settings: WorldSettings | None = None) -> World:
    """The built-in world ``name`` at its initial state.

    Raises:
        KeyError: ``name`` is not a built-in world (the message lists them).
    """
    if name not in WORLDS:
        raise KeyError(f"no built-in world {name!r}; the worlds are {', '.join(WORLDS)}")
    return World(WORLDS[name].bodies(), settings, name=name)


def simulate(world: World, steps: int, dt: float, progress: Progress | None = None) -> World:
    """Step ``world`` ``steps`` times by ``dt``, reporting to ``progress`` every few steps.

    Raises:
        ValueError: steps < 0 or dt ≤ 0.
    """
    if steps < 0:
        raise ValueError(f"simulate: steps must be ≥ 0, got {steps}")
    every = max(steps // 50, 1)
    for k in range(steps):
        if progress is not None and k % every == 0:
            progress(f"step {k}/{steps}", k, steps)
        world.step(dt)
    if progress is not None:
        progress(f"{steps} steps", steps, steps)
    return world
