"""Scenes made for comparing the pipeline with OpenGL: each rule variant shows up in them.

Shapes: positions are (n, 4) clip coordinates (identity camera), so they depend on the frame
size the scene is drawn at; each builder takes ``(width, height)``.

    lattice: a grid of 8 x 8 quads whose corners sit on pixel centres and whose diagonals run
        through pixel centres (every shared edge is a tie, R7), with w in {1, 2, 4} per corner
        (perspective, exact in float32 because w is a power of two), vertex colours, alpha
        0.75, drawn over a dozen large triangles that cross the viewport edges (x/y clipping,
        R2/R3), w in {1/2, 1, 2, 4} per corner. Every triangle has one NDC depth, an exact
        binary fraction, so depth is exact wherever nothing is clipped and only the
        quantization rule (R13) can move it. Alpha blending (R15) with ``depth_test =
        "always"`` so that depth is written and the last fragment wins; nothing culled.

What each ``--rules`` variant does to it: ``no-tie-rule`` covers the grid's right and top
border twice/once more (coverage) and the shared edges twice (prim ids, blended colour);
``affine`` moves the barycentrics of every triangle whose corners have unequal w;
``truncate-depth`` lowers every depth below ½ by one D24 step (at or above ½ a float32 depth
has no more bits than D24, so rounding and truncating agree); ``float-blend`` moves some
blended colours by one; ``low-subpixel`` moves the edges of the crossing triangles (the grid's
corners are on the lattice of any sub-pixel precision); ``guard-band`` changes where the
crossing triangles are clipped.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from rtgp_lab.scene.model import Camera, Material, Mesh, Scene, State

#: Quads per side of the lattice grid.
GRID = 8
#: NDC depth of the whole grid: window z = 0.3125 exactly, whose D24 value 5242879.6875
#: rounds up and truncates down (R13), so ``truncate-depth`` shows as one step everywhere.
GRID_NDC_Z = -0.375
#: NDC depths of the crossing triangles, one per triangle (exact binary fractions).
CROSSING_NDC_Z = (-0.75, -0.5, -0.25, 0.25, 0.5)


def lattice_scene(width: int, height: int) -> Scene:
    """The ``lattice`` scene (module docstring) for a ``width`` x ``height`` frame."""
    # Window coordinates (y up) of the grid corners: pixel centres, spacing s pixels.
    s = max(1, min(width, height) // (2 * GRID))
    i0 = max(0, (width - GRID * s) // 2)
    j0 = max(0, (height - GRID * s) // 2)
    a2, b2 = np.meshgrid(np.arange(GRID + 1), np.arange(GRID + 1), indexing="xy")
    a, b = a2.reshape(-1), b2.reshape(-1)
    xw = i0 + a * s + 0.5
    yw = j0 + b * s + 0.5
    # w in {1, 2, 4}: powers of two keep x/w exact in float32.
    w = 2.0 ** ((a + 2 * b) % 3)
    z = np.full(len(a), GRID_NDC_Z)
    ndc = np.column_stack([2.0 * xw / width - 1.0, 2.0 * yw / height - 1.0, z])
    clip = np.column_stack([ndc * w[:, None], w])
    colors = np.column_stack(
        [a / GRID, b / GRID, 0.35 + 0.5 * ((a + b) % 2), np.full(len(a), 0.75)]
    )
    # Quad (qa, qb): corners 00, 10, 11, 01 counter-clockwise, split along the 00-11 diagonal.
    qa, qb = np.meshgrid(np.arange(GRID), np.arange(GRID), indexing="xy")
    v00 = (qb * (GRID + 1) + qa).reshape(-1)
    v10, v01, v11 = v00 + 1, v00 + GRID + 1, v00 + GRID + 2
    # The two halves of a quad one after the other: (quads, 2, 3) -> (2 * quads, 3).
    halves = np.stack([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])], 1)
    indices = halves.reshape(-1, 3)
    grid = Mesh(
        name="grid",
        positions=clip,
        indices=indices.astype(np.int64),
        colors=colors,
        material=Material(shading="unlit"),
    )

    # Large triangles around the viewport edges: |x/w|, |y/w| up to about 2.2.
    rng = np.random.default_rng(2024)
    m = 12
    centre = rng.uniform(-1.5, 1.5, (m, 1, 2))
    xy = centre + rng.uniform(-0.7, 0.7, (m, 3, 2))
    zz = np.broadcast_to(rng.choice(CROSSING_NDC_Z, (m, 1, 1)), (m, 3, 1))
    ww = 2.0 ** rng.integers(-1, 3, (m, 3, 1))
    tris = np.concatenate([np.concatenate([xy, zz], axis=-1) * ww, ww], axis=-1)
    edge_colors = np.concatenate(
        [rng.uniform(0.2, 1.0, (m, 3, 3)), np.full((m, 3, 1), 0.5)], axis=-1
    )
    crossing = Mesh(
        name="crossing",
        positions=tris.reshape(-1, 4),
        indices=np.arange(3 * m, dtype=np.int64).reshape(m, 3),
        colors=edge_colors.reshape(-1, 4),
        material=Material(shading="unlit"),
    )
    return Scene(
        name="lattice",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=(crossing, grid),
        state=State(
            depth_test="always",
            depth_write=True,
            blend="alpha",
            clear_color=(0.1, 0.1, 0.12, 1.0),
        ),
    )


#: Comparison scenes by name: builders of (width, height).
REFERENCE_SCENES: dict[str, Callable[[int, int], Scene]] = {"lattice": lattice_scene}


def resolve_scene(name: str, width: int, height: int) -> Scene:
    """A comparison scene of this module, a built-in scene or a TOML file, by ``name``.

    Raises:
        SceneError: ``name`` is none of them, or the file is invalid.
    """
    from rtgp_lab.scene import SceneError, builtin_names, load_scene

    if name in REFERENCE_SCENES:
        return REFERENCE_SCENES[name](width, height)
    try:
        return load_scene(name)
    except SceneError as exc:
        if exc.path == "name":
            raise SceneError(
                "<builtin>",
                "name",
                f"a built-in scene ({', '.join(builtin_names())}), a comparison scene "
                f"({', '.join(REFERENCE_SCENES)}) or a path to a .toml file",
                repr(name),
            ) from None
        raise
