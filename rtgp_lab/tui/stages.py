"""The pipeline's stages as the notes name them, and the trace table each one shows.

    Application
    Geometry processing: vertex shading, projection, clipping, screen mapping
    Rasterization: triangle setup, triangle traversal
    Pixel processing: texturing, fragment shading, merging

Culling (whole meshes, before the vertex stage: ``pipeline/cull.py``) is listed last, apart:
per draw the test that decided, culled or kept, and why.

Texturing is part of the fragment shader (the notes: "during the fragment shader the
textures are read and applied"); it has its own stage because the sample's derivation (uv,
quad derivatives, ρ, λ, levels, texels) is a table of its own, and it comes first because
the texel feeds the shaded colour.

Each stage has a view (a table of trace rows, see ``views.py``) and a few counters. The step
cursor walks the four *segments* of our batched pipeline in order (every vertex, then every
triangle, then every rasterized piece, then every fragment); each stage belongs to one segment.
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Stage:
    """One stage of the navigator.

    Attributes:
        key: identifier used by views, commands and tests.
        title: the notes' name.
        group: the functional stage it belongs to.
        view: the name of its table view (views.VIEWS).
        segment: the step segment whose work it shows (SEGMENTS), or None (application).
        counters: (label, counter name) pairs shown beside the stage.
    """

    key: str
    title: str
    group: str
    view: str
    segment: str | None
    counters: tuple[tuple[str, str], ...]


GROUPS: tuple[str, ...] = (
    "Application",
    "Geometry processing",
    "Rasterization",
    "Pixel processing",
    "Culling",
)

#: The step segments in pipeline order and the table whose rows are their units of work.
SEGMENTS: tuple[str, ...] = ("vertices", "primitives", "setup", "fragments")

STAGES: tuple[Stage, ...] = (
    Stage("application", "draw calls", "Application", "draws", None, (("draws", "draws"),)),
    Stage(
        "vertex",
        "vertex shading",
        "Geometry processing",
        "vertices",
        "vertices",
        (("shaded", "vertices_shaded"),),
    ),
    Stage(
        "projection",
        "projection",
        "Geometry processing",
        "primitives",
        "primitives",
        (("tris", "triangles"), ("rejected", "triangles_rejected")),
    ),
    Stage(
        "clipping",
        "clipping",
        "Geometry processing",
        "clip_vertices",
        "primitives",
        (("clipped", "triangles_clipped"), ("new v", "clip_vertices_created")),
    ),
    Stage(
        "screen",
        "screen mapping",
        "Geometry processing",
        "screen",
        "vertices",
        (("pieces", "pieces"),),
    ),
    Stage(
        "setup",
        "triangle setup",
        "Rasterization",
        "setup",
        "setup",
        (("raster", "triangles_rasterized"), ("culled", "triangles_culled")),
    ),
    Stage(
        "traversal",
        "triangle traversal",
        "Rasterization",
        "traversal",
        "fragments",
        (("frags", "fragments"),),
    ),
    Stage(
        "texturing",
        "texturing",
        "Pixel processing",
        "texturing",
        "fragments",
        (("samples", "texture_samples"),),
    ),
    Stage(
        "shading",
        "fragment shading",
        "Pixel processing",
        "shading",
        "fragments",
        (("shaded", "fragments"),),
    ),
    Stage(
        "merge",
        "merging",
        "Pixel processing",
        "merge",
        "fragments",
        (("written", "fragments_written"), ("z fail", "depth_fail")),
    ),
    # Culling runs in the application, before the vertex stage; it is listed last (its own
    # group) so that the number keys and the list keep the pipeline's stages in order.
    Stage(
        "culling",
        "culling (before vertices)",
        "Culling",
        "culling",
        None,
        (("culled", "objects_culled"), ("tris saved", "triangles_not_submitted")),
    ),
)

STAGE_KEYS: tuple[str, ...] = tuple(s.key for s in STAGES)

#: The stage the view switches to when the step cursor enters a segment.
SEGMENT_STAGE: dict[str, str] = {
    "vertices": "vertex",
    "primitives": "projection",
    "setup": "setup",
    "fragments": "traversal",
}


def stage(key: str) -> Stage:
    """The stage named ``key`` (KeyError naming the known keys otherwise)."""
    for s in STAGES:
        if s.key == key:
            return s
    raise KeyError(f"no stage {key!r}; stages are {', '.join(STAGE_KEYS)}")


def compact(n: float) -> str:
    """A counter in at most five characters: 654, 1284, 17.2k, 1.3M."""
    if n != int(n):
        return f"{n:.2f}"
    n = int(n)
    if abs(n) < 10_000:
        return str(n)
    if abs(n) < 1_000_000:
        return f"{n / 1000:.1f}k" if abs(n) < 100_000 else f"{n // 1000}k"
    return f"{n / 1e6:.1f}M"
