"""The scene model: what the application stage hands to the pipeline.

Shapes (n vertices, m triangles):
    Mesh.positions: (n, 3) float64 model space, or (n, 4) homogeneous model coordinates
    Mesh.indices: (m, 3) int64, counter-clockwise front faces
    Mesh.colors: (n, 4) float64 RGBA in [0, 1], or None
    Mesh.normals: (n, 3) float64 model space, or None
    Mesh.uvs: (n, 2) float64, or None
    Mesh.world_from_model, Camera.view_from_world, Camera.clip_from_view: (4, 4) float64

Everything here is frozen: a Scene is a value. The draw order of the frame is the order of
``Scene.meshes`` (draw_id = index), and inside a draw the order of ``Mesh.indices``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Literal

import numpy as np

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.sampler import Sampler

CullMode = Literal["none", "back", "front"]
DepthFunc = Literal[
    "less", "lequal", "greater", "gequal", "equal", "notequal", "always", "never", "false"
]
BlendMode = Literal["none", "alpha", "additive"]
StencilFunc = Literal["never", "less", "lequal", "greater", "gequal", "equal", "notequal", "always"]
StencilOp = Literal["keep", "zero", "replace", "incr", "incr_wrap", "decr", "decr_wrap", "invert"]
Shading = Literal[
    "auto", "unlit", "flat", "gouraud", "lambert", "blinn_phong", "phong", "ggx", "beckmann",
    "cook_torrance", "ward", "oren_nayar", "minnaert", "ashikhmin_shirley",
]  # fmt: skip

CULL_MODES: tuple[str, ...] = ("none", "back", "front")
DEPTH_FUNCS: tuple[str, ...] = (
    "less",
    "lequal",
    "greater",
    "gequal",
    "equal",
    "notequal",
    "always",
    "never",
    "false",
)
BLEND_MODES: tuple[str, ...] = ("none", "alpha", "additive")
STENCIL_FUNCS: tuple[str, ...] = (
    "never",
    "less",
    "lequal",
    "greater",
    "gequal",
    "equal",
    "notequal",
    "always",
)
STENCIL_OPS: tuple[str, ...] = (
    "keep",
    "zero",
    "replace",
    "incr",
    "incr_wrap",
    "decr",
    "decr_wrap",
    "invert",
)
#: Shadings that evaluate a BRDF of ``rtgp_lab.shading`` per fragment and per light
#: (``pipeline/lighting.py``); ``lambert`` is one of them in a scene with BRDF-only lights.
BRDF_SHADINGS: tuple[str, ...] = (
    "phong", "ggx", "beckmann", "cook_torrance", "ward", "oren_nayar", "minnaert",
    "ashikhmin_shirley",
)  # fmt: skip
SHADINGS: tuple[str, ...] = (
    "auto", "unlit", "flat", "gouraud", "lambert", "blinn_phong", *BRDF_SHADINGS
)  # fmt: skip
LIGHT_KINDS: tuple[str, ...] = ("directional", "point", "spot", "area", "hemisphere")
AREA_SHAPES: tuple[str, ...] = ("rect", "sphere")
#: Samples an area light may take per fragment.
MAX_AREA_SAMPLES = 256
#: Lights a scene may have: as many as the shaders take (pipeline/shade.py and the GL
#: reference's uniform arrays).
MAX_LIGHTS = 8
#: Shadow map filters (pipeline/shadow.py) and the largest map side (llvmpipe's
#: GL_MAX_TEXTURE_SIZE).
SHADOW_FILTERS: tuple[str, ...] = ("nearest", "hardware", "pcf", "poisson")
MAX_SHADOW_SIZE = 8192
#: The light kinds a shadow map is made for (one light-space camera each).
SHADOW_KINDS: tuple[str, ...] = ("directional", "spot")
SURFACE_KINDS: tuple[str, ...] = ("normal", "bump", "parallax")
PROCEDURAL_PATTERNS: tuple[str, ...] = ("checker", "stripes", "marble", "wood", "noise", "cells")
PROCEDURAL_SPACES: tuple[str, ...] = ("uv", "object", "world")
#: Octaves a procedural material may sum (the GLSL twin unrolls at most this many).
MAX_OCTAVES = 8
#: The generated cube maps an environment-mapped material may reflect (``gi/skies.py``).
ENVIRONMENT_MAPS: tuple[str, ...] = ("sky", "checker")
ENVIRONMENT_MODES: tuple[str, ...] = ("reflect", "refract", "sphere")
#: Largest face side of a generated environment cube map.
MAX_ENVIRONMENT_SIZE = 1024
#: The kinds of a declared pass (pipeline/passes.py), the attachments a later pass may
#: sample, the post passes' effects (pipeline/post.py) and the largest pass side
#: (llvmpipe's GL_MAX_TEXTURE_SIZE: an attachment becomes a texture).
PASS_KINDS: tuple[str, ...] = ("color", "depth", "gbuffer", "post")
ATTACHMENTS: tuple[str, ...] = ("color", "depth", "albedo", "normal", "position", "material")
#: The attachments each kind of pass a mesh may sample has.
PASS_ATTACHMENTS: dict[str, tuple[str, ...]] = {"color": ("color", "depth"), "depth": ("depth",),
                                                "gbuffer": ATTACHMENTS}  # fmt: skip
POST_EFFECTS: tuple[str, ...] = ("fog", "ssao")
MAX_PASS_SIZE = 8192


def _identity() -> np.ndarray:
    return np.eye(4)


@dataclass(frozen=True, eq=False)
class MaterialTexture:
    """A material's texture: texels, sampler state and where they came from.

    Attributes:
        texture: the levels (``rtgp_lab.texture.Texture``).
        sampler: wrap modes, filters, LOD settings (``rtgp_lab.texture.Sampler``).
        source: the JSON-ready description of the texels' origin (``image`` / ``levels``
            paths, ``mipmaps``, ``srgb``), empty for textures built in code (written
            embedded by ``to_dict``; see ``scene/texture_table.py``).
    """

    texture: Texture
    sampler: Sampler
    source: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class MaterialProcedural:
    """A pattern computed per fragment (``pipeline/procedural.py``); its mask m ∈ [0, 1]
    mixes ``color_a`` (m = 0) and ``color_b`` (m = 1), and the result modulates the
    fragment's colour as a texel would.

    Attributes:
        pattern: one of PROCEDURAL_PATTERNS.
        space: the coordinate the pattern is a function of: the mesh's ``uv`` (2-D), its
            ``object`` (model) position or its ``world`` position (3-D).
        scale: pattern cells per unit of that coordinate: q = scale · coordinate.
        octaves: noise octaves of marble, wood and noise (1 … MAX_OCTAVES).
        filtered: antialias with the quad derivatives of q (box-filtered checker and
            stripes; noise octaves finer than two pixels faded out).
        color_a, color_b: RGBA.
    """

    pattern: Literal["checker", "stripes", "marble", "wood", "noise", "cells"]
    space: Literal["uv", "object", "world"] = "uv"
    scale: float = 8.0
    octaves: int = 4
    filtered: bool = True
    color_a: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    color_b: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 1.0)


@dataclass(frozen=True, eq=False)
class MaterialSurface:
    """A map that perturbs the shading normal before lighting (``pipeline/surface.py``,
    the equations of ``texture/mapping.py``), in the tangent frame of the mesh's uvs.

    Attributes:
        kind: ``normal``: the map's rgb is a tangent-space normal, n' = TBN·(2·rgb − 1);
            ``bump``: the map's r is a height h, n' = N − s·(∂h/∂i·T + ∂h/∂j·B) with the
            central differences ∂h/∂i, ∂h/∂j over one texel of level 0; ``parallax``: the
            map's rgb a normal and a a height h, uv' = uv + (scale·h + bias)·V_ts.xy/V_ts.z,
            the normal map and the material texture read at uv'.
        map: the texels and sampler of the normal or height map.
        strength: s of ``bump`` (height units per texel; 0 leaves N as it is).
        scale, bias: ``parallax``'s height scale and offset (uv units).
    """

    kind: Literal["normal", "bump", "parallax"]
    map: MaterialTexture
    strength: float = 1.0
    scale: float = 0.04
    bias: float = -0.02


@dataclass(frozen=True)
class MaterialEnvironment:
    """An environment the fragment reflects or refracts (``pipeline/environment.py``): per
    fragment, with n the unit normal and v the unit vector to the eye,

        r = reflect(−v, n)   or   refract(−v, n, 1/ior)

    the cube map is sampled along r (LINEAR, no mipmaps, seamless as asked); ``sphere``
    reflects through a sphere map of the same environment instead (its picture in a mirror
    ball seen along the camera's −z: r in eye space, (s, t) of ``gi/envmap.sphere_map_st``).
    The shaded colour becomes rgb = (1 − mix)·rgb + mix·env.rgb (alpha kept).

    Attributes:
        map: one of ENVIRONMENT_MAPS, generated at ``size`` × ``size`` texels a face (a
            sphere map at 2·size × 2·size).
        mode: one of ENVIRONMENT_MODES.
        ior: index of refraction (≥ 1: light enters the denser medium, so refract never
            reflects totally); used by ``refract``.
        mix: the environment's weight in [0, 1] (1: a perfect mirror or lens).
        seamless: GL_TEXTURE_CUBE_MAP_SEAMLESS.
    """

    map: Literal["sky", "checker"]
    size: int = 64
    mode: Literal["reflect", "refract", "sphere"] = "reflect"
    ior: float = 1.5
    mix: float = 1.0
    seamless: bool = True


@dataclass(frozen=True, eq=False)
class MaterialPost:
    """A post pass's effect (``pipeline/post.py``): what the full-screen quad of a post pass
    draws at each pixel from the texels of its input's attachments at that pixel
    (``texelFetch``: no filtering). The runner writes it (pipeline/passes.py).

    Attributes:
        effect: one of POST_EFFECTS.
        color: the input's colour attachment (rgba8).
        depth: its depth attachment (float32, window depth in r).
        view_from_clip: (4, 4) the inverse of the input camera's clip_from_view (the
            window depth's eye-space distance).
        fog_color: ``fog``'s linear RGB.
        density: ``fog``'s density ρ (per world unit).
        occlusion: ``ssao``'s ambient occlusion per pixel (float32, AO in r), made from a
            gbuffer pass's depth and normals by the runner (post.gbuffer_occlusion).
    """

    effect: Literal["fog", "ssao"]
    color: MaterialTexture
    depth: MaterialTexture
    view_from_clip: np.ndarray
    fog_color: tuple[float, float, float] = (0.7, 0.75, 0.8)
    density: float = 0.1
    occlusion: MaterialTexture | None = None


@dataclass(frozen=True)
class Material:
    """How a mesh's fragments are shaded (see ``pipeline/shade.py`` for the equations).

    Attributes:
        shading: ``auto`` is ``unlit`` in a scene without lights and ``blinn_phong`` otherwise.
        color: base RGBA used where the mesh has no per-vertex colours.
        ambient: ambient term k_a, multiplied with the base colour.
        specular: specular weight k_s of Blinn-Phong.
        shininess: Blinn-Phong exponent.
        texture: a texture sampled at the mesh's uvs; the texel multiplies the fragment's
            colour (the base colour before lighting, see ``pipeline/texturing.py``).
        procedural: a pattern computed per fragment, multiplying the colour like a texel
            (``pipeline/procedural.py``); a material has a texture or a pattern, not both.
        environment: a cube map reflected or refracted per fragment and mixed into the
            shaded colour (``pipeline/environment.py``).
        roughness, metallic, f0, ior, anisotropy: the BRDF's parameters (BRDF shadings,
            ``pipeline/lighting.py`` maps them onto ``rtgp_lab.shading.brdf``); f0 None is
            0.04 unless ior is given.
        emission: linear RGB added to the lit colour (BRDF shadings).
        brdf: further parameters of the BRDF by their ``brdf()`` names (``normalization``,
            ``g``, ``nu``, ``sigma``...).
        surface: a normal, bump or parallax map perturbing the normal of per-fragment shadings
            (lambert, blinn_phong, the BRDFs).
        post: a post pass's effect, which replaces the fragment's colour (unlit quads).
    """

    shading: Shading = "auto"
    color: tuple[float, float, float, float] = (1.0, 1.0, 1.0, 1.0)
    ambient: float = 0.1
    specular: float = 0.5
    shininess: float = 32.0
    texture: MaterialTexture | None = None
    procedural: MaterialProcedural | None = None
    environment: MaterialEnvironment | None = None
    roughness: float = 0.5
    metallic: float = 0.0
    f0: float | None = None
    ior: float | None = None
    anisotropy: float = 0.0
    emission: tuple[float, float, float] = (0.0, 0.0, 0.0)
    brdf: tuple[tuple[str, Any], ...] = ()
    surface: MaterialSurface | None = None
    post: MaterialPost | None = None


@dataclass(frozen=True)
class Shadow:
    """A light's shadow map (pipeline/shadow.py).

    Attributes:
        size: the map's side in texels.
        bias: constant depth bias subtracted from the compared depth (window depth units).
        slope_bias: glPolygonOffset(factor, units) of the depth pass: each caster's depth
            moves by factor·max(|∂z/∂x|, |∂z/∂y|) + units·r (r = 1/(2^24 − 1)).
        normal_offset: the receiver's point moves along its normal by this many texels
            (world size of a texel at the point) before it is projected.
        filter: ``nearest`` (one texel), ``hardware`` (GL_LINEAR: 2×2 bilinear weights of
            the four comparisons), ``pcf`` (kernel × kernel texels) or ``poisson``
            (kernel taps of a Poisson disc, kernel/2 texels in radius).
        kernel: the pcf side or the Poisson taps.
    """

    size: int
    bias: float = 0.0
    slope_bias: tuple[float, float] = (2.0, 2.0)
    normal_offset: float = 0.0
    filter: Literal["nearest", "hardware", "pcf", "poisson"] = "nearest"
    kernel: int = 3


@dataclass(frozen=True)
class Light:
    """A light in world space (the equations are ``shading/lights.py``'s).

    Attributes:
        kind: ``directional`` (``vector`` is the direction the light travels), ``point``,
            ``spot`` and ``area`` (``vector`` is its position), or ``hemisphere`` (ambient:
            ``vector`` is the sky's up direction).
        vector: (3,) world space direction or position.
        color: linear RGB (the sky's, for a hemisphere).
        intensity: scale of ``color``.
        attenuation: (constant, linear, quadratic) of 1/(c + l·d + q·d²) (point, spot):
            (1, 0, 0) none, (0, 0, 1) the inverse square law.
        direction: the axis a spot points along, the normal a rect area light emits along.
        inner, outer: a spot's cone half-angles in degrees (full inside inner, none outside
            outer, smoothstep between).
        shape, size, radius, samples: an area light's ``rect`` (size (w, h), spanned around
            ``direction``) or ``sphere`` (radius), sampled at ``samples`` points.
        ground: a hemisphere's ground colour.
        shadow: a directional or spot light's shadow map (None: unshadowed).
    """

    kind: Literal["directional", "point", "spot", "area", "hemisphere"]
    vector: tuple[float, float, float]
    color: tuple[float, float, float] = (1.0, 1.0, 1.0)
    intensity: float = 1.0
    attenuation: tuple[float, float, float] = (1.0, 0.0, 0.0)
    direction: tuple[float, float, float] = (0.0, 0.0, -1.0)
    inner: float = 20.0
    outer: float = 30.0
    shape: Literal["rect", "sphere"] = "rect"
    size: tuple[float, float] = (1.0, 1.0)
    radius: float = 0.5
    samples: int = 16
    ground: tuple[float, float, float] = (0.0, 0.0, 0.0)
    shadow: Shadow | None = None

    @property
    def legacy(self) -> bool:
        """Whether every shading lights with it: directional, or an unattenuated point (the
        lights of Lambert, Blinn-Phong and gouraud in ``pipeline/shade.py``); a shadowed
        light is not (its lookup is per fragment, pipeline/shadow.py)."""
        if self.shadow is not None:
            return False
        return self.kind == "directional" or (
            self.kind == "point" and self.attenuation == (1.0, 0.0, 0.0)
        )


@dataclass(frozen=True)
class StencilState:
    """glStencilFunc / glStencilOp / glStencilMask of the front faces, and of the back
    faces too unless ``back`` is given.

    Attributes:
        back: the back faces' func, ref, mask, ops and write mask
            (glStencilFuncSeparate / glStencilOpSeparate / glStencilMaskSeparate with
            GL_BACK), a StencilState whose own ``enabled`` and ``back`` are not used; None
            is two faces alike. Facing is the window-space winding (GL §14.6.1,
            counter-clockwise front), the one culling uses.
    """

    enabled: bool = False
    func: StencilFunc = "always"
    ref: int = 0
    mask: int = 0xFF
    fail: StencilOp = "keep"
    depth_fail: StencilOp = "keep"
    depth_pass: StencilOp = "keep"
    write_mask: int = 0xFF
    back: StencilState | None = None

    @property
    def back_face(self) -> StencilState:
        """The state the back faces' fragments are tested and updated with."""
        return self if self.back is None else self.back


@dataclass(frozen=True)
class State:
    """Fixed-function state of the frame; defaults are OpenGL's.

    ``depth_test = "false"`` disables the depth test (and with it depth writes, as in GL).
    ``color_mask`` is glColorMask's (red, green, blue, alpha): false keeps the channel's
    stored value (a shadow volume's pass writes none, only stencil).
    """

    cull: CullMode = "none"
    depth_test: DepthFunc = "less"
    depth_write: bool = True
    blend: BlendMode = "none"
    stencil: StencilState = field(default_factory=StencilState)
    color_mask: tuple[bool, bool, bool, bool] = (True, True, True, True)
    clear_color: tuple[float, float, float, float] = (0.0, 0.0, 0.0, 0.0)
    clear_depth: float = 1.0
    clear_stencil: int = 0


@dataclass(frozen=True, eq=False)
class Mesh:
    """One draw: an indexed triangle mesh with its model transform, material and state.

    ``state`` is the fixed-function state of this draw (GL state set before the draw call);
    None means the scene's state. Its clear values are not used (clearing happens once, with
    the scene's).
    """

    name: str
    positions: np.ndarray
    indices: np.ndarray
    colors: np.ndarray | None = None
    normals: np.ndarray | None = None
    uvs: np.ndarray | None = None
    world_from_model: np.ndarray = field(default_factory=_identity)
    material: Material = field(default_factory=Material)
    state: State | None = None


@dataclass(frozen=True, eq=False)
class Camera:
    """The camera as the two matrices the vertex stage needs (OpenGL conventions)."""

    view_from_world: np.ndarray
    clip_from_view: np.ndarray

    @property
    def eye(self) -> np.ndarray:
        """(3,) world-space eye position, the translation of world_from_view (a copy of
        ``_eye``)."""
        return self._eye.copy()

    @cached_property
    def _eye(self) -> np.ndarray:
        """``eye``, computed once: a frame reads it several times (an inverse each, 50 µs
        of a small frame)."""
        return np.linalg.inv(self.view_from_world)[:3, 3]


@dataclass(frozen=True, eq=False)
class Cell:
    """A cell of portal culling (pipeline/portals.py): an axis-aligned box of world space,
    a room whose walls lie in it; what is in it is seen from outside only through its
    portals."""

    name: str
    lo: np.ndarray
    hi: np.ndarray


@dataclass(frozen=True, eq=False)
class Portal:
    """An opening between cells ``cells`` (indices into Scene.cells): a planar convex
    polygon, (k, 3) world-space corners."""

    cells: tuple[int, int]
    corners: np.ndarray


@dataclass(frozen=True, eq=False)
class RenderPass:
    """A pass the scene declares (``[[pass]]``, pipeline/passes.py): drawn before the
    frame (``color``, ``depth``, ``gbuffer``) or after it (``post``); its attachments
    (``NAME.color``, ``NAME.depth``; a gbuffer pass's ``NAME.albedo``, ``.normal``,
    ``.position``, ``.material`` too) become textures of the passes after it.

    Attributes:
        name: unique; ``frame`` is the scene's own draws.
        kind: ``color`` (colour and depth attachments), ``depth`` (depth only: the draws
            unlit and untextured, as a shadow map's pass), ``gbuffer`` (drawn deferred:
            the G-buffer and its lighting pass, pipeline/deferred.py) or ``post`` (a
            full-screen quad running ``effect`` over its input's attachments, at the frame's size).
        camera: the pass's camera (None: the scene's, or the light's).
        light: the index of a directional or spot light whose fitted camera the pass
            takes (shadow.light_camera), or None.
        size: (width, height) of a color or depth pass.
        draws: the names of the meshes it draws (None: every mesh that samples no pass).
        effect, fog_color, density: a post pass's effect and its parameters.
        input: a post pass's input: ``frame`` or an earlier post pass (None: the previous
            one, the frame for the first post pass).
        gbuffer, radius, samples: an ``ssao`` post pass's gbuffer pass (drawn from the
            frame's camera at the frame's size), SSAO radius R and kernel size K (gi/ao.py).
    """

    name: str
    kind: Literal["color", "depth", "gbuffer", "post"]
    camera: Camera | None = None
    light: int | None = None
    size: tuple[int, int] = (256, 256)
    draws: tuple[str, ...] | None = None
    effect: Literal["fog", "ssao"] = "fog"
    fog_color: tuple[float, float, float] = (0.7, 0.75, 0.8)
    density: float = 0.1
    input: str | None = None
    gbuffer: str | None = None
    radius: float = 0.5
    samples: int = 16


@dataclass(frozen=True, eq=False)
class Scene:
    """A whole frame's input: camera, draws (meshes in draw order), lights and state; the
    cells and portals of portal culling, if any; the passes it declares, if any."""

    name: str
    camera: Camera
    meshes: tuple[Mesh, ...]
    lights: tuple[Light, ...] = ()
    state: State = field(default_factory=State)
    cells: tuple[Cell, ...] = ()
    portals: tuple[Portal, ...] = ()
    passes: tuple[RenderPass, ...] = ()

    def draw_state(self, draw_id: int) -> State:
        """The fixed-function state of draw ``draw_id``."""
        return self.meshes[draw_id].state or self.state
