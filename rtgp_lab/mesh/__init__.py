"""Polygon meshes (notes: "Polygon Meshes"): the half-edge structure, consolidation, vertex
normals and quadric-error simplification.

    HalfEdgeMesh(vertices, faces)       twin / next / vertex / face; χ, genus, boundary loops
    consolidate(vertices, faces, tol)   weld, drop degenerate and duplicate faces, orient
    vertex_normals(v, f, weighting)     uniform, area or angle weighted
    simplify(v, f, target_faces)        Garland-Heckbert quadric edge collapse
    simplify_recorded, replay, redo, undo   every collapse recorded, replayed, stepped
    surface_error(va, fa, vb, fb)       sampled symmetric Hausdorff and RMS distance
    loop_subdivide(v, f, levels)        Loop subdivision, every level's stencils recorded
    catmull_clark(v, polygons, levels)  Catmull-Clark subdivision (any polygons -> quads)
    lod_chain / select_level            levels of detail chosen by screen-space error
"""

from rtgp_lab.mesh.consolidate import (
    Consolidation,
    Orientation,
    consolidate,
    degenerate_faces,
    duplicate_faces,
    orient,
    weld,
)
from rtgp_lab.mesh.distance import SurfaceError, sample_surface, surface_error
from rtgp_lab.mesh.halfedge import HalfEdgeMesh
from rtgp_lab.mesh.lod import Level, LodChain, lod_chain, projected_error, select_level
from rtgp_lab.mesh.normals import WEIGHTINGS, vertex_normals
from rtgp_lab.mesh.simplify import (
    Collapse,
    Simplification,
    redo,
    replay,
    simplify,
    simplify_recorded,
    undo,
)
from rtgp_lab.mesh.subdivide import (
    CatmullClarkStep,
    LoopStep,
    catmull_clark,
    catmull_clark_limit,
    loop_subdivide,
)

__all__ = [
    "WEIGHTINGS",
    "CatmullClarkStep",
    "Collapse",
    "Consolidation",
    "HalfEdgeMesh",
    "Level",
    "LodChain",
    "LoopStep",
    "Orientation",
    "Simplification",
    "SurfaceError",
    "catmull_clark",
    "catmull_clark_limit",
    "consolidate",
    "degenerate_faces",
    "duplicate_faces",
    "lod_chain",
    "loop_subdivide",
    "orient",
    "projected_error",
    "redo",
    "replay",
    "sample_surface",
    "select_level",
    "simplify",
    "simplify_recorded",
    "surface_error",
    "undo",
    "vertex_normals",
    "weld",
]
