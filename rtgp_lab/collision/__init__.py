"""Collision detection and response (notes: "Collision Detection", "Collision Response").

    broad_phase(lo, hi, method)     brute force, sweep-and-prune, hashed grid (broad.py)
    SweepAndPrune                   sorted endpoint lists kept between frames (sap.py)
    mid_phase(volumes, pairs)       bounding spheres, then OBBs (mid.py)
    narrow_phase(...)               exact sphere/box contacts, meshes by BVH + tri_tri
    resolve_contacts(...)           impulses with restitution, Coulomb friction and rotation
                                    (response.py)
    World, WorldSettings            bodies stepped through all of it, traced (world.py)
    WorldTrace                      the per-step tables, save/load (record.py)

Arrows point down: collision uses geometry, spatial and trace, never the pipeline.
"""

from rtgp_lab.collision.analytic import (
    Manifold,
    box_box_contact,
    sphere_box_contact,
    sphere_sphere_contact,
)
from rtgp_lab.collision.bodies import (
    DEFAULT_FRICTION,
    Body,
    box_body,
    box_inertia,
    mesh_body,
    sphere_body,
    sphere_inertia,
)
from rtgp_lab.collision.boxes import BroadPhaseResult, brute_force
from rtgp_lab.collision.broad import METHODS, broad_phase
from rtgp_lab.collision.grid import hashed_grid
from rtgp_lab.collision.mid import MID_OUTCOMES, MidPhaseResult, WorldVolumes, mid_phase
from rtgp_lab.collision.narrow import CONTACT_KINDS, NarrowPhaseResult, narrow_phase
from rtgp_lab.collision.record import WorldTrace
from rtgp_lab.collision.response import (
    ImpulseResult,
    ResponseSettings,
    positional_correction,
    resolve_contacts,
)
from rtgp_lab.collision.sap import SweepAndPrune
from rtgp_lab.collision.tolerances import TOLERANCES, CollisionTolerances
from rtgp_lab.collision.world import World, WorldSettings

__all__ = [
    "CONTACT_KINDS",
    "DEFAULT_FRICTION",
    "METHODS",
    "MID_OUTCOMES",
    "TOLERANCES",
    "Body",
    "BroadPhaseResult",
    "CollisionTolerances",
    "ImpulseResult",
    "Manifold",
    "MidPhaseResult",
    "NarrowPhaseResult",
    "ResponseSettings",
    "SweepAndPrune",
    "World",
    "WorldSettings",
    "WorldTrace",
    "WorldVolumes",
    "box_body",
    "box_box_contact",
    "box_inertia",
    "broad_phase",
    "brute_force",
    "hashed_grid",
    "mesh_body",
    "mid_phase",
    "narrow_phase",
    "positional_correction",
    "resolve_contacts",
    "sphere_body",
    "sphere_box_contact",
    "sphere_inertia",
    "sphere_sphere_contact",
]
