"""The trace schema: levels, tables and the meaning of every column.

A column is described by (dtype, space or unit, meaning). Vector quantities are split into
scalar columns with suffixes (``clip_x .. clip_w``; barycentrics ``b0 .. b2``; per-corner
values ``X0 .. X2``). Window coordinates are y up with integer pixel indices; ``row`` is the
image row counted from the top.
"""

from __future__ import annotations

#: 2: mesh arrays of the scene stored as .npy members beside meta.json (1: as JSON lists;
#: a version-1 reader would misread them, so the version says so). 3: texture_samples has
#: the EWA filter's columns (ewa_a .. ewa_sum_w); a version-2 trace lacks them. 4: fragments
#: leaves out its DERIVED columns, merge's stencil columns are uint8, and multisampled
#: frames have a samples table. 5: a frame with shadow-mapped lights holds its depth passes
#: (meta ``passes``: each pass's own meta; members ``passes/K/TABLE/COLUMN.npy``) and a
#: shadow table, and a depth pass's meta its ``polygon_offset``. 6: the passes a scene
#: declares are sections too (their meta ``pass``: name and kind), and a post pass's
#: fragments a post table. 7: fragments and merge leave out frag_id when their rows are the
#: fragments 0, 1, 2, ... (ROW_NUMBERS); a version-6 reader would find it missing. 8:
#: an unfiltered single-sampled trace leaves out its fragments' piece_id, x, y and merge's
#: x, y (DERIVED: its rows are every fragment in primitive order, as rasterization makes
#: them), and of a frame without lit or mapped draws its float colours. 9: texture_samples'
#: integer columns are int32, an unfiltered single-sampled forward trace leaves out its
#: frag_id and draw_id (DERIVED), and textured draws do not keep a frame's float colours
#: from being derived.
SCHEMA_VERSION = 9
FORMAT = "rtgp-trace"
#: Octave columns of procedural_samples (scene/model.py's MAX_OCTAVES; the test of the
#: procedural materials checks that the two agree).
MAX_OCTAVES = 8

LEVELS: tuple[str, ...] = ("off", "counters", "primitives", "fragments")


def level_index(level: str) -> int:
    """Position of a trace level in LEVELS (higher records more)."""
    return LEVELS.index(level)


def _xyz(prefix: str, space: str, what: str, comps: str = "xyz") -> dict[str, tuple[str, str, str]]:
    return {f"{prefix}_{c}": ("float64", space, f"{what}, {c}") for c in comps}


def _corners(prefix: str, dtype: str, space: str, what: str) -> dict[str, tuple[str, str, str]]:
    return {f"{prefix}{k}": (dtype, space, f"{what} of corner {k}") for k in range(3)}


def _sample_head(helpers: str) -> dict[str, tuple[str, str, str]]:
    """The first columns of a per-fragment samples table: frag_id, draw_id, helpers."""
    return {
        "frag_id": ("int64", "id", "fragment"),
        "draw_id": ("int32", "id", "draw"),
        "helpers": ("int8", "", helpers),
    }


def _texture_samples() -> dict[str, tuple[str, str, str]]:
    """Columns of the texture_samples table (rtgp_lab/texture/sample.py, docs/conformance.md
    R9–R12)."""
    cols = _sample_head("helper pixels in the fragment's 2x2 quad (evaluated, not drawn)")
    cols |= {
        "u": ("float64", "uv", "texture coordinate s (perspective-correct)"),
        "v": ("float64", "uv", "texture coordinate t (perspective-correct)"),
        "dudx": ("float64", "uv/px", "∂s/∂x, right − left of the quad's lower-left pixel"),
        "dvdx": ("float64", "uv/px", "∂t/∂x"),
        "dudy": ("float64", "uv/px", "∂s/∂y, upper − lower of the quad's lower-left pixel"),
        "dvdy": ("float64", "uv/px", "∂t/∂y"),
        "rho": ("float64", "texel/px", "ρ = max(|∂(u,v)/∂x|, |∂(u,v)/∂y|) in level-0 texels"),
        "lam_raw": ("float64", "level", "λ = log2 ρ (exact) or ½·fastlog2(ρ²) (llvmpipe)"),
        "lam": ("float64", "level", "λ' = clamp(λ + bias, min_lod, max_lod)"),
        "magnified": ("bool", "", "λ' ≤ 0: the magnification filter on level 0"),
        "level_a": ("int32", "level", "first level read"),
        "level_b": ("int32", "level", "second level read (= level_a without a blend)"),
        "weight": ("float64", "", "trilinear weight of level_b, frac(λ')"),
        "n_probes": ("int32", "", "anisotropic probes N along the major axis (1: isotropic)"),
    }
    for lv in "ab":
        for name, what in (("i0", "texel column i0"), ("j0", "texel row j0"),
                           ("i1", "texel column i1"), ("j1", "texel row j1")):  # fmt: skip
            cols[f"{name}_{lv}"] = (
                "int32", "texel",
                f"{what} on level_{lv}, wrapped (−1 border; EWA: its bounding box's corner)",
            )  # fmt: skip
        cols[f"alpha_{lv}"] = ("float64", "", f"bilinear weight α along u on level_{lv}")
        cols[f"beta_{lv}"] = ("float64", "", f"bilinear weight β along v on level_{lv}")
    for c in "rgba":
        cols[c] = ("float64", "texel", f"sampled value, {c}")
    # llvmpipe's anisotropic EWA filter (texture/ewa.py); 0 where it did not run.
    ellipse = "of the ellipse A·U² + B·U·V + C·V² ≤ F in level texels"
    cols["ewa_a"] = ("float64", "", f"A = v_x² + v_y² + 1 {ellipse}")
    cols["ewa_b"] = ("float64", "", "B = −2·(u_x·v_x + u_y·v_y)")
    cols["ewa_c"] = ("float64", "", "C = u_x² + u_y² + 1")
    cols["ewa_f"] = ("float64", "", "F = A·C − B²/4")
    cols["ewa_texels"] = ("int32", "", "texels with a weight w = LUT[⌊1023·Q/F⌋] > 0")
    cols["ewa_sum_w"] = ("float64", "", "Σ w, the normalization of Σ w·τ / Σ w")
    return cols


def _procedural_samples() -> dict[str, tuple[str, str, str]]:
    """Columns of the procedural_samples table (rtgp_lab/pipeline/procedural.py)."""
    cols = _sample_head("helper pixels in the fragment's 2x2 quad (evaluated, not drawn)")
    cols |= _xyz("q", "pattern", "q = scale · coordinate (z = 0 for uv)")
    cols |= _xyz("dqdx", "pattern/px", "∂q/∂x, right − left of the quad's lower-left pixel")
    cols |= _xyz("dqdy", "pattern/px", "∂q/∂y, upper − lower of the quad's lower-left pixel")
    cols["width"] = ("float64", "pattern/px", "filter width max_k (|∂q_k/∂x| + |∂q_k/∂y|)")
    cols["mask"] = ("float64", "", "the pattern's mask m in [0, 1]")
    for i in range(MAX_OCTAVES):
        cols[f"octave_{i}"] = ("float64", "", f"octave {i}'s weighted noise term (0 if unused)")
    for c in "rgba":
        cols[c] = ("float64", "", f"mix(color_a, color_b, m), {c}")
    return cols


def _environment_samples() -> dict[str, tuple[str, str, str]]:
    """Columns of the environment_samples table (rtgp_lab/pipeline/environment.py)."""
    cols = _sample_head("always 0 (the lookup reads no quad neighbours)")
    cols |= _xyz("n", "world", "unit normal n, renormalized after interpolation")
    cols |= _xyz("v", "world", "unit vector v from the fragment to the eye")
    cols |= _xyz("dir", "world", "lookup direction r = reflect(−v, n) or refract(−v, n, 1/ior)")
    cols["face"] = ("int8", "enum", "cube face of r: +x, −x, +y, −y, +z, −z (GL Table 8.19)")
    cols["s"] = ("float64", "face", "face coordinate s = ½(sc/|ma| + 1)")
    cols["t"] = ("float64", "face", "face coordinate t = ½(tc/|ma| + 1)")
    for c in "rgba":
        cols[c] = ("float64", "", f"the sampled environment colour, {c}")
    return cols


def _lighting() -> dict[str, tuple[str, str, str]]:
    """Columns of the lighting table (rtgp_lab/pipeline/lighting.py): one row per fragment
    of a BRDF-shaded draw and per light sample (a hemisphere light: one row, l its up
    axis, diffuse ρ/π, D, F, G and specular 0, a = ½(1 + n·up), contribution ρ·H(n))."""
    cols = _sample_head("always 0 (lighting reads no quad neighbours)")
    cols |= {
        "light": ("int32", "id", "light index in the scene"),
        "sample": ("int32", "id", "sample of the light (area lights; 0 for the others)"),
    }
    cols |= _xyz("n", "world", "unit normal n (interpolated, renormalized)")
    cols |= _xyz("l", "world", "unit direction to the light (sample)")
    cols |= _xyz("v", "world", "unit direction to the eye")
    cols |= _xyz("h", "world", "half vector normalize(l + v)")
    for a, b in (("n", "l"), ("n", "v"), ("n", "h"), ("v", "h")):
        cols[f"{a}_dot_{b}"] = ("float64", "", f"{a}·{b}")
    rgb = "rgb"
    cols |= _xyz("diffuse", "1/sr", "the BRDF's diffuse part", rgb)
    cols["D"] = ("float64", "1/sr", "microfacet distribution D(h) (the lobe of empirical BRDFs)")
    cols |= _xyz("F", "", "Fresnel F(v·h) (1 for empirical lobes)", rgb)
    cols["G"] = ("float64", "", "shadowing-masking G(l, v) (1 for empirical lobes)")
    cols |= _xyz("specular", "1/sr", "the BRDF's specular part", rgb)
    cols["attenuation"] = ("float64", "", "distance, cone and area-sample factor a")
    cols["shadow"] = ("float64", "", "shadow factor s (the shadow table's visibility; 1: none)")
    cols |= _xyz("contribution", "linear", "π·I·a·s·f·max(n·l, 0)", rgb)
    return cols


def _surface_samples() -> dict[str, tuple[str, str, str]]:
    """Columns of the surface_samples table (rtgp_lab/pipeline/surface.py): one row per
    fragment of a draw with a normal, bump or parallax map."""
    cols = _sample_head("helper pixels in the fragment's 2x2 quad (evaluated, not drawn)")
    cols |= {
        "kind": ("int8", "enum", "1 normal map, 2 bump map, 3 parallax map"),
        "u": ("float64", "uv", "texture coordinate u the map is read at"),
        "v": ("float64", "uv", "texture coordinate v"),
    }
    cols |= _xyz("n0", "world", "N, the interpolated normal renormalized (before the map)")
    cols |= _xyz("t", "world", "T' = normalize(T − (N·T) N), the interpolated tangent")
    cols["w"] = ("float64", "", "handedness: B' = w·(N × T')")
    for c in "rgba":
        cols[f"map_{c}"] = ("float64", "texel", f"the map at uv, {c}")
    for name, what in (("h_i1", "uv + (1/W, 0)"), ("h_i0", "uv − (1/W, 0)"),
                       ("h_j1", "uv + (0, 1/H)"), ("h_j0", "uv − (0, 1/H)")):  # fmt: skip
        cols[name] = ("float64", "texel", f"bump: the height h (r) at {what}, 0 otherwise")
    cols["dh_di"] = ("float64", "1/texel", "bump: ∂h/∂i = ½(h_i1 − h_i0)")
    cols["dh_dj"] = ("float64", "1/texel", "bump: ∂h/∂j = ½(h_j1 − h_j0)")
    cols |= _xyz("view_ts", "tangent", "parallax: V_ts = TBNᵀ·normalize(eye − X), 0 otherwise")
    cols["shift_u"] = ("float64", "uv", "parallax: uv' − uv = (scale·map_a + bias)·V_ts.xy/V_ts.z")
    cols["shift_v"] = ("float64", "uv", "parallax: the shift along v")
    for c in "rgba":
        cols[f"shifted_{c}"] = ("float64", "texel", f"parallax: the map at uv', {c}")
    cols |= _xyz("n", "world", "n', the perturbed normal the fragment is lit with")
    return cols


#: table -> column -> (dtype, space / unit, meaning)
TABLES: dict[str, dict[str, tuple[str, str, str]]] = {
    "vertices": {
        "vertex_id": ("int64", "id", "global vertex id (draw's base + local index)"),
        "draw_id": ("int32", "id", "draw (mesh) the vertex belongs to"),
        "local_id": ("int64", "id", "index of the vertex inside its mesh"),
        **_xyz("model", "model", "model-space position (homogeneous)", "xyzw"),
        **_xyz("world", "world", "world = world_from_model · model"),
        **_xyz("view", "view", "view = view_from_world · world"),
        **{
            f"clip_{c}": ("float32", "clip", f"clip = clip_from_model · model, {c}") for c in "xyzw"
        },
        **_xyz("ndc", "NDC", "ndc = clip.xyz / clip.w (meaningless when w <= 0)"),
        **_xyz("window", "window", "window = window_from_ndc · ndc (y up)"),
    },
    "primitives": {
        "prim_id": ("int64", "id", "global primitive id, in draw order"),
        "draw_id": ("int32", "id", "draw (mesh) of the triangle"),
        "local_id": ("int64", "id", "triangle index inside its mesh"),
        **_corners("v", "int64", "id", "global vertex id"),
        **_corners(
            "outcode",
            "uint8",
            "bits",
            "outcode (bit k: outside plane k of right, left, top, bottom, near, far)",
        ),
        "status": (
            "int8",
            "enum",
            "0 accepted, 1 clipped, 2 rejected (outside one plane), "
            "3 non-finite, 4 culled in eye space",
        ),
        "eye_facing": ("float64", "view", "(p1 − p0) × (p2 − p0) · (eye − p0) in eye space"),
    },
    "clip_vertices": {
        "cv_id": ("int64", "id", "polygon vertex id"),
        "prim_id": ("int64", "id", "triangle being clipped"),
        "vertex_id": ("int64", "id", "original vertex (−1: created by clipping)"),
        "plane": (
            "int8",
            "enum",
            "plane that created it, an index into PLANES: right, left, "
            "top, bottom, near, far (−1: original corner)",
        ),
        "t": ("float64", "", "P = N + t·(F − N), N the edge's endpoint nearer the plane"),
        **{f"clip_{c}": ("float32", "clip", f"clip position, {c}") for c in "xyzw"},
        **_corners("b", "float64", "barycentric", "perspective barycentric against original"),
    },
    "setup": {
        "piece_id": ("int64", "id", "triangle handed to the rasterizer"),
        "prim_id": ("int64", "id", "original triangle"),
        "status": (
            "int8",
            "enum",
            "0 rasterized, 1 culled, 2 degenerate (snapped area 0), 3 off-screen",
        ),
        "facing": ("int8", "", "+1 counter-clockwise (front), −1 clockwise, 0 degenerate"),
        "area2": ("int64", "2^-2b px²", "twice the snapped signed area, absolute value"),
        **_corners("cv", "int64", "id", "polygon vertex (−1: unclipped triangle)"),
        **_corners("wx", "float32", "window", "window x (setup order)"),
        **_corners("wy", "float32", "window", "window y (setup order)"),
        **_corners("wz", "float32", "window", "window depth (setup order)"),
        **_corners("iw", "float64", "1/clip", "1 / w_clip (setup order; perspective weights)"),
        **_corners("X", "int64", "2^-b px", "snapped x − ½ px"),
        **_corners("Y", "int64", "2^-b px", "snapped y − ½ px"),
        **_corners("A", "int64", "", "edge function x coefficient (edge opposite)"),
        **_corners("B", "int64", "", "edge function y coefficient (edge opposite)"),
        **_corners("C", "int64", "", "edge function constant (edge opposite)"),
        **_corners("bias", "int64", "", "tie-rule bias (0 owns samples on the edge, −1 not)"),
        "x0": ("int64", "px", "bounding box left pixel"),
        "y0": ("int64", "px", "bounding box bottom pixel"),
        "x1": ("int64", "px", "bounding box right pixel (inclusive)"),
        "y1": ("int64", "px", "bounding box top pixel (inclusive)"),
    },
    "fragments": {
        "frag_id": ("int64", "id", "fragment id, in primitive order"),
        "piece_id": ("int64", "id", "piece that produced it"),
        "prim_id": ("int64", "id", "original triangle"),
        "draw_id": ("int32", "id", "draw"),
        "x": ("int32", "px", "window pixel x"),
        "y": ("int32", "px", "window pixel y (up)"),
        "row": ("int32", "px", "image row from the top (H − 1 − y)"),
        "z": ("float32", "window", "window depth Σ λ_k z_k"),
        **_corners("lam", "float64", "barycentric", "screen-space weight inside the piece"),
        **_corners("b", "float64", "barycentric", "screen-space barycentric vs original"),
        **_corners("p", "float64", "barycentric", "perspective-correct barycentric vs original"),
        **{f"color_{c}": ("float64", "linear", f"shaded colour, {c}") for c in "rgba"},
    },
    "merge": {
        "frag_id": ("int64", "id", "fragment"),
        "x": ("int32", "px", "window pixel x"),
        "y": ("int32", "px", "window pixel y (up)"),
        "depth": ("uint32", "D24", "fragment depth in the buffer's fixed point"),
        "depth_before": ("uint32", "D24", "stored depth before the test"),
        "depth_pass": ("bool", "", "depth test passed (true when the test is off)"),
        "stencil_pass": ("bool", "", "stencil test passed"),
        "stencil_before": ("uint8", "", "stencil before"),
        "stencil_after": ("uint8", "", "stencil after"),
        **{f"src_{c}": ("uint8", "unorm8", f"source colour, {c}") for c in "rgba"},
        **{f"before_{c}": ("uint8", "unorm8", f"destination colour before, {c}") for c in "rgba"},
        **{f"after_{c}": ("uint8", "unorm8", f"colour after, {c}") for c in "rgba"},
        "written": ("bool", "", "colour (and depth) written"),
    },
    "texture_samples": _texture_samples(),
    "procedural_samples": _procedural_samples(),
    "environment_samples": _environment_samples(),
    # Multisampled frames only (pipeline/multisample.py): every covered sample's merge.
    "samples": {
        "frag_id": ("int64", "id", "fragment"),
        "sample": ("int64", "index", "sample k of the pixel (docs/conformance.md R16)"),
        "mask": ("int64", "bits", "the fragment's coverage mask (bit k: sample k covered)"),
        "x": ("int32", "px", "window pixel x"),
        "y": ("int32", "px", "window pixel y (up)"),
        "z": ("float32", "window", "window depth Σ λ_m z_m at the sample"),
        "depth": ("uint32", "D24", "sample depth in the buffer's fixed point"),
        "depth_before": ("uint32", "D24", "stored sample depth before the test"),
        "depth_pass": ("bool", "", "depth test passed at the sample"),
        "stencil_pass": ("bool", "", "stencil test passed at the sample"),
        "stencil_before": ("uint8", "", "sample stencil before"),
        "stencil_after": ("uint8", "", "sample stencil after"),
        **{f"before_{c}": ("uint8", "unorm8", f"sample colour before, {c}") for c in "rgba"},
        **{f"after_{c}": ("uint8", "unorm8", f"sample colour after, {c}") for c in "rgba"},
        "written": ("bool", "", "sample colour (and depth) written"),
    },
    "lighting": _lighting(),
    # Shadow-map lookups (pipeline/shadow.py): one row per fragment and shadowed light.
    "shadow": {
        "frag_id": ("int64", "id", "fragment"),
        "draw_id": ("int32", "id", "draw"),
        "helpers": ("int8", "", "always 0 (the lookup reads no quad neighbours)"),
        "light": ("int32", "id", "light index in the scene"),
        "u": ("float64", "uv", "light-space s of the (normal-offset) point, window x / size"),
        "v": ("float64", "uv", "light-space t, window y / size"),
        "ref": ("float64", "window", "the point's light-space window depth r"),
        "bias": ("float64", "window", "constant bias subtracted from r"),
        "compared": ("float64", "window", "compared depth d = clamp(r − bias, 0, 1)"),
        "texel_i": ("int64", "texel", "first tap's column (the nearest texel or i0)"),
        "texel_j": ("int64", "texel", "first tap's row (y up)"),
        "stored": ("float64", "window", "the map's depth D at the first tap"),
        "taps": ("int32", "", "texels compared (1 nearest, 4 hardware, k² pcf, k poisson)"),
        "lit_taps": ("int32", "", "taps with d ≤ D"),
        "visibility": ("float64", "", "s: the filter's weighted lit fraction"),
    },
    "surface_samples": _surface_samples(),
    # A post pass's effect (pipeline/post.py): one row per fragment of the full-screen quad.
    "post": {
        "frag_id": ("int64", "id", "fragment"),
        "draw_id": ("int32", "id", "draw"),
        "helpers": ("int8", "", "always 0 (texelFetch reads no quad neighbours)"),
        **{f"in_{c}": ("float64", "unit", f"input colour texel at the pixel, {c}") for c in "rgba"},
        "depth": ("float64", "window", "input depth texel z at the pixel"),
        "distance": ("float64", "view", "eye-space depth d = −z_v / w_v of z"),
        "factor": ("float64", "", "fog f = exp(−ρ·d); ssao f = 1 − AO"),
    },
    # A frame rendered with view-frustum culling (pipeline/cull.py), a row per draw.
    "culling": {
        "draw_id": ("int32", "id", "draw (mesh)"),
        "outcome": ("int8", "enum", "0 outside (culled), 1 intersecting, 2 inside the frustum"),
        "plane": (
            "int8",
            "enum",
            "frustum plane it is outside: left, right, bottom, top, near, far (−1: none)",
        ),
        "node": ("int64", "id", "BVH node that decided its subtree (−1: the draw's own box)"),
        "plane_tests": ("int64", "", "box/plane tests of the draw's own box"),
        "testable": ("bool", "", "false: no finite vertex or w <= 0, never culled"),
        "triangles": ("int64", "", "triangles of the draw (not submitted when culled)"),
        "occluder": ("bool", "", "drawn in the occlusion prepass (cull = occlusion)"),
        "occluded": ("bool", "", "hidden behind the prepass's depth: not submitted"),
        "hzb_depth": ("float64", "window", "the HZB's farthest depth it was tested against"),
        "portal_culled": ("bool", "", "culled by the portals (cull = portals)"),
        "cell": ("int64", "id", "cell whose portal rectangle decided (−1: none)"),
    },
    # A frame rendered with cull = portals (pipeline/portals.py): a row per arrival that
    # narrowed or widened a cell's screen rectangle, in walk order.
    "portals": {
        "step": ("int32", "index", "arrival, in walk order"),
        "cell": ("int32", "id", "cell reached"),
        "from_cell": ("int32", "id", "cell it was reached from (−1: the eye's cell)"),
        "portal": ("int32", "id", "portal crossed (−1: the eye's cell)"),
        "depth": ("int32", "", "portals crossed to first reach the cell"),
        "x0": ("float64", "ndc", "the cell's rectangle after the arrival, left"),
        "x1": ("float64", "ndc", "right"),
        "y0": ("float64", "ndc", "bottom"),
        "y1": ("float64", "ndc", "top"),
    },
}

#: Columns a trace does not store but computes when they are first read, from the stored
#: ones and the frame's geometry (the pipeline's own equations, ``Trace`` docstring): a
#: fragment's barycentrics are 72 of the ~160 bytes its rows would take. Which piece and
#: pixel a fragment is (piece_id, x, y: 16 bytes) an unfiltered single-sampled trace leaves
#: to rasterization; a filtered or multisampled one stores them (its rows are not every
#: fragment rasterization makes, in its order). Its float colours (32 bytes) such a trace
#: of a frame without lit draws leaves out: each is its vertex colour at its weights, for a
#: textured draw times its texture sample's r, g, b, a (pipeline/frame.py's
#: ``_colour_derivable``). Its texture samples, a row for every fragment of its textured
#: draws in order, leave out their frag_id and draw_id (12 bytes a sample).
_WEIGHTS = tuple(f"{n}{k}" for n in ("lam", "b", "p") for k in range(3))
#: A fragment's float colour columns, which the trace of a frame without lit draws derives.
COLOURS = tuple(f"color_{c}" for c in "rgba")
DERIVED: dict[str, tuple[str, ...]] = {
    "fragments": ("piece_id", "x", "y", "prim_id", "draw_id", "row", *_WEIGHTS, *COLOURS),
    "merge": ("x", "y"),
    "texture_samples": ("frag_id", "draw_id"),
}

#: The column of a table that, where the table leaves it out, is the row number: an
#: unfiltered fragments trace's rows are its fragments in order, so it does not store their
#: ids (8 of the 85 bytes a fragment's rows took). A filtered trace's rows are some of the
#: fragments: it stores their ids.
ROW_NUMBERS: dict[str, str] = {"fragments": "frag_id", "merge": "frag_id"}

#: The lowest level at which each table is recorded.
TABLE_LEVEL: dict[str, str] = {
    "vertices": "primitives",
    "primitives": "primitives",
    "clip_vertices": "primitives",
    "setup": "primitives",
    "fragments": "fragments",
    "merge": "fragments",
    "texture_samples": "fragments",
    "procedural_samples": "fragments",
    "environment_samples": "fragments",
    "samples": "fragments",
    "lighting": "fragments",
    "shadow": "fragments",
    "surface_samples": "fragments",
    "post": "fragments",
}
