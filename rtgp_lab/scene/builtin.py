"""Built-in scenes: TOML files in ``scene/builtin/`` and benchmark scenes built in code.

From TOML (read them for the details):
    default: every stage at once for 640x480 — a floor triangle crossing the near plane
        (clipping), a lit icosphere (Blinn-Phong, directional light), two overlapping
        triangles at different depths drawn near first (depth test passes and fails), and a
        clockwise triangle culled by ``cull = "back"``; dark grey opaque clear colour.
    triangles: two overlapping vertex-coloured triangles in clip coordinates (identity
        camera), unlit, the nearer drawn first.
    shadow_floor, shadow_spot, shadow_acne: shadow maps (pipeline/shadow.py) — casters at
        several heights over a floor under a directional light (NEAREST), the like under a
        spot light (GL_LINEAR), and a sloped receiver with no bias (acne).
    render_to_texture: declared passes (pipeline/passes.py) — a colour pass from a second
        camera shown on a monitor (its colour attachment, trilinear) and a small screen (its
        depth attachment), then a post pass fogging the frame by depth.

Built in code (their arrays or textures are too big for a readable file):
    textured: texture mapping at a glance for 640x480 — a checkerboard floor (64x64, 8-texel
        squares, box-filtered mip chain) running to the horizon, split down the middle as
        the notes' "with / without mipmapping" figure: the left half trilinear
        (LINEAR_MIPMAP_LINEAR: the far squares blur to grey), the right half without
        mipmaps (LINEAR on level 0: the far squares alias into moiré); and a crate near the
        camera whose 16x16 tile (a bordered "F", showing which way u and v run) is
        magnified about seven times (bilinear, λ ≈ −3). 16 triangles, unlit, back faces
        culled, sky-blue clear colour. Matches llvmpipe (tests/test_texture_pipeline.py).
    textured_levels: the same frame with every mip level of the floor tinted by its level's
        colour (``texture/patterns.LEVEL_RGB``, the λ overlay's palette), so the colour on
        screen names the level each pixel read; the right half has 8x anisotropic
        filtering, llvmpipe's EWA (``texture/ewa.py``: one level chosen by the footprint's
        minor axis, so finer levels far away, and a Gaussian-weighted average of the texels
        inside the footprint's ellipse).

    wall: normal, bump and parallax mapping (pipeline/surface.py) for 640x480 — a brick
        wall of three flat panels (two triangles each, GGX, roughness 0.45, an albedo
        texture of brick and mortar) with the same bricks (``texture/patterns.
        brick_heights``, 128x128, a tile per unit): the left panel normal-mapped (the
        heights' tangent-space normals, RGBA8), the middle one bump-mapped from the heights
        themselves (strength 4), the right one parallax-mapped (normals and heights in one
        map, scale 0.06, bias −0.03: the bricks shift against the mortar towards the
        panel's edge); a spot light grazing the wall from above lights the brick tops and
        leaves the joints' lower lips dark, a dim hemisphere fills in. Matches llvmpipe
        (tests/test_surface.py).

Where antialiasing methods fail (``scene/antialiasing.py``): aa_star, aa_edges,
    aa_zone_plate, aa_fine_texture, aa_wire.

Stencil shadows (``scene/shadows.py``): planar_shadow, shadow_volume_zpass,
    shadow_volume_zfail, and with the eye inside the volume (where z-pass fails)
    shadow_volume_inside_zpass, shadow_volume_inside_zfail.

For benchmarks:
    icosphere: a lit 81920-triangle icosphere (subdivisions 6) filling most of the frame.
    layers: 20 full-screen quads drawn back to front with alpha blending (fill-bound).
    near_plane: a 9800-triangle vertex-coloured floor grid running from behind the camera
        to in front of it, so a band of triangles straddles the near plane on screen.
    small_triangles: about a million triangles of 1 to 8 pixels each at 640x480 (vertex-bound
        and setup-bound): eight full-screen grids in clip coordinates, one draw each, with
        cells of 1.5 to 4 pixels split into two triangles, tilted so that they cut through
        one another (depth test ``less``: some fragments pass, some fail); unlit, a colour
        per vertex. A regular pattern, no randomness.
    city: view-frustum culling's scene — a 50x50 grid of city blocks, one box building
        per block (2500 draws of 12 triangles, heights 2 to 20, seeded), on a ground plane,
        seen from street level in the middle of the city looking down a street; most
        buildings lie outside the frustum (``--cull``, pipeline/cull.py). Lambert, one light.
    terrain: terrain level of detail (mesh/terrain.py) — a 128x128-cell fBm height field
        (spacing 1, heights about ±10) in 8x8 chunks of 16 cells, each at the level its
        distance from the eye picks (full resolution within 24 units, one level coarser
        for every doubling beyond), skirts hung from every chunk's border against the
        cracks between levels; seen from a corner, 24 units up. A draw per chunk (named
        chunk_ROW_COL_lLEVEL), Lambert, one light, back faces culled.
    rooms: portal culling's scene — 3x4 rooms of 8x3x8 units (the cells), floors, ceilings
        and walls closing each, doors of 1.6x2.2 units (the portals) in most walls between
        neighbours, four boxes of furniture a room (seeded); seen from a corner of the first
        room, looking through its doors (``--cull portals``, pipeline/portals.py). Walls
        two-sided, Lambert, one light.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from importlib import resources

import numpy as np

from rtgp_lab.geometry.camera import look_at, perspective
from rtgp_lab.geometry.transforms import rotate_x, rotate_y, scale, translate
from rtgp_lab.scene import antialiasing, meshes, shadows
from rtgp_lab.scene.catalog import builtin_names, toml_names
from rtgp_lab.scene.errors import SceneError
from rtgp_lab.scene.loader import DEFAULT_ASPECT, load_toml
from rtgp_lab.scene.model import (
    Camera,
    Cell,
    Light,
    Material,
    MaterialSurface,
    MaterialTexture,
    Mesh,
    Portal,
    Scene,
    State,
)
from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.mapping import bump_to_normal_map, encode_normal_map
from rtgp_lab.texture.patterns import brick_heights, checker, glyph_tile, tinted_levels
from rtgp_lab.texture.sampler import Sampler


def _camera(
    eye: list[float], target: list[float], fovy_degrees: float, near: float, far: float
) -> Camera:
    return Camera(
        view_from_world=look_at(eye, target, [0.0, 1.0, 0.0]),
        clip_from_view=perspective(math.radians(fovy_degrees), DEFAULT_ASPECT, near, far),
    )


def icosphere_scene() -> Scene:
    """A lit icosphere of 81920 triangles (40962 vertices) seen from 3 units away."""
    positions, indices, _, normals, _ = meshes.icosphere(subdivisions=6, radius=1.0)
    sphere = Mesh(
        name="icosphere",
        positions=positions,
        indices=indices,
        normals=normals,
        material=Material(shading="blinn_phong", color=(0.8, 0.5, 0.3, 1.0)),
    )
    return Scene(
        name="icosphere",
        camera=_camera([0.0, 0.0, 3.0], [0.0, 0.0, 0.0], 60.0, 0.5, 50.0),
        meshes=(sphere,),
        lights=(Light("directional", (-1.0, -1.0, -1.0)),),
        state=State(clear_color=(0.2, 0.2, 0.2, 1.0)),
    )


def layers_scene(count: int = 20) -> Scene:
    """``count`` full-screen quads in clip coordinates, back to front, alpha 0.25 each.

    Identity camera; quad k lies at NDC depth z = 0.95 - 1.9 k / (count - 1), so each one is
    nearer than the last and passes the depth test; depth writes are off, as usual for
    blended layers. Every pixel is covered ``count`` times: the frame is fill-bound.
    """
    quads = []
    corners = np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])
    for k in range(count):
        z = 0.95 - 1.9 * k / max(count - 1, 1)
        hue = 2.0 * math.pi * k / count
        rgb = [0.5 + 0.5 * math.cos(hue + shift) for shift in (0.0, 2.1, 4.2)]
        quads.append(
            Mesh(
                name=f"layer{k}",
                positions=np.column_stack([corners, np.full(4, z)]),
                indices=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64),
                colors=np.tile([*rgb, 0.25], (4, 1)),
                material=Material(shading="unlit"),
            )
        )
    return Scene(
        name="layers",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=tuple(quads),
        state=State(blend="alpha", depth_write=False, clear_color=(0.0, 0.0, 0.0, 1.0)),
    )


def near_plane_scene() -> Scene:
    """A 2 x 3 floor grid of 140 x 35 cells (9800 triangles) running under the camera.

    The eye is 0.15 above the floor looking slightly down, with near = 0.5: the floor is in
    view right at the near plane, so the band of triangles crossing it (about one per cell
    across the frustum, a hundred or so) is clipped into new vertices that stay on screen;
    the part behind the camera and beside the frustum is trivially rejected.
    """
    positions, indices, _, normals, uvs = meshes.plane(size=(2.0, 3.0), segments=(140, 35))
    positions[:, 2] -= 1.2  # from 0.3 behind the eye to 2.7 in front of it
    x, z = positions[:, 0], positions[:, 2]
    colors = np.column_stack(
        [
            0.5 + 0.5 * np.sin(6.0 * x),
            0.5 + 0.5 * np.cos(6.0 * z),
            np.full(len(x), 0.6),
            np.ones(len(x)),
        ]
    )
    floor = Mesh(
        name="grid",
        positions=positions,
        indices=indices,
        colors=colors,
        normals=normals,
        uvs=uvs,
        material=Material(shading="unlit"),
    )
    return Scene(
        name="near_plane",
        camera=_camera([0.0, 0.15, 0.0], [0.0, 0.0, -1.0], 60.0, 0.5, 50.0),
        meshes=(floor,),
        state=State(clear_color=(0.2, 0.2, 0.2, 1.0)),
    )


#: The small_triangles grids in drawing order: (cell side in pixels at 640x480, depth rank
#: with 0 the nearest). A cell of side c holds two triangles of c² / 2 pixels (1.125 to 8);
#: the ranks mix near and far grids so that about a third of the fragments pass.
SMALL_TRIANGLE_GRIDS: tuple[tuple[float, int], ...] = (
    (1.5, 4), (1.75, 1), (2.0, 6), (2.25, 3), (2.5, 0), (3.0, 7), (3.5, 2), (4.0, 5),
)  # fmt: skip


def small_triangles_scene() -> Scene:
    """The ``small_triangles`` benchmark scene (module docstring): 1,003,438 triangles.

    Grid k spans the whole viewport (identity camera, clip coordinates with w = 1) with
    round(640 / c) x round(480 / c) cells of side about c pixels at 640x480, (c, r) =
    SMALL_TRIANGLE_GRIDS[k]; its NDC depth is the plane z = c_k + 0.35 (cos θ_k x + sin θ_k y)
    with c_k = 0.45 (2r / 7 − 1) and θ_k = 0.3 + 2πk / 8, so |z| < 0.95 and the grids
    intersect. Colours vary smoothly with position, with a hue per grid.
    """
    grids = []
    count = len(SMALL_TRIANGLE_GRIDS)
    for k, (cell, rank) in enumerate(SMALL_TRIANGLE_GRIDS):
        nx, ny = round(640 / cell), round(480 / cell)
        gx, gy = np.meshgrid(np.linspace(-1.0, 1.0, nx + 1), np.linspace(-1.0, 1.0, ny + 1))
        x, y = gx.reshape(-1), gy.reshape(-1)
        theta = 0.3 + 2.0 * math.pi * k / count
        z = 0.45 * (2.0 * rank / (count - 1) - 1.0) + 0.35 * (
            math.cos(theta) * x + math.sin(theta) * y
        )
        hue = 2.0 * math.pi * k / count + 3.0 * x + 2.0 * y
        colors = np.column_stack(
            [0.5 + 0.5 * np.cos(hue + shift) for shift in (0.0, 2.1, 4.2)] + [np.ones(len(x))]
        )
        # Cell (i, j): corners v00, v10, v11, v01 counter-clockwise, split along v00-v11.
        i, j = np.meshgrid(np.arange(nx), np.arange(ny))
        v00 = (j * (nx + 1) + i).reshape(-1)
        v10, v01, v11 = v00 + 1, v00 + nx + 1, v00 + nx + 2
        halves = np.stack([np.column_stack([v00, v10, v11]), np.column_stack([v00, v11, v01])], 1)
        grids.append(
            Mesh(
                name=f"grid{k}",
                positions=np.column_stack([x, y, z]),
                indices=halves.reshape(-1, 3).astype(np.int64),
                colors=colors,
                material=Material(shading="unlit"),
            )
        )
    return Scene(
        name="small_triangles",
        camera=Camera(np.eye(4), np.eye(4)),
        meshes=tuple(grids),
        state=State(clear_color=(0.0, 0.0, 0.0, 1.0)),
    )


def _floor_half(name: str, x0: float, x1: float, texture: MaterialTexture) -> Mesh:
    """The floor's part x0 <= x <= x1, from z = 3 to z = −300 (y = 0, facing +y); four
    squares of the checker (8 texels each) per world unit: u = x / 2, v = −z / 2."""
    near, far = 3.0, -300.0
    positions = np.array([[x0, 0.0, near], [x1, 0.0, near], [x1, 0.0, far], [x0, 0.0, far]])
    uvs = np.column_stack([positions[:, 0], -positions[:, 2]]) / 2.0
    return Mesh(
        name=name,
        positions=positions,
        indices=np.array([[0, 1, 2], [0, 2, 3]], dtype=np.int64),
        uvs=uvs,
        material=Material(shading="unlit", texture=texture),
    )


def textured_scene(levels: bool = False) -> Scene:
    """The ``textured`` scene, or with ``levels`` ``textured_levels`` (module docstring)."""
    floor = Texture.from_array(checker(64, 8), name="checker 64")
    trilinear = Sampler(min_filter="linear_mipmap_linear")
    if levels:
        floor = tinted_levels(floor)
        right = ("floor_aniso8", Sampler(min_filter="linear_mipmap_linear", max_anisotropy=8.0))
    else:
        right = ("floor_no_mips", Sampler(min_filter="linear"))
    crate_data = meshes.cube(1.0)
    crate_sampler = Sampler(
        min_filter="linear_mipmap_linear", wrap_s="clamp_to_edge", wrap_t="clamp_to_edge"
    )
    crate = Mesh(
        name="crate",
        positions=crate_data.positions,
        indices=crate_data.indices,
        normals=crate_data.normals,
        uvs=crate_data.uvs,
        # Turned 30° about y, resting on the floor left of the view's centre.
        world_from_model=translate([-1.1, 0.5, 0.3]) @ rotate_y(math.radians(30.0)),
        material=Material(
            shading="unlit",
            texture=MaterialTexture(
                Texture.from_array(glyph_tile(16), name="glyph 16"), crate_sampler
            ),
        ),
    )
    return Scene(
        name="textured_levels" if levels else "textured",
        camera=_camera([0.0, 1.6, 3.5], [0.0, 0.4, -6.0], 60.0, 0.1, 500.0),
        meshes=(
            _floor_half("floor_trilinear", -240.0, 0.0, MaterialTexture(floor, trilinear)),
            _floor_half(right[0], 0.0, 240.0, MaterialTexture(floor, right[1])),
            crate,
        ),
        state=State(cull="back", clear_color=(0.55, 0.7, 0.9, 1.0)),
    )


def wall_scene() -> Scene:
    """The ``wall`` scene (module docstring)."""
    heights = brick_heights(128)
    strength = 4.0
    normals8 = encode_normal_map(bump_to_normal_map(heights, strength))
    normal_map = Texture.from_array(normals8, mipmaps=False, name="bricks normals")
    height8 = np.rint(heights * 255.0).astype(np.uint8)
    height_map = Texture.from_array(height8, mipmaps=False, name="bricks heights")
    relief = normals8.copy()
    relief[..., 3] = height8  # normals in rgb, the height in a
    relief_map = Texture.from_array(relief, mipmaps=False, name="bricks relief")
    mortar, brick = np.array([0.5, 0.48, 0.45]), np.array([0.72, 0.36, 0.26])
    albedo = mortar + heights[..., None] * (brick - mortar)
    albedo8 = np.rint(albedo * 255.0).astype(np.uint8)
    sampler = Sampler(min_filter="linear")
    bricks = MaterialTexture(Texture.from_array(albedo8, mipmaps=False, name="bricks"), sampler)
    size = (1.1, 2.0)
    panel = meshes.plane(size)
    assert panel.uvs is not None
    uvs = panel.uvs * np.array(size)  # a tile of bricks per unit
    # Standing up: the plane's +y normal turned to +z, v running up the wall.
    standing = rotate_x(math.radians(90.0))

    def wall(name: str, x: float, surface: MaterialSurface) -> Mesh:
        return Mesh(
            name=name,
            positions=panel.positions,
            indices=panel.indices,
            normals=panel.normals,
            uvs=uvs,
            world_from_model=translate([x, 1.0, 0.0]) @ standing,
            material=Material(
                shading="ggx", roughness=0.45, ambient=0.0, texture=bricks, surface=surface
            ),
        )

    return Scene(
        name="wall",
        camera=_camera([0.0, 1.0, 3.2], [0.0, 1.0, 0.0], 45.0, 0.1, 50.0),
        meshes=(
            wall(
                "wall_normal",
                -1.14,
                MaterialSurface("normal", MaterialTexture(normal_map, sampler)),
            ),
            wall(
                "wall_bump",
                0.0,
                MaterialSurface("bump", MaterialTexture(height_map, sampler), strength=strength),
            ),
            wall(
                "wall_parallax",
                1.14,
                MaterialSurface(
                    "parallax", MaterialTexture(relief_map, sampler), scale=0.06, bias=-0.03
                ),
            ),
        ),
        lights=(
            Light(
                "spot",
                (0.0, 3.2, 0.9),
                intensity=9.0,
                attenuation=(0.0, 0.0, 1.0),
                direction=(0.0, -1.0, -0.45),
                inner=35.0,
                outer=50.0,
            ),
            Light("hemisphere", (0.0, 1.0, 0.0), color=(0.06, 0.06, 0.07)),
        ),
        state=State(cull="back", clear_color=(0.02, 0.02, 0.03, 1.0)),
    )


#: The builders of ``catalog.CODE_SCENES``, by name (tests/test_scene_builtin.py checks that
#: the two list the same scenes).
def city_scene(blocks: int = 50, spacing: float = 6.0) -> Scene:
    """``blocks`` x ``blocks`` box buildings of 4x4 units on a ``spacing`` grid and a ground
    plane, the camera 1.7 units up in the middle (module docstring)."""
    rng = np.random.default_rng(16)
    box = meshes.cube(1.0)
    heights = rng.uniform(2.0, 20.0, (blocks, blocks))
    tints = rng.uniform(0.4, 0.9, (blocks, blocks, 3))
    side = blocks * spacing
    ground_mesh = meshes.plane((side, side))
    ground = Mesh(
        name="ground",
        positions=ground_mesh.positions,
        indices=ground_mesh.indices,
        normals=ground_mesh.normals,
        world_from_model=translate([side / 2, 0.0, side / 2]),
        material=Material(shading="lambert", color=(0.3, 0.3, 0.32, 1.0)),
    )
    buildings = []
    for i in range(blocks):
        for j in range(blocks):
            h = float(heights[i, j])
            r, g, b = (float(x) for x in tints[i, j])
            at = translate([(i + 0.5) * spacing, h / 2, (j + 0.5) * spacing])
            buildings.append(
                Mesh(
                    name=f"building_{i}_{j}",
                    positions=box.positions,
                    indices=box.indices,
                    normals=box.normals,
                    world_from_model=at @ scale([4.0, h, 4.0]),
                    material=Material(shading="lambert", color=(r, g, b, 1.0)),
                )
            )
    return Scene(
        name="city",
        camera=_camera([side / 2, 1.7, side / 2], [side, 6.0, side / 2 + 20.0], 60.0, 0.5, 300.0),
        meshes=(ground, *buildings),
        lights=(Light("directional", (-0.4, -1.0, -0.3)),),
        state=State(cull="back", clear_color=(0.55, 0.7, 0.9, 1.0)),
    )


#: The terrain scene's field and view (module docstring).
TERRAIN_CELLS, TERRAIN_CHUNK, TERRAIN_D0 = 128, 16, 24.0
TERRAIN_EYE, TERRAIN_TARGET = (-6.0, 24.0, -6.0), (64.0, -10.0, 64.0)


def terrain_scene(
    skirts: bool = True,
    full: bool = False,
    eye: tuple[float, float, float] = TERRAIN_EYE,
    target: tuple[float, float, float] = TERRAIN_TARGET,
) -> Scene:
    """The terrain scene (module docstring); ``skirts`` False leaves the cracks open,
    ``full`` draws every chunk at full resolution (the brute-force reference)."""
    from rtgp_lab.mesh.terrain import height_field, terrain_chunks  # scipy: when built

    heights = height_field(TERRAIN_CELLS, 1.0, 14.0, 1 / 24)
    chunks = terrain_chunks(heights, 1.0, TERRAIN_CHUNK, np.asarray(eye), TERRAIN_D0,
                            skirts=skirts, full=full)  # fmt: skip
    material = Material(shading="lambert", color=(0.45, 0.55, 0.3, 1.0))
    draws = tuple(
        Mesh(f"chunk_{c.row}_{c.col}_l{c.level}", c.positions, c.indices,
             normals=c.normals, material=material)
        for c in chunks
    )  # fmt: skip
    return Scene(
        name="terrain",
        camera=_camera(list(eye), list(target), 60.0, 0.5, 400.0),
        meshes=draws,
        lights=(Light("directional", (-0.5, -1.0, -0.2)),),
        state=State(cull="back", clear_color=(0.55, 0.7, 0.9, 1.0)),
    )


#: The rooms scene's plan (module docstring): rooms a side, door width and height.
ROOM, ROOM_HEIGHT, DOOR = 8.0, 3.0, (1.6, 2.2)


def _panel(name: str, corners: list[list[float]], color: tuple[float, float, float]) -> Mesh:
    """A two-sided quad (corners in order round it): both windings, each with its normal."""
    p = np.array(corners, dtype=np.float64)
    n = np.cross(p[1] - p[0], p[2] - p[0])
    n /= np.linalg.norm(n)
    return Mesh(name, np.r_[p, p], np.array([[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6]]),
                normals=np.r_[np.tile(n, (4, 1)), np.tile(-n, (4, 1))],
                material=Material(shading="lambert", color=(*color, 1.0),
                                  ambient=0.35))  # fmt: skip


def _wall(name: str, axis: int, at: float, lo: float, door: bool) -> list[Mesh]:
    """The wall ``axis`` = ``at`` (0: x, 2: z) from ``lo`` to lo + ROOM along the other
    horizontal axis; with a door in its middle, three panels round it."""
    w, h = DOOR
    mid = lo + ROOM / 2

    def quad(a: float, b: float, y0: float, y1: float) -> list[list[float]]:
        pts = [[a, y0], [b, y0], [b, y1], [a, y1]]
        return [[at, y, u] if axis == 0 else [u, y, at] for u, y in pts]

    grey = (0.8, 0.78, 0.72)
    if not door:
        return [_panel(name, quad(lo, lo + ROOM, 0.0, ROOM_HEIGHT), grey)]
    return [
        _panel(f"{name}_a", quad(lo, mid - w / 2, 0.0, ROOM_HEIGHT), grey),
        _panel(f"{name}_b", quad(mid + w / 2, lo + ROOM, 0.0, ROOM_HEIGHT), grey),
        _panel(f"{name}_top", quad(mid - w / 2, mid + w / 2, h, ROOM_HEIGHT), grey),
    ]


def _door(axis: int, at: float, lo: float) -> np.ndarray:
    w, h = DOOR
    mid = lo + ROOM / 2
    pts = [[mid - w / 2, 0.0], [mid + w / 2, 0.0], [mid + w / 2, h], [mid - w / 2, h]]
    return np.array([[at, y, u] if axis == 0 else [u, y, at] for u, y in pts])


def rooms_scene(rows: int = 3, cols: int = 4) -> Scene:
    """``rows`` x ``cols`` closed rooms joined by doors, furniture in each (module
    docstring); the cells are the rooms' boxes, the portals their doors."""
    rng = np.random.default_rng(6)
    box = meshes.cube(1.0)
    cells = tuple(
        Cell(f"room_{r}_{c}", np.array([c * ROOM, 0.0, r * ROOM]),
             np.array([(c + 1) * ROOM, ROOM_HEIGHT, (r + 1) * ROOM]))
        for r in range(rows) for c in range(cols)
    )  # fmt: skip
    draws: list[Mesh] = []
    portals: list[Portal] = []
    for r in range(rows):
        for c in range(cols):
            x0, z0, here = c * ROOM, r * ROOM, r * cols + c
            x1, z1 = x0 + ROOM, z0 + ROOM
            floor = [[x0, 0.0, z0], [x0, 0.0, z1], [x1, 0.0, z1], [x1, 0.0, z0]]
            draws.append(_panel(f"floor_{r}_{c}", floor, (0.55, 0.45, 0.35)))
            ceiling = [[x, ROOM_HEIGHT, z] for x, _, z in floor]
            draws.append(_panel(f"ceiling_{r}_{c}", ceiling, (0.9, 0.9, 0.9)))
            # The walls at the low x and low z sides (the shared ones), and the outer rims.
            door_x = c > 0 and (r + c) % 3 != 0
            door_z = r > 0 and (r + 2 * c) % 4 != 3
            draws += _wall(f"wall_x_{r}_{c}", 0, x0, z0, door_x)
            draws += _wall(f"wall_z_{r}_{c}", 2, z0, x0, door_z)
            if door_x:
                portals.append(Portal((here - 1, here), _door(0, x0, z0)))
            if door_z:
                portals.append(Portal((here - cols, here), _door(2, z0, x0)))
            if c == cols - 1:
                draws += _wall(f"wall_x_{r}_{c + 1}", 0, x1, z0, False)
            if r == rows - 1:
                draws += _wall(f"wall_z_{r + 1}_{c}", 2, z1, x0, False)
            for k in range(4):
                size = rng.uniform([0.5, 0.4, 0.5], [1.6, 1.5, 1.6])
                # One a quadrant, off the lines from door to door.
                corner = np.array([x0 + 1.0 + 4.0 * (k % 2), 0.0, z0 + 1.0 + 4.0 * (k // 2)])
                at = corner + rng.uniform([0.0, 0.0, 0.0], [1.5, 0.0, 1.5])
                at[1] = size[1] / 2
                r_, g_, b_ = (float(x) for x in rng.uniform(0.3, 0.9, 3))
                draws.append(Mesh(f"box_{r}_{c}_{k}", box.positions, box.indices,
                                  normals=box.normals,
                                  world_from_model=translate(at) @ scale(size),
                                  material=Material(shading="lambert", color=(r_, g_, b_, 1.0),
                                                    ambient=0.35)))  # fmt: skip
    return Scene(
        name="rooms",
        camera=_camera([1.0, 1.6, 1.5], [14.0, 1.0, 9.0], 70.0, 0.2, 100.0),
        meshes=tuple(draws),
        lights=(Light("directional", (-0.3, -1.0, -0.5)),),
        state=State(cull="back", clear_color=(0.1, 0.1, 0.12, 1.0)),
        cells=cells,
        portals=tuple(portals),
    )


_BUILDERS: dict[str, Callable[[], Scene]] = {
    "city": city_scene,
    "icosphere": icosphere_scene,
    "layers": layers_scene,
    "near_plane": near_plane_scene,
    "rooms": rooms_scene,
    "small_triangles": small_triangles_scene,
    "terrain": terrain_scene,
    "textured": textured_scene,
    "textured_levels": lambda: textured_scene(levels=True),
    "wall": wall_scene,
    **antialiasing.SCENES,
    **shadows.SCENES,
}


def builtin_scene(name: str) -> Scene:
    """The built-in scene ``name`` (see the module docstring).

    Raises:
        SceneError: ``name`` is not one of :func:`builtin_names`.
    """
    if name in _BUILDERS:
        return _BUILDERS[name]()
    if name in toml_names():
        file = resources.files("rtgp_lab.scene").joinpath("builtin", f"{name}.toml")
        with resources.as_file(file) as path:
            return load_toml(path)
    raise SceneError(
        "<builtin>",
        "name",
        f"a built-in scene name ({', '.join(builtin_names())}) or a path to a .toml file",
        repr(name),
    )
