"""The frame runner: calls the stages in order and hands each output to the recorder.

    culled   = cull_objects(scene, settings.cull)  whole draws outside the frustum (cull.py)
    vertices = shade_vertices(scene)              model -> world -> view -> clip, varyings
    prims    = assemble(scene, vertices)          triangles, outcodes, trivial reject
    pieces   = clip(prims, vertices)              Sutherland–Hodgman in clip space
    setup    = setup(pieces)                      divide, viewport, snap, cull, edges
    pixel processing, by one of two drivers that call the same equations:
      streaming (trace off / counters)            stream.py: bands of rows in parallel,
                                                  traversal -> λ, z -> tests -> shade ->
                                                  blend, straight into the framebuffer
      recording (trace fragments)                 the columnar stages, whose rows are stored:
        frags  = rasterize(setup)                 covered pixel centres
        frags  = interpolate(setup, frags)        barycentrics, depth
        colour = shade_fragments(...)             per draw (texturing.py first)
        merge_fragments(...)                      stencil, depth, blend, in order
      (procedural and environment-mapped draws, EWA or float textures, two-sided stencil
      and colour masks take the recording driver's batches in a streamed frame)
    framebuffer.swap()

A scene that declares passes (``[[pass]]``) is drawn pass by pass (passes.py: each a frame
of this runner, its attachments textures of the passes after it). A scene with
shadow-mapped lights runs a depth pass per such light first (shadow.py: this
runner's frame of the light's depth scene, with its polygon offset); the lit draws look
the maps up in the recording driver's batches, and the trace holds each pass's trace as a
section (``Trace.passes``).

Stages are pure; only this module owns the framebuffer and the recorder. Both drivers give
the same bits (tests/test_stream.py).
"""

from __future__ import annotations

import itertools
import os
import weakref
from dataclasses import asdict, dataclass, field, replace
from functools import cached_property, lru_cache, partial
from typing import Any

import numpy as np
from numba import get_num_threads

from rtgp_lab.limits import check_frame_memory
from rtgp_lab.pipeline import merge as mg
from rtgp_lab.pipeline import multisample as ms
from rtgp_lab.pipeline import stream
from rtgp_lab.pipeline.allocator import keep_freed_pages
from rtgp_lab.pipeline.assemble import (
    STATUS,
    assemble,
    outside_scissor,
    piece_ids_before_scissor,
)
from rtgp_lab.pipeline.clip import clip
from rtgp_lab.pipeline.cull import CULL_MODES, CullRecord, cull_objects, submitted_draws
from rtgp_lab.pipeline.deferred import (
    GBufferBuilder,
    check_deferred,
    deferred_table,
    lighting_pass,
)
from rtgp_lab.pipeline.environment import environment_run, mix_environment
from rtgp_lab.pipeline.framebuffer import Framebuffer, image
from rtgp_lab.pipeline.interpolate import Fragments, interpolate, interpolate_varying
from rtgp_lab.pipeline.lighting import light_samples, shade_brdf, uses_brdf, vertex_lit_problem
from rtgp_lab.pipeline.passes import passes_problem, run_passes
from rtgp_lab.pipeline.post import post_run
from rtgp_lab.pipeline.procedural import procedural_run
from rtgp_lab.pipeline.raster import fragment_counts, rasterize
from rtgp_lab.pipeline.rules import GL, Rules
from rtgp_lab.pipeline.screen import perspective_divide, viewport_transform
from rtgp_lab.pipeline.setup import CULL_CODES, SETUP_STATUS, Setup, setup
from rtgp_lab.pipeline.shade import (
    SHADING_CODES,
    DrawShading,
    light_table,
    shade_fragments,
)
from rtgp_lab.pipeline.shadow import ShadowLookups, offset_depth, shadow_maps
from rtgp_lab.pipeline.surface import surface_run
from rtgp_lab.pipeline.texturing import samples_table, texture_run
from rtgp_lab.pipeline.threads import for_size, serial_blas
from rtgp_lab.pipeline.vertex import resolve_shading, shade_vertices
from rtgp_lab.scene.model import MAX_LIGHTS, Scene, State
from rtgp_lab.texture import kernel as tk
from rtgp_lab.trace.schema import COLOURS, DERIVED, LEVELS, level_index
from rtgp_lab.trace.store import TraceError
from rtgp_lab.trace.trace import Trace

#: Largest framebuffer side accepted (GL_MAX_RENDERBUFFER_SIZE of llvmpipe).
MAX_SIZE = 16384


class RenderError(ValueError):
    """Bad arguments to render: says which one and what was expected."""


@dataclass(frozen=True)
class FrameSettings:
    """What to record and how to rasterize.

    Attributes:
        trace: one of LEVELS.
        roi: pixel rectangle (x0, y0, x1, y1) in image coordinates (x from the left, y from
            the top), half-open; only fragments inside it are stored. None = whole frame.
        prims: primitive ids to store (None = all).
        rules: rasterization rules (default: GL as llvmpipe implements it).
        scissor: like roi but limits rasterization itself (replay uses it: the pixels
            inside are computed exactly as in the full frame). A scissored trace holds the
            fragment tables only: its setup bounding boxes are the scissor's, not the
            frame's, and a pixel's history needs none of the geometry tables (building
            them took 56 of the 280 ms a pixel of the million-triangle scene replayed in).
        samples: samples per pixel (pipeline/multisample.py); more than 1 takes the
            recording driver's stages with coverage and depth per sample.
        centroid: multisampled frames interpolate the varyings at the fragment's centroid
            (multisample.centroid_shift: the first of its samples that survive the depth and
            stencil tests, the centre when all do) instead of the pixel centre (GLSL
            ``centroid``); texture derivatives stay those of the pixel centres.
        deferred: shade the BRDF draws in a lighting pass over a G-buffer
            (pipeline/deferred.py), opaque scenes only; the recording driver draws the frame.
        polygon_offset: glPolygonOffset(factor, units) (shadow.offset_depth), which a
            shadow map's depth pass sets; the recording driver draws such a frame.
    """

    trace: str = "off"
    roi: tuple[int, int, int, int] | None = None
    prims: tuple[int, ...] | None = None
    rules: Rules = GL
    scissor: tuple[int, int, int, int] | None = None
    samples: int = 1
    centroid: bool = False
    deferred: bool = False
    cull: str = "none"
    polygon_offset: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True, eq=False)
class Frame:
    """A rendered frame. Images have row 0 at the top.

    Attributes:
        color: (H, W, 4) uint8 RGBA of the presented (front) buffer.
        depth: (H, W) float32 window depth (the clear depth where nothing was drawn).
        stencil: (H, W) uint8.
        prim_id: (H, W) int64 global primitive id of the last fragment written, −1 none.
        overdraw: (H, W) int32 number of fragments written per pixel.
        counters: named counts of the work every stage did.
        trace: the recorded trace, or None at level ``off``.
        gbuffer: a deferred frame's ``deferred.GBuffer`` (None forward).
    """

    width: int
    height: int
    color: np.ndarray
    depth: np.ndarray
    counters: dict[str, float]
    trace: Any = None
    gbuffer: Any = None
    #: The stencil, primitive-id and overdraw buffers (flat, window y up) that the three
    #: images are made of when first read (framebuffer.image): most frames are looked at
    #: for their colour and depth only.
    buffers: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None

    @cached_property
    def stencil(self) -> np.ndarray:
        return self._image(0)

    @cached_property
    def prim_id(self) -> np.ndarray:
        return self._image(1)

    @cached_property
    def overdraw(self) -> np.ndarray:
        return self._image(2)

    def _image(self, k: int) -> np.ndarray:
        assert self.buffers is not None
        return image(self.buffers[k], self.width, self.height)


def check_size(width: Any, height: Any, who: str = "render") -> tuple[int, int]:
    """(width, height) as ints, each a whole number of pixels from 1 to MAX_SIZE.

    Raises:
        RenderError: one line, "WHO: width must be ...", naming the side and its value.
    """
    for name, v in (("width", width), ("height", height)):
        if isinstance(v, bool) or not isinstance(v, int | np.integer):
            raise RenderError(f"{who}: {name} must be an integer number of pixels, got {v!r}")
        if not 1 <= int(v) <= MAX_SIZE:
            raise RenderError(f"{who}: {name} must be between 1 and {MAX_SIZE} pixels, got {v}")
    return int(width), int(height)


def _check_rect(name: str, rect: Any, width: int, height: int) -> tuple[int, int, int, int] | None:
    if rect is None:
        return None
    try:
        x0, y0, x1, y1 = (int(v) for v in rect)
    except (TypeError, ValueError):
        raise RenderError(
            f"render: {name} must be four integers x0, y0, x1, y1, got {rect!r}"
        ) from None
    if not (0 <= x0 < x1 <= width and 0 <= y0 < y1 <= height):
        raise RenderError(
            f"render: {name} {rect!r} must satisfy 0 <= x0 < x1 <= {width} and "
            f"0 <= y0 < y1 <= {height} (image pixels, half-open, y from the top)"
        )
    return x0, y0, x1, y1


@dataclass(frozen=True)
class _DrawTables:
    """Per-draw constants both drivers read, computed once per frame."""

    modes: list[str]  # resolved shading mode of every draw
    state: np.ndarray  # (2D, 12) int64 merge state, front rows then back (merge.py)
    shade: np.ndarray  # (D, 5) float64 (stream.SHADE_* columns)
    const8: np.ndarray  # (D, 4) uint8 the constant colour's unorm8 value where it applies
    batched: np.ndarray  # (D,) bool: draws whose fragments take the recording batches
    n_lights: int
    lights: np.ndarray  # (MAX_LIGHTS, 7) float64 (shade.LIGHT_COLUMNS)
    # The textures the streaming kernel samples (texture/kernel.py): every one's levels
    # packed in one array, the levels' (offset, width, height), each draw's (first level,
    # levels; 0 = untextured) and its sampler row.
    texels: np.ndarray  # (T,) uint8
    levels: np.ndarray  # (L, 3) int64
    draw_levels: np.ndarray  # (D, 2) int64
    samplers: np.ndarray  # (D, tk.N_PARAMS) float64
    polygon_offset: tuple[float, float] = (0.0, 0.0)  # a depth pass's (factor, units)
    shadows: ShadowLookups | None = None  # the shadow maps the lit draws look up

    @classmethod
    def of(cls, scene: Scene, rules: Rules, drawn: np.ndarray | None = None) -> _DrawTables:
        """The tables of ``scene``'s draws, filled only in the rows of the ``drawn`` ones
        ((D,) bool: those with a piece to rasterize; None = all), the only rows the drivers
        read: a culled draw costs nothing here, and a replayed pixel's frame draws a few."""
        modes = resolve_shading(scene)
        n = len(scene.meshes)
        drawn = np.ones(n, dtype=bool) if drawn is None else drawn
        which = np.flatnonzero(drawn).tolist()
        shade = np.zeros((n, 5))
        const8 = np.zeros((n, 4), dtype=np.uint8)
        for d in which:
            mesh, mode = scene.meshes[d], modes[d]
            m = mesh.material
            shade[d, stream.SHADE_MODE] = SHADING_CODES[mode]
            shade[d, stream.SHADE_AMBIENT] = m.ambient
            shade[d, stream.SHADE_SPECULAR] = m.specular
            shade[d, stream.SHADE_SHININESS] = m.shininess
            plain = m.texture is None and m.procedural is None
            if mode == "unlit" and plain and rules.blend_math != "float":
                # (float blend reads the float colour)
                if mesh.colors is None:
                    c8 = _material_colour8(tuple(m.color))
                else:
                    c8 = stream.constant_colour(np.asarray(mesh.colors, dtype=np.float64))
                if c8 is not None:
                    shade[d, stream.SHADE_CONSTANT] = 1.0
                    const8[d] = c8
        n_lights, lights = light_table(scene.lights)
        # Textures: the streaming kernel samples RGBA8 ones without EWA; the others,
        # procedural patterns, normal, bump and parallax maps (pipeline/surface.py) and a
        # back-face stencil or colour mask (merge.separate_state) take the recording
        # driver's batches (texture/sample.py, ewa.py, pipeline/procedural.py).
        batched = np.zeros(n, dtype=bool)
        for d in which:
            m = scene.meshes[d].material
            batched[d] = (m.procedural is not None or uses_brdf(scene, modes[d])
                          or m.environment is not None or m.surface is not None
                          or m.post is not None
                          or mg.separate_state(scene.draw_state(d)))  # fmt: skip
        draw_levels = np.zeros((n, 2), dtype=np.int64)
        samplers = np.zeros((n, tk.N_PARAMS))
        texels: list[np.ndarray] = [np.zeros(0, np.uint8)]
        levels: list[np.ndarray] = [np.zeros((0, 3), np.int64)]
        packed: dict[int, tuple[int, int]] = {}  # id(texture) -> (first level, levels)
        n_texels = n_levels = 0
        for d in which:
            mt = scene.meshes[d].material.texture
            if mt is None or batched[d]:
                continue
            if mt.sampler.ewa or mt.texture.format != "rgba8":
                batched[d] = True
                continue
            if id(mt.texture) not in packed:
                flat, table = mt.texture.packed
                table = table.copy()
                table[:, 0] += n_texels
                packed[id(mt.texture)] = (n_levels, len(table))
                texels.append(flat)
                levels.append(table)
                n_texels += len(flat)
                n_levels += len(table)
            draw_levels[d] = packed[id(mt.texture)]
            samplers[d] = tk.sampler_row(mt.sampler, mt.texture)
        states: list[State | None] = [None] * n
        for d in which:
            states[d] = scene.draw_state(d)
        return cls(
            modes=modes,
            state=mg.draw_state_table(states),
            shade=shade,
            const8=const8,
            batched=batched,
            n_lights=n_lights,
            lights=lights,
            texels=np.concatenate(texels),
            levels=np.concatenate(levels),
            draw_levels=draw_levels,
            samplers=samplers,
        )


@lru_cache(maxsize=4096)
def _material_colour8(rgba: tuple[float, ...]) -> np.ndarray | None:
    """``stream.constant_colour`` of one material colour, remembered (12 µs a draw, most
    of the draw tables' time on the 20 layers)."""
    c8 = stream.constant_colour(np.asarray(rgba, dtype=np.float64)[None, :])
    if c8 is not None:
        c8.setflags(write=False)  # (shared by the frames that ask)
    return c8


def _segments(batched: np.ndarray, draw_of_piece: np.ndarray) -> list[tuple[int, int, bool]]:
    """Runs of consecutive pieces whose draws all take the recording driver's batches or
    all stream: (start, stop, batched). Pieces are in primitive order, so each draw's
    pieces are contiguous."""
    if len(draw_of_piece) == 0:
        return []
    kind = batched[draw_of_piece]
    cuts = np.flatnonzero(kind[1:] != kind[:-1]) + 1
    bounds = [0, *cuts.tolist(), len(kind)]
    return [(a, b, bool(kind[a])) for a, b in itertools.pairwise(bounds)]


def _stream(st, start, stop, vertices, prims, draws, rules, fb, reached, eye,
            sink=None) -> np.ndarray:  # fmt: skip
    """The streaming driver over pieces start..stop (pipeline/stream.py), recording into
    ``sink`` (``stream.sink_tuple``) when given; returns its counters summed over the
    bands."""
    n_bands = -(-fb.height // stream.BAND_ROWS)
    with for_size(stop - start):
        band_start, entries = stream.bin_pieces(st.status, st.bbox, start, stop, n_bands,
                                                get_num_threads())  # fmt: skip
    counters = np.zeros((n_bands, stream.N_COUNTERS), dtype=np.int64)
    stream.stream_bands(
        stream.band_order(n_bands, get_num_threads()), band_start, entries, fb.height,
        (st.A, st.B, st.C, st.bias, st.bbox, st.window, st.inv_w, st.bary, st.prim_id),
        (prims.vertex_ids, prims.draw_id, vertices.color, vertices.normal, vertices.position,
         vertices.uv),
        (draws.state, draws.shade, draws.const8, np.int64(draws.n_lights), draws.lights,
         np.asarray(eye, np.float64), draws.texels, draws.levels, draws.draw_levels,
         draws.samplers),
        (fb.back, fb.depth, fb.stencil, fb.prim_image, fb.overdraw, reached),
        (np.int64(1 << rules.subpixel_bits), rules.interpolation == "perspective",
         np.float64((1 << rules.depth_bits) - 1), rules.depth_rounding == "nearest",
         rules.blend_math == "float", np.int64(fb.width)),
        fb.band_ends(),
        stream.empty_sink() if sink is None else sink,
        counters,
    )  # fmt: skip
    return counters.sum(axis=0)


@dataclass(frozen=True)
class _Staged:
    """What the recording driver computed for a run of pieces."""

    frags: Fragments
    color: np.ndarray  # (F, 4) float64 shaded colour
    depth_q: np.ndarray  # (F,) uint32
    src8: np.ndarray  # (F, 4) uint8
    rec: dict[str, np.ndarray]  # merge records (empty columns unless recorded)
    texture_records: list[Any]
    texture_samples: int
    counters: np.ndarray  # (stream.N_COUNTERS,) int64
    procedural_records: list[Any]
    lighting_records: list[Any]
    brdf_evaluations: int
    forward_evaluations: int = 0
    sample_table: dict[str, np.ndarray] | None = None  # multisampled frames (the samples table)
    environment_records: list[Any] = field(default_factory=list)
    shadow_records: tuple[Any, ...] = ()
    surface_records: list[Any] = field(default_factory=list)  # normal and bump maps
    post_records: list[Any] = field(default_factory=list)  # a post pass's effect (post.py)


def _staged_fragments(scene, vertices, prims, st, rules, draws, fb, reached, pieces, record,
                      first_id=0, centroid=False, defer=None):  # fmt: skip
    """The recording driver: the stages over columnar batches of the pieces ``pieces``
    (start, stop), merged into ``fb``; with ``record``, the merge's per-fragment records.
    Fragment ids start at ``first_id``. A multisampled ``fb`` takes every pixel with a
    covered sample, shaded at its centre (or its centroid), and merges sample by sample
    (pipeline/multisample.py). With ``defer`` (a ``deferred.GBufferBuilder``; the merge
    records needed) the BRDF draws are left unshaded and the run's last written fragments
    go into the G-buffer for the lighting pass."""
    if fb.samples > 1:
        offsets = ms.sample_offsets(fb.samples, rules.subpixel_bits)
        piece, fx, fy, mask = ms.rasterize_samples(st, offsets, rules.subpixel_bits, fb.width,
                                                   fb.height, pieces)  # fmt: skip
    else:
        piece, fx, fy = rasterize(st, rules.subpixel_bits, pieces)
    shift = None
    if centroid and fb.samples > 1:  # over the samples that survive the early tests
        survive = ms.surviving_masks(
            st, (piece, fx, fy, mask), st.prim_id[piece],
            mg.state_rows(prims.draw_id[st.prim_id[piece]], st.facing[piece], len(scene.meshes)),
            (fb.back, fb.depth, fb.stencil, fb.prim_image, fb.overdraw), draws.state,
            (fb.samples, fb.width, rules.subpixel_bits, rules.depth_bits,
             rules.depth_rounding == "nearest", rules.blend_math == "float"),
        )  # fmt: skip
        shift = ms.centroid_shift(survive, fb.samples)
    # λ and b only where a trace stores them: a single-sampled trace derives them when they
    # are read (``_derive_from``); a multisampled one's centroid shift is not derivable.
    frags = interpolate(
        st,
        piece,
        fx,
        fy,
        rules.interpolation == "perspective",
        rules.subpixel_bits,
        screen=fb.samples > 1,
        shift=shift,
    )
    if first_id:
        frags = replace(frags, frag_id=frags.frag_id + first_id)
    n = len(frags.frag_id)
    # Fragment shading per draw. Fragments are in primitive order, so each draw's fragments
    # are one contiguous run.
    draw_of_frag = prims.draw_id[frags.prim_id]
    bounds = np.searchsorted(draw_of_frag, np.arange(len(scene.meshes) + 1))
    color = np.empty((n, 4))
    eye = scene.camera.eye
    texture_records: list[Any] = []
    procedural_records: list[Any] = []
    environment_records: list[Any] = []
    lighting_records: list[Any] = []
    shadow_records: list[Any] = []
    shadow = None if draws.shadows is None else draws.shadows.factor
    surface_records: list[Any] = []
    post_records: list[Any] = []
    texture_samples = brdf_evaluations = forward_evaluations = 0
    if defer is not None:  # the G-buffer's inputs of the BRDF draws' fragments
        deferred = np.zeros(n, dtype=bool)
        g_normal, g_position = np.zeros((n, 3)), np.zeros((n, 3))
    for draw_id in np.flatnonzero(np.diff(bounds)).tolist():  # the draws with fragments
        mode = draws.modes[draw_id]
        run = slice(bounds[draw_id], bounds[draw_id + 1])
        prim, weights = frags.prim_id[run], frags.p[run]
        c = _vertex_colour(mode, vertices, prims, prim, weights)
        shift = None  # a parallax map's uv shift (pipeline/surface.py)
        if uses_brdf(scene, mode) or mode in ("lambert", "blinn_phong"):
            normal = interpolate_varying(vertices.normal, prims.vertex_ids, prim, weights)
            if scene.meshes[draw_id].material.surface is not None:  # pipeline/surface.py
                x = interpolate_varying(vertices.position, prims.vertex_ids, prim, weights)
                normal, mapped, helpers, shift = surface_run(
                    scene.meshes[draw_id], normal, vertices, prims.vertex_ids, st, frags, run,
                    rules.interpolation == "perspective", x, eye)  # fmt: skip
                if record:
                    surface_records.append((run, draw_id, mapped, helpers))
        texture = scene.meshes[draw_id].material.texture
        if texture is not None:  # the texel modulates the colour (pipeline/texturing.py)
            samples, helpers = texture_run(texture, vertices.uv, prims.vertex_ids, st, frags,
                                           run, rules.interpolation == "perspective",
                                           shift)  # fmt: skip
            c = c * samples.rgba
            texture_samples += len(helpers)
            if record:
                texture_records.append((run, draw_id, samples, helpers))
        pattern = scene.meshes[draw_id].material.procedural
        if pattern is not None:  # the pattern's colour modulates like a texel
            proc, helpers = procedural_run(pattern, vertices, prims.vertex_ids, st, frags, run,
                                           rules.interpolation == "perspective")  # fmt: skip
            c = c * proc.rgba
            if record:
                procedural_records.append((run, draw_id, proc, helpers))
        if uses_brdf(scene, mode) and defer is not None:  # the lighting pass shades it
            deferred[run] = True
            g_normal[run] = normal
            g_position[run] = interpolate_varying(vertices.position, prims.vertex_ids, prim,
                                                  weights)  # fmt: skip
            forward_evaluations += (run.stop - run.start) * light_samples(scene.lights)
        elif uses_brdf(scene, mode):  # pipeline/lighting.py
            position = interpolate_varying(vertices.position, prims.vertex_ids, prim, weights)
            c, lit, evaluations = shade_brdf(scene.meshes[draw_id].material, mode, c, normal,
                                             position, scene.lights, eye, record,
                                             shadow)  # fmt: skip
            brdf_evaluations += evaluations
            lighting_records.extend((run, draw_id, r, np.zeros(len(r.light))) for _, r in lit)
            if draws.shadows is not None:  # pipeline/shadow.py's lookups of the draw
                shadow_records.extend((run, draw_id, r, np.zeros(len(r.cols["light"])))
                                      for r in draws.shadows.take())  # fmt: skip
        elif mode in ("lambert", "blinn_phong"):
            position = interpolate_varying(vertices.position, prims.vertex_ids, prim, weights)
            material = scene.meshes[draw_id].material
            c = shade_fragments(
                DrawShading.of(material, mode), c, normal, position, scene.lights, eye
            )
        environment = scene.meshes[draw_id].material.environment
        if environment is not None:  # mixed into the shaded colour (pipeline/environment.py)
            env = environment_run(environment, vertices, prims.vertex_ids, frags, run,
                                  scene.camera)  # fmt: skip
            c = mix_environment(environment, c, env.rgba)
            if record:
                environment_records.append((run, draw_id, env, np.zeros(len(env.face))))
        post = scene.meshes[draw_id].material.post
        if post is not None:  # a post pass's effect replaces the colour (pipeline/post.py)
            c, effect = post_run(post, frags.x[run], frags.y[run])
            if record:
                post_records.append((run, draw_id, effect, np.zeros(len(c))))
        color[run] = c

    # Merge into the framebuffer, in primitive order (a depth pass's z polygon-offset).
    z = frags.z
    if draws.polygon_offset != (0.0, 0.0):
        z = offset_depth(st.window[frags.piece], z, *draws.polygon_offset)
    depth_q = mg.quantize_depth(z, rules.depth_bits, rules.depth_rounding)
    src8 = mg.to_unorm8(color)
    rec = mg.merge_records(n if record else 0)
    counters = np.zeros(stream.N_COUNTERS, dtype=np.int64)
    pixel = fy.astype(np.int64) * fb.width + fx
    state_row = mg.state_rows(draw_of_frag, st.facing[frags.piece], len(scene.meshes))
    if fb.samples > 1:
        rec, sample_table = ms.merge_samples(
            st, (piece, fx, fy, mask), src8, color, frags.prim_id, state_row,
            (fb.back, fb.depth, fb.stencil, fb.prim_image, fb.overdraw), draws.state,
            (fb.samples, fb.width, rules.subpixel_bits, rules.depth_bits,
             rules.depth_rounding == "nearest", rules.blend_math == "float"),
            counters,
        )  # fmt: skip
        counters[stream.K_FRAGMENTS] = n
        reached[pixel] = 1
        return _Staged(frags, color, rec["depth"], src8, rec, texture_records, texture_samples,
                       counters, procedural_records, lighting_records, brdf_evaluations,
                       forward_evaluations, sample_table, environment_records,
                       tuple(shadow_records),
                       surface_records, post_records)  # fmt: skip
    mg.merge_fragments(
        pixel, depth_q, src8, color, frags.prim_id, state_row, fb.back,
        fb.depth, fb.stencil, fb.prim_image, fb.overdraw, draws.state,
        rules.blend_math == "float", record, rec["depth_before"], rec["depth_pass"],
        rec["stencil_pass"], rec["stencil_before"], rec["stencil_after"], rec["color_before"],
        rec["color_after"], rec["written"], counters,
    )  # fmt: skip
    counters[stream.K_FRAGMENTS] = n
    reached[pixel] = 1
    if defer is not None:
        defer.update(pixel, rec["written"], deferred, draw_of_frag, frags.frag_id, frags.prim_id,
                     color, g_normal, g_position, frags.z)  # fmt: skip
    return _Staged(frags, color, depth_q, src8, rec, texture_records, texture_samples, counters,
                   procedural_records, lighting_records, brdf_evaluations,
                   forward_evaluations, environment_records=environment_records,
                   shadow_records=tuple(shadow_records),
                   surface_records=surface_records, post_records=post_records)  # fmt: skip


def _vertex_colour(mode, vertices, prims, prim, weights) -> np.ndarray:
    """The fragments' vertex colours (N, 4) at their weights, before any texture or light:
    for ``flat`` shading the provoking (last) vertex's."""
    if SHADING_CODES[mode] == SHADING_CODES["flat"]:
        return vertices.color[prims.vertex_ids[prim, 2]]
    return interpolate_varying(vertices.color, prims.vertex_ids, prim, weights)


def _colour_derivable(scene: Scene, modes: list[str]) -> bool:
    """Whether every fragment's shaded colour is its vertex colour (``_vertex_colour``), or
    for a textured draw that times its texel (texturing.py's MODULATE; the texel is its
    texture_samples row's r, g, b, a): no draw is lit or maps anything else onto its
    colour. An unfiltered single-sampled trace of such a frame leaves its float colours out
    (32 of a fragment's 61 bytes) and derives them when read."""
    return not any(
        mode in ("lambert", "blinn_phong") or uses_brdf(scene, mode)
        or m.material.procedural is not None or m.material.environment is not None
        or m.material.post is not None or m.material.surface is not None
        for m, mode in zip(scene.meshes, modes, strict=True)
    )  # fmt: skip


@dataclass(frozen=True)
class _Geometry:
    """What geometry processing and triangle setup made of a frame's scene."""

    vertices: Any  # vertex.Vertices
    draws: Any  # vertex.py's per-draw bases
    prims: Any  # assemble.Primitives
    polygon: Any  # clip.py's clip vertices
    st: Setup


def _geometry(scene, width, height, rules, win_scissor, counters, submitted=None) -> _Geometry:
    """Geometry processing (vertex shading, assembly, clipping) of the ``submitted`` draws
    (their ids; None = all) and rasterization setup (screen mapping, facing, edges), counting into
    ``counters``; with ``win_scissor`` (window pixels x0, y0, x1, y1 inclusive) only the
    triangles that can reach it."""
    submitted = np.arange(len(scene.meshes)) if submitted is None else submitted
    vertices, draws = shade_vertices(scene, submitted)
    counters["vertices_shaded"] = len(vertices.vertex_id)
    # Each submitted draw's cull mode (0 none, 1 back, 2 front), applied by the chosen
    # facing test.
    cull = np.zeros(len(scene.meshes), dtype=np.int8)
    for d in submitted.tolist():
        cull[d] = CULL_CODES[scene.draw_state(d).cull]
    no_cull = np.zeros_like(cull)
    prims = assemble(scene, vertices, draws.vertex_base, rules.guard_band,
                     cull if rules.cull_test == "eye" else no_cull, submitted)  # fmt: skip
    counters["triangles"] = len(prims.prim_id)
    by_status = np.bincount(prims.status, minlength=len(STATUS))  # (one pass, not three)
    for name in ("rejected", "nonfinite", "clipped"):
        counters[f"triangles_{name}"] = int(by_status[STATUS[name]])
    if win_scissor is not None:  # (a replay) only the triangles that can reach it
        scissored = outside_scissor(prims, vertices.clip, width, height, win_scissor)
        pieces, polygon = clip(replace(prims, status=scissored), vertices, rules.guard_band)
        pieces = replace(pieces, piece_id=piece_ids_before_scissor(prims.status, scissored,
                                                                   pieces.prim_id))  # fmt: skip
    else:
        pieces, polygon = clip(prims, vertices, rules.guard_band)
    counters["clip_vertices_created"] = int((polygon.vertex_id < 0).sum())
    counters["pieces"] = len(pieces.piece_id)

    # Rasterization: setup (screen mapping, facing, edges) and traversal.
    cull_window = cull if rules.cull_test == "window" else no_cull
    st = setup(pieces, width, height, cull_window[prims.draw_id[pieces.prim_id]], rules,
               win_scissor)  # fmt: skip
    by_setup = np.bincount(st.status, minlength=len(SETUP_STATUS))
    counters["triangles_culled"] = int(by_setup[SETUP_STATUS["culled"]]) + int(
        by_status[STATUS["culled_eye"]]
    )
    counters["triangles_degenerate"] = int(by_setup[SETUP_STATUS["degenerate"]])
    counters["triangles_offscreen"] = int(by_setup[SETUP_STATUS["offscreen"]])
    counters["triangles_rasterized"] = int(by_setup[SETUP_STATUS["raster"]])
    return _Geometry(vertices, draws, prims, polygon, st)


def run_frame(scene: Scene, width: int, height: int, settings: FrameSettings) -> Frame:
    """Render one frame of ``scene`` and record it at ``settings.trace``."""
    width, height = check_size(width, height)
    try:
        samples = ms.check_samples(settings.samples)
    except ms.SamplesError as exc:
        raise RenderError(str(exc)) from None
    check_frame_memory(width * samples, height, settings.trace)
    if scene.passes:  # the declared passes and the frame, each a frame of this runner
        if (problem := passes_problem(scene, width, height)) is not None:
            raise RenderError(problem)
        return run_passes(scene, width, height, settings, run_frame)
    keep_freed_pages()  # once per process: the next frame reuses this one's pages
    serial_blas()  # once per process: OpenBLAS threads spin on the kernels' core
    if len(scene.lights) > MAX_LIGHTS:  # before the vertex stage lights gouraud vertices
        raise RenderError(f"render: a scene has at most {MAX_LIGHTS} lights, got "
                          f"{len(scene.lights)}")  # fmt: skip
    problem = vertex_lit_problem(scene, resolve_shading(scene))
    if problem is None and settings.deferred:
        problem = check_deferred(scene)
    if problem is None and settings.deferred and any(x.shadow for x in scene.lights):
        problem = "a deferred frame does not look shadow maps up (draw it forward)"
    if problem is None and settings.deferred and samples > 1:
        problem = "a deferred frame is single-sampled (its G-buffer holds a pixel's one "
        problem += f"fragment); got samples={samples}"
    if problem is not None:
        raise RenderError(f"render: {problem}")
    if settings.trace not in LEVELS:
        raise RenderError(
            f"render: trace level must be one of {', '.join(LEVELS)}, got {settings.trace!r}"
        )
    if settings.cull not in CULL_MODES:
        raise RenderError(f"render: cull must be one of {', '.join(CULL_MODES)}, got "
                          f"{settings.cull!r}")  # fmt: skip
    roi = _check_rect("roi", settings.roi, width, height)
    scissor = _check_rect("scissor", settings.scissor, width, height)
    level = level_index(settings.trace)
    rules = settings.rules
    state = scene.state
    counters: dict[str, float] = {}

    # Culling: whole draws outside the frustum are not submitted (the others keep their ids).
    submitted, culling = _submitted(scene, settings.cull, width, height, rules)
    if culling is not None:
        counters.update(culling.counters())

    # (a replay) only the triangles that can reach the rectangle
    win_scissor = None if scissor is None else _window_rect(scissor, height)
    g = _geometry(scene, width, height, rules, win_scissor, counters, submitted)

    # The shadow maps' depth passes (shadow.py), each a frame of this runner of every
    # caster (a draw culled from the eye's view may shadow one in it); a replay's are
    # untraced.
    def depth_pass(pass_scene: Scene, _: int, shadow: Any) -> Frame:
        level_of_pass = "off" if scissor is not None else settings.trace
        return run_frame(pass_scene, shadow.size, shadow.size,
                         FrameSettings(trace=level_of_pass, rules=rules,
                                       polygon_offset=shadow.slope_bias))  # fmt: skip

    maps = shadow_maps(scene, depth_pass)

    # Pixel processing: traversal, interpolation, shading and merge, in primitive order.
    drawn = np.zeros(len(scene.meshes), dtype=bool)
    draw_of_piece = g.prims.draw_id[g.st.prim_id]
    drawn[draw_of_piece[g.st.status == SETUP_STATUS["raster"]]] = True
    per_draw = _DrawTables.of(scene, rules, drawn)
    if maps:
        per_draw = replace(per_draw, shadows=ShadowLookups(maps, level >= level_index("fragments")))
    if settings.polygon_offset != (0.0, 0.0):  # the offset is the recording driver's
        per_draw = replace(per_draw, polygon_offset=settings.polygon_offset)
        per_draw.batched[:] = True
    record = level >= level_index("fragments")
    segments = _segments(per_draw.batched, draw_of_piece)
    # A frame whose one pass over its framebuffer is the streaming kernel's has its bands
    # clear and present their own rows (``Framebuffer.cleared``): untraced, or an
    # unfiltered trace, whose draws all stream into its columns (``_recorded``).
    filtered = roi is not None or settings.prims is not None
    by_bands = (samples == 1 and not (record and filtered) and not settings.deferred
                and len(segments) == 1 and not segments[0][2])  # fmt: skip
    fb = Framebuffer.cleared(width, height, state, rules.depth_bits, samples, by_bands)
    reached = np.zeros(width * height, dtype=np.uint8)
    merge_counters = np.zeros(stream.N_COUNTERS, dtype=np.int64)
    texture_samples = brdf_evaluations = 0
    vertices, prims, st = g.vertices, g.prims, g.st
    fragment_tables: dict[str, dict[str, np.ndarray]] = {}
    staged: _Staged | None = None
    gbuf = GBufferBuilder(width, height) if settings.deferred else None
    forward_evaluations = 0
    if samples > 1:  # the recording driver over every piece, merged sample by sample
        staged = _staged_fragments(scene, vertices, prims, st, rules, per_draw, fb, reached,
                                   (0, len(st.piece_id)), record=record,
                                   centroid=settings.centroid)  # fmt: skip
        merge_counters += staged.counters
        texture_samples += staged.texture_samples
        brdf_evaluations += staged.brdf_evaluations
        if record:
            fragment_tables = _multisampled_tables(staged, st, prims, height, roi,
                                                   settings.prims)  # fmt: skip
    elif record:  # the trace's columns, streamed or by the recording driver (_recorded)
        fragment_tables, part_counters, part_samples, part_brdf, forward_evaluations = _recorded(
            scene, g, rules, per_draw, fb, reached, roi, settings.prims, gbuf
        )
        merge_counters += part_counters
        texture_samples += part_samples
        brdf_evaluations += part_brdf
    elif gbuf is not None:  # a deferred frame's geometry pass, untraced
        part_counters, part_samples, forward_evaluations = _deferred_untraced(
            scene, g, rules, per_draw, fb, reached, gbuf
        )
        merge_counters += part_counters
        texture_samples += part_samples
    else:  # the streaming driver; EWA and float textures through the recording batches
        for first, stop, batched in segments:
            if batched:
                part = _staged_fragments(scene, vertices, prims, st, rules, per_draw, fb, reached,
                                         (first, stop), record=False)  # fmt: skip
                merge_counters += part.counters
                texture_samples += part.texture_samples
                brdf_evaluations += part.brdf_evaluations
            else:
                part_counters = _stream(st, first, stop, vertices, prims, per_draw, rules, fb,
                                        reached, scene.camera.eye)  # fmt: skip
                merge_counters += part_counters
                texture_samples += int(part_counters[stream.K_TEXTURE_SAMPLES])
    counters["fragments"] = int(merge_counters[stream.K_FRAGMENTS])
    counters["stencil_fail"] = int(merge_counters[mg.C_STENCIL_FAIL])
    counters["depth_pass"] = int(merge_counters[mg.C_DEPTH_PASS])
    counters["depth_fail"] = int(merge_counters[mg.C_DEPTH_FAIL])
    counters["fragments_written"] = int(merge_counters[mg.C_WRITTEN])
    if samples > 1:  # the merge counted samples; a fragment is written when a sample is
        assert staged is not None and staged.sample_table is not None
        counters["samples"] = samples
        counters["samples_covered"] = len(staged.sample_table["frag_id"])
        counters["samples_written"] = counters["fragments_written"]
        counters["fragments_written"] = int(np.count_nonzero(staged.rec["written"]))
    if texture_samples:
        counters["texture_samples"] = texture_samples
    gbuffer = None
    if gbuf is not None:  # the lighting pass (pipeline/deferred.py), both costs side by side
        gbuffer = gbuf.build()
        lit, evaluations = lighting_pass(scene, per_draw.modes, gbuffer, fb.back, record)
        brdf_evaluations += evaluations
        counters["brdf_evaluations_forward"] = int(forward_evaluations)  # (JSON: no int64)
        if lit:
            fragment_tables["lighting"] = deferred_table(lit, gbuffer, height, roi,
                                                         settings.prims)  # fmt: skip
    if brdf_evaluations:  # fragments × light samples the BRDF shaded (pipeline/lighting.py)
        counters["brdf_evaluations"] = brdf_evaluations
    if maps:
        assert per_draw.shadows is not None
        counters["shadow_passes"] = len(maps)
        counters["shadow_lookups"] = per_draw.shadows.lookups
    # Overdraw = colour writes per written pixel; depth complexity = fragments per pixel
    # that any fragment reached (it counts the depth-test failures too).
    shown = fb
    if samples > 1:  # the resolve: a single-sampled framebuffer of per-pixel buffers
        color8, depth_px, stencil_px, prim_px, overdraw_px = ms.resolved_images(
            (fb.back, fb.depth, fb.stencil, fb.prim_image, fb.overdraw), samples
        )
        shown = replace(fb, back=color8, depth=depth_px, stencil=stencil_px,
                        prim_image=prim_px, overdraw=overdraw_px, samples=1)  # fmt: skip
    # The images the frame presents, and the counts, in one pass.
    presented, (covered, n_reached, overdraw_max) = shown.presented(reached)
    counters["pixels_covered"] = covered
    counters["overdraw"] = float(counters["fragments_written"] / covered) if covered else 0.0
    counters["overdraw_max"] = overdraw_max
    counters["depth_complexity"] = float(counters["fragments"] / n_reached) if n_reached else 0.0
    fb.swap()
    counters["buffer_swaps"] = len(fb.swaps)

    tables: dict[str, dict[str, np.ndarray]] = {}
    if culling is not None and level >= level_index("primitives"):
        tables.update(culling.tables())
    if level >= level_index("primitives") and scissor is None:
        tables.update(_geometry_tables(g.vertices, g.prims, g.polygon, g.st, width, height,
                                       settings.prims))  # fmt: skip
    tables.update(fragment_tables)
    trace = None
    if level >= level_index("counters"):
        meta = {
            "width": width,
            "height": height,
            "level": settings.trace,
            "roi": list(roi) if roi else None,
            "prims": list(settings.prims) if settings.prims is not None else None,
            "scissor": list(scissor) if scissor else None,
            "cull": settings.cull,
            "rules": asdict(rules),
            "counters": counters,
        }
        if samples > 1:  # (single-sampled traces stay as they were)
            meta["samples"] = samples
            meta["centroid"] = settings.centroid
        if settings.polygon_offset != (0.0, 0.0):  # a depth pass
            meta["polygon_offset"] = list(settings.polygon_offset)
        # The fragments' derived columns come from this frame's own geometry.
        deriver = partial(_derive_from, g, rules) if record else derive_columns
        passes = [m.frame.trace for m in maps.values() if m.frame.trace is not None]
        trace = Trace.new(meta, tables, scene, replay, deriver, passes)
    color_image, depth_image = presented
    return Frame(
        width=width,
        height=height,
        color=color_image,
        depth=depth_image,
        counters=counters,
        trace=trace,
        gbuffer=gbuffer,
        buffers=(shown.stencil, shown.prim_image, shown.overdraw),
    )


def _window_rect(rect, height: int) -> tuple[int, int, int, int]:
    """An image rectangle (x0, y0, x1, y1; rows from the top, x1 and y1 exclusive) as window
    pixels (x0, y0, x1, y1 inclusive, y up)."""
    x0, y0, x1, y1 = (int(v) for v in rect)
    return (x0, height - y1, x1 - 1, height - 1 - y0)


def _keep_prims(prim_id: np.ndarray, prims: tuple[int, ...] | None) -> np.ndarray:
    if prims is None:
        return np.ones(len(prim_id), dtype=bool)
    return np.isin(prim_id, np.asarray(prims, dtype=np.int64))


def _geometry_tables(vertices, prims, polygon, st, width, height, prim_filter):
    """The primitives-level tables: vertices, primitives, clip_vertices, setup."""
    keep_p = _keep_prims(prims.prim_id, prim_filter)
    keep_v = np.zeros(len(vertices.vertex_id), dtype=bool)
    keep_v[prims.vertex_ids[keep_p].reshape(-1)] = True
    if prim_filter is None:
        keep_v[:] = True
    ndc = perspective_divide(vertices.clip)
    win = viewport_transform(ndc, width, height)
    v: dict[str, np.ndarray] = {
        "vertex_id": vertices.vertex_id,
        "draw_id": vertices.draw_id,
        "local_id": vertices.local_id,
    }
    for k, c in enumerate("xyzw"):
        v[f"model_{c}"] = vertices.model[:, k]
        v[f"clip_{c}"] = vertices.clip[:, k]
    for k, c in enumerate("xyz"):
        v[f"world_{c}"] = vertices.world[:, k]
        v[f"view_{c}"] = vertices.view[:, k]
        v[f"ndc_{c}"] = ndc[:, k].astype(np.float64)
        v[f"window_{c}"] = win[:, k].astype(np.float64)
    p: dict[str, np.ndarray] = {
        "prim_id": prims.prim_id,
        "draw_id": prims.draw_id,
        "local_id": prims.local_id,
        "status": prims.status,
        "eye_facing": prims.eye_facing,
    }
    for k in range(3):
        p[f"v{k}"] = prims.vertex_ids[:, k]
        p[f"outcode{k}"] = prims.outcode[:, k]
    cv: dict[str, np.ndarray] = {
        "cv_id": polygon.cv_id,
        "prim_id": polygon.prim_id,
        "vertex_id": polygon.vertex_id,
        "plane": polygon.plane,
        "t": polygon.t,
    }
    for k, c in enumerate("xyzw"):
        cv[f"clip_{c}"] = polygon.clip[:, k]
    for k in range(3):
        cv[f"b{k}"] = polygon.bary[:, k]
    s: dict[str, np.ndarray] = {
        "piece_id": st.piece_id,
        "prim_id": st.prim_id,
        "status": st.status,
        "facing": st.facing,
        "area2": st.area2,
        "x0": st.bbox[:, 0],
        "y0": st.bbox[:, 1],
        "x1": st.bbox[:, 2],
        "y1": st.bbox[:, 3],
    }
    for k in range(3):
        s[f"cv{k}"] = st.cv[:, k]
        s[f"wx{k}"], s[f"wy{k}"], s[f"wz{k}"] = (st.window[:, k, j] for j in range(3))
        s[f"iw{k}"] = st.inv_w[:, k]
        for name in ("X", "Y", "A", "B", "C", "bias"):
            s[f"{name}{k}"] = getattr(st, name)[:, k]
    return {
        "vertices": _select(v, keep_v),
        "primitives": _select(p, keep_p),
        "clip_vertices": _select(cv, _keep_prims(polygon.prim_id, prim_filter)),
        "setup": _select(s, _keep_prims(st.prim_id, prim_filter)),
    }


def _fragment_tables(sink, frag_id, positions, rows, colours=True):
    """The fragments-level tables, fragments and merge, of the first ``rows`` rows of the
    sink (``stream.SINK_COLUMNS``), with the columns a trace stores (``schema.DERIVED``
    lists those computed when read). frag_id and ``positions`` (piece_id, x, y) None: the
    rows are the fragments 0, 1, ... (``schema.ROW_NUMBERS``), and which piece and pixel
    each is comes from rasterization when read (``_derive_from``); neither is stored.
    Both tables' frag_id, x, y are the same arrays. ``colours`` False: the float colours
    are derived when read (``_colour_derivable``), and the sink holds none."""
    shared = {}
    if frag_id is not None:
        shared["frag_id"] = frag_id[:rows]
    if positions is not None:
        shared |= {"x": positions["x"][:rows], "y": positions["y"][:rows]}
    f = dict(shared)
    if positions is not None:
        f["piece_id"] = positions["piece_id"][:rows]
    f["z"] = sink["z"][:rows]
    m = dict(shared)
    for name in ("depth", "depth_before", "depth_pass", "stencil_pass", "stencil_before",
                 "stencil_after", "written"):  # fmt: skip
        m[name] = sink[name][:rows]
    for k, c in enumerate("rgba"):
        if colours:
            f[f"color_{c}"] = sink["color"][:rows, k]
        m[f"src_{c}"] = sink["src8"][:rows, k]
        m[f"before_{c}"] = sink["color_before"][:rows, k]
        m[f"after_{c}"] = sink["color_after"][:rows, k]
    return {"fragments": f, "merge": m}


def _kept(frags, height, roi, prim_filter) -> np.ndarray:
    """The fragments the ROI and the prims filter keep."""
    keep = _keep_prims(frags.prim_id, prim_filter)
    if roi is not None:
        x0, y0, x1, y1 = roi
        row = height - 1 - frags.y
        keep &= (frags.x >= x0) & (frags.x < x1) & (row >= y0) & (row < y1)
    return keep


#: Bounding-box pixels of the pieces the recording driver takes at a time: its working
#: memory (~300 bytes a fragment before the trace keeps its columns) is a run's.
RUN_PIXELS = 1 << 19


def _runs(st, budget: int, start: int = 0, stop: int | None = None) -> list[tuple[int, int]]:
    """Runs (start, stop) of consecutive pieces of start..stop whose rasterized bounding
    boxes hold at most ``budget`` pixels together (a larger piece is a run of its own)."""
    box = st.bbox.astype(np.int64)
    area = np.where(st.status == SETUP_STATUS["raster"],
                    (box[:, 2] - box[:, 0] + 1) * (box[:, 3] - box[:, 1] + 1), 0)  # fmt: skip
    total = np.cumsum(area)
    stop = len(area) if stop is None else stop
    runs = []
    while start < stop:
        base = total[start - 1] if start else 0
        end = max(int(np.searchsorted(total, base + budget, side="right")), start + 1)
        runs.append((start, min(end, stop)))
        start = min(end, stop)
    return runs


def _recorded(scene, g, rules, draws, fb, reached, roi, prim_filter, defer=None):
    """A recorded frame's pixel processing: (tables, counters, texture samples, BRDF
    evaluations, the BRDF evaluations forward shading would take); ``defer``: a deferred
    frame's G-buffer (pipeline/deferred.py), which every draw's runs fill (none streams).

    The trace's columns are made once, one row per fragment in primitive order
    (``fragment_counts``; rows a filter leaves unwritten cost no memory), and filled
    where they stay. The draws of an unfiltered trace stream into them, with the samples
    of those that the kernel textures (stream.py's sink: the kernel's speed, the same
    bits); the recording batches' draws and filtered traces take the recording driver, a
    run of pieces at a time (``_runs``), so its working memory is a run's."""
    st = g.st
    counts = fragment_counts(st, rules.subpixel_bits)
    first_frag = np.concatenate((np.zeros(1, np.int64), np.cumsum(counts)))
    total = int(first_frag[-1])
    sink = stream.sink_arrays(total)
    filtered = roi is not None or prim_filter is not None
    # Unfiltered (and forward), the texture samples' frag_id and draw_id are derived when
    # read (``_derived_sample_ids``), and so are the float colours of a frame whose draws
    # are not lit.
    sample_ids = filtered or defer is not None
    if not sample_ids and _colour_derivable(scene, draws.modes):
        sink["color"] = np.empty((0, 4))  # (derived when read; the kernel stores none)
    colours = len(sink["color"]) == total  # (whether the trace stores them)
    # Unfiltered, row r is fragment r (streamed or batched: no ids stored, and no piece
    # or pixel, which rasterization gives when read); filtered, the kept rows' ids and
    # positions.
    frag_id = np.empty(total, dtype=np.int64) if filtered else None
    positions: dict[str, np.ndarray] | None = None
    if filtered:
        positions = {"piece_id": np.empty(total, np.int64), "x": np.empty(total, np.int32),
                     "y": np.empty(total, np.int32)}  # fmt: skip
    samples: dict[str, dict[str, list[np.ndarray]]] = {}
    counters = np.zeros(stream.N_COUNTERS, dtype=np.int64)
    n_samples = rows = n_brdf = n_forward = 0
    recorded = draws.batched | filtered | (defer is not None)
    draw_of_piece = g.prims.draw_id[st.prim_id]
    for first, stop, batched in _segments(recorded, draw_of_piece):
        if not batched:
            part_sink = _sample_sink(counts, first, stop, draws, draw_of_piece)
            part = _stream(st, first, stop, g.vertices, g.prims, draws, rules, fb, reached,
                           scene.camera.eye,
                           stream.sink_tuple(first_frag, sink, part_sink))  # fmt: skip
            counters += part
            n_samples += int(part[stream.K_TEXTURE_SAMPLES])
            if part_sink is not None:
                for column, values in stream.sample_columns(part_sink).items():
                    samples.setdefault("texture_samples", {}).setdefault(column, []).append(values)
            rows = int(first_frag[stop])
            continue
        for run in _runs(st, RUN_PIXELS, first, stop):
            first_id = int(first_frag[run[0]])
            part = _staged_fragments(scene, g.vertices, g.prims, st, rules, draws, fb, reached,
                                     run, record=True, first_id=first_id,
                                     defer=defer)  # fmt: skip
            counters += part.counters
            n_samples += part.texture_samples
            n_brdf += part.brdf_evaluations
            n_forward += part.forward_evaluations
            keep = _kept(part.frags, fb.height, roi, prim_filter) if filtered else slice(None)
            end = rows + len(part.frags.frag_id[keep])
            if frag_id is not None and positions is not None:
                frag_id[rows:end] = part.frags.frag_id[keep]
                positions["piece_id"][rows:end] = st.piece_id[part.frags.piece[keep]]
                positions["x"][rows:end] = part.frags.x[keep]
                positions["y"][rows:end] = part.frags.y[keep]
            for name, values in (("z", part.frags.z), ("color", part.color),
                                 ("depth", part.depth_q), ("src8", part.src8),
                                 *part.rec.items()):  # fmt: skip
                if name != "color" or colours:
                    sink[name][rows:end] = values[keep]
            rows = end
            for name, records in zip(_SAMPLE_TABLES, (
                    part.texture_records, part.procedural_records, part.environment_records,
                    part.lighting_records, part.shadow_records, part.surface_records,
                    part.post_records), strict=True):  # fmt: skip
                if records:
                    table = samples_table(records, part.frags, fb.height, roi, prim_filter)
                    for column, values in table.items():
                        if sample_ids or column not in DERIVED.get(name, ()):
                            samples.setdefault(name, {}).setdefault(column, []).append(values)
    tables = _fragment_tables(sink, frag_id, positions, rows, colours)
    for name in _SAMPLE_TABLES:  # (in this order whichever driver filled them)
        if name in samples:
            tables[name] = {c: np.concatenate(v) if len(v) > 1 else v[0]
                            for c, v in samples[name].items()}  # fmt: skip
    return tables, counters, n_samples, n_brdf, n_forward


#: The per-sample tables of a fragments trace, in the order it holds them.
_SAMPLE_TABLES = ("texture_samples", "procedural_samples", "environment_samples", "lighting",
                  "shadow", "surface_samples", "post")  # fmt: skip


def _sample_sink(counts, first, stop, draws, draw_of_piece):
    """The sink's texture_samples part for the streamed pieces first..stop
    (``stream.sample_arrays``): a row per fragment of their textured draws, in fragment
    order; None where they have none (as the recording driver records no draw without
    fragments)."""
    textured = draws.draw_levels[draw_of_piece[first:stop], 1] > 0
    n = np.where(textured, counts[first:stop], 0)
    if not n.any():
        return None
    first_sample = np.full(len(counts), -1, np.int64)
    first_sample[first:stop] = np.where(textured, np.cumsum(n) - n, -1)
    return stream.sample_arrays(first_sample, int(n.sum()))


def _deferred_untraced(scene, g, rules, draws, fb, reached, defer):
    """An untraced deferred frame's geometry pass: the recording driver over every piece,
    a run at a time, filling the G-buffer ``defer``, nothing stored: (counters, texture
    samples, the BRDF evaluations forward shading would take)."""
    counters = np.zeros(stream.N_COUNTERS, dtype=np.int64)
    n_samples = n_forward = first_id = 0
    for run in _runs(g.st, RUN_PIXELS):
        part = _staged_fragments(scene, g.vertices, g.prims, g.st, rules, draws, fb, reached,
                                 run, record=True, first_id=first_id, defer=defer)  # fmt: skip
        counters += part.counters
        n_samples += part.texture_samples
        n_forward += part.forward_evaluations
        first_id += len(part.frags.frag_id)
    return counters, n_samples, n_forward


#: The derived fragment columns that say which piece and pixel a row is (``_derive_from``).
_POSITIONS = ("piece_id", "x", "y")


def _derived_colours(g: _Geometry, trace: Trace, name: str) -> dict:
    """The float colours of a trace that leaves them out: each fragment's vertex colour at
    its weights, times its texel for a textured draw, draw by draw, as the recording
    driver shades them."""
    scene = trace.scene()
    modes = resolve_shading(scene)
    if not _colour_derivable(scene, modes):
        raise TraceError(
            f"table {name!r} lacks columns {', '.join(COLOURS)}, which only the trace of a "
            f"frame without lit draws leaves out; the trace is corrupt"
        )
    f = trace.table("fragments")
    draw, prim = f["draw_id"], f["prim_id"]
    weights = np.stack([f["p0"], f["p1"], f["p2"]], axis=1)
    colour = np.empty((len(prim), 4))
    bounds = np.searchsorted(draw, np.arange(len(scene.meshes) + 1))
    drawn = np.flatnonzero(np.diff(bounds))  # (fragments in primitive order)
    textured = _textured_draws(scene)
    if textured[drawn].any():
        if "texture_samples" not in trace.table_names:
            raise TraceError(
                f"table {name!r}: the fragments of its textured draws have no texture_samples "
                f"to derive their colours from; the trace is corrupt"
            )
        t = trace.table("texture_samples")
        texels = np.stack([t[c] for c in "rgba"], axis=1)
        first = np.searchsorted(t["frag_id"], bounds)  # (each draw's first sample row)
    for d in drawn.tolist():
        run = slice(bounds[d], bounds[d + 1])
        colour[run] = _vertex_colour(modes[d], g.vertices, g.prims, prim[run], weights[run])
        if textured[d]:
            colour[run] *= texels[first[d] : first[d] + run.stop - run.start]
    return {c: colour[:, k] for k, c in enumerate(COLOURS)}


def _textured_draws(scene: Scene) -> np.ndarray:
    """(D,) bool: the draws that sample a texture, each of whose fragments has a
    texture_samples row."""
    return np.array([m.material.texture is not None for m in scene.meshes], dtype=bool)


def _derived_sample_ids(trace: Trace, name: str, n: int) -> dict:
    """The frag_id and draw_id of an unfiltered trace's texture samples: its textured
    draws' fragments, in order (a row each, as both drivers record them)."""
    draw = trace.table("fragments")["draw_id"]
    frag_id = np.flatnonzero(_textured_draws(trace.scene())[draw])
    if len(frag_id) != n:
        raise TraceError(
            f"table {name!r} holds {n} samples and the trace's textured draws "
            f"{len(frag_id)} fragments; the trace is corrupt"
        )
    return {"frag_id": frag_id.astype(np.int64, copy=False),
            "draw_id": draw[frag_id].astype(np.int32)}  # fmt: skip


def _derive_from(g: _Geometry, rules: Rules, trace: Trace, name: str, stored,
                 column: str) -> dict:  # fmt: skip
    """The derived columns (``schema.DERIVED``) of table ``name``'s stored rows, by the
    equations the frame ran on its geometry ``g``, in two groups, as ``column`` asks:

    - which piece and pixel each row is (piece_id, x, y; the merge table's x, y are the
      fragments' own arrays): an unfiltered single-sampled trace's rows are every
      fragment of the frame in primitive order, which ``rasterize`` gives;
    - the weights, ids and row (``interpolate``) at those pixels, whose depths must be the
      stored ones (a corrupt file's are not)."""
    if name == "merge":
        f = trace.table("fragments")
        return {"x": f["x"], "y": f["y"]}
    if name == "texture_samples":
        return _derived_sample_ids(trace, name, len(stored["u"]))
    n = len(stored["z"])
    if column in COLOURS:
        return _derived_colours(g, trace, name)
    if column in _POSITIONS:
        piece, x, y = rasterize(g.st, rules.subpixel_bits)
        if len(piece) != n:
            raise TraceError(
                f"table {name!r}: the trace holds {n} fragments and its scene rasterizes to "
                f"{len(piece)}; the trace is corrupt"
            )
        return {"piece_id": g.st.piece_id[piece], "x": x, "y": y}
    f = trace.table("fragments")
    piece = np.searchsorted(g.st.piece_id, f["piece_id"])
    frags = interpolate(g.st, piece, f["x"], f["y"],
                        rules.interpolation == "perspective", rules.subpixel_bits)  # fmt: skip
    if not np.array_equal(frags.z, stored["z"]):
        raise TraceError(
            f"table {name!r}: the stored fragments are not those this pipeline rasterizes "
            f"from the trace's scene (their depths differ); the trace is corrupt"
        )
    out = {
        "prim_id": frags.prim_id,
        "draw_id": g.prims.draw_id[frags.prim_id],
        "row": (trace.height - 1 - f["y"]).astype(np.int32),
    }
    for k in range(3):
        out[f"lam{k}"], out[f"b{k}"], out[f"p{k}"] = frags.lam[:, k], frags.b[:, k], frags.p[:, k]
    return out


def _submitted(
    scene: Scene, mode: str, width: int, height: int, rules: Rules
) -> tuple[np.ndarray, CullRecord | None]:
    """The ids of the draws the vertex stage gets, those ``mode`` does not cull
    (pipeline/cull.py), and the culling record (None without culling)."""
    if mode == "none":
        return submitted_draws(len(scene.meshes), None), None

    def depth_of(prepass: Scene) -> np.ndarray:  # the occlusion prepass: this pipeline
        return run_frame(prepass, width, height, FrameSettings(rules=rules)).depth

    culling = cull_objects(scene, mode, depth_of)
    return submitted_draws(len(scene.meshes), culling), culling


#: The geometry each loaded trace's derived columns were computed from (``derive_columns``:
#: built once a trace, for each group of columns it derives).
_LOADED_GEOMETRY: weakref.WeakKeyDictionary[Trace, tuple[_Geometry, Rules]] = (
    weakref.WeakKeyDictionary()
)


def derive_columns(trace: Trace, name: str, stored, column: str) -> dict:
    """The derived columns of a loaded trace's table: its geometry rebuilt exactly from
    its scene, rules, culling and scissor (``_derive_from``)."""
    if trace not in _LOADED_GEOMETRY:
        try:
            rules = Rules(**trace.meta["rules"])
        except TypeError as exc:
            raise TraceError(f"trace rules are not understood: {exc}") from None
        scene = trace.scene()
        submitted, _ = _submitted(scene, str(trace.meta.get("cull", "none")), trace.width,
                                  trace.height, rules)  # fmt: skip
        scissor = trace.meta.get("scissor")
        win_scissor = None if scissor is None else _window_rect(scissor, trace.height)
        g = _geometry(scene, trace.width, trace.height, rules, win_scissor, {}, submitted)
        _LOADED_GEOMETRY[trace] = (g, rules)
    g, rules = _LOADED_GEOMETRY[trace]
    return _derive_from(g, rules, trace, name, stored, column)


def _multisampled_tables(staged, st, prims, height, roi, prim_filter):
    """A multisampled frame's fragments-level tables (its fragments in one batch): the
    fragments and merge tables with the weights stored (centroid interpolation moves a
    fragment's point by a shift the trace cannot derive), the texture and procedural
    samples, and the per-sample table."""
    frags = staged.frags
    keep = _kept(frags, height, roi, prim_filter)
    sink = {"piece_id": st.piece_id[frags.piece], "x": frags.x, "y": frags.y, "z": frags.z,
            "color": staged.color, "depth": staged.depth_q, "src8": staged.src8,
            **{k: v for k, v in staged.rec.items() if k != "depth"}}  # fmt: skip
    kept = {name: values[keep] for name, values in sink.items()}
    filtered = roi is not None or prim_filter is not None
    # (The positions are stored: a fragment is a pixel with a covered sample, which
    # ``rasterize`` does not give.)
    tables = _fragment_tables(kept, frags.frag_id[keep] if filtered else None, kept,
                              int(keep.sum()))  # fmt: skip
    f = tables["fragments"]
    f["prim_id"] = frags.prim_id[keep]
    f["draw_id"] = prims.draw_id[f["prim_id"]]
    f["row"] = (height - 1 - f["y"]).astype(np.int32)
    for k in range(3):
        f[f"lam{k}"], f[f"b{k}"], f[f"p{k}"] = (frags.lam[keep, k], frags.b[keep, k],
                                                frags.p[keep, k])  # fmt: skip
    for name, records in (("texture_samples", staged.texture_records),
                          ("procedural_samples", staged.procedural_records),
                          ("environment_samples", staged.environment_records),
                          ("lighting", staged.lighting_records),
                          ("shadow", staged.shadow_records),
                          ("surface_samples", staged.surface_records),
                          ("post", staged.post_records)):  # fmt: skip
        if records:
            tables[name] = samples_table(records, frags, height, roi, prim_filter)
    if staged.sample_table is not None:
        # the rows of the kept fragments (frag_id is the batch's row: one batch from 0)
        tables["samples"] = _select(staged.sample_table, keep[staged.sample_table["frag_id"]])
    return tables


def _select(cols: dict[str, np.ndarray], keep: np.ndarray) -> dict[str, np.ndarray]:
    """The rows ``keep`` of every column. Unfiltered columns stay as they are, strided views
    of the stage arrays included (copying 40 columns of a 172k-fragment frame cost 12 ms);
    saving makes them contiguous."""
    if keep.all():
        return dict(cols)
    return {k: v[keep] for k, v in cols.items()}


def replay(trace: Trace, level: str, scissor: tuple[int, int, int, int] | None) -> Trace:
    """Re-run ``trace``'s frame exactly, at ``level``, optionally only inside ``scissor``.

    The pipeline is deterministic, so the replayed rows equal those a full trace of the
    original frame would hold (fragment ids are those of the scissored run).
    """
    try:
        rules = Rules(**trace.meta["rules"])
    except TypeError as exc:
        raise TraceError(f"trace rules are not understood: {exc}") from None
    settings = FrameSettings(trace=level, rules=rules, scissor=scissor,
                             samples=int(trace.meta.get("samples", 1)),
                             centroid=bool(trace.meta.get("centroid", False)),
                             cull=str(trace.meta.get("cull", "none")),
                             polygon_offset=_offset_of(trace.meta))  # fmt: skip
    frame = run_frame(trace.scene(), trace.width, trace.height, settings)
    assert frame.trace is not None
    return frame.trace


def _offset_of(meta: dict[str, Any]) -> tuple[float, float]:
    """A trace's polygon offset (a depth pass's; (0, 0) when the meta has none)."""
    factor, units = meta.get("polygon_offset", (0.0, 0.0))
    return float(factor), float(units)


def load_trace(path: str | os.PathLike[str]) -> Trace:
    """Read a trace file (``Trace.load``) that replays through this pipeline."""
    return Trace.load(path, replayer=replay, deriver=derive_columns)


def render(
    scene: Scene,
    width: int,
    height: int,
    trace: str = "off",
    roi: tuple[int, int, int, int] | None = None,
    prims: tuple[int, ...] | None = None,
    rules: Rules = GL,
    samples: int = 1,
    centroid: bool = False,
    deferred: bool = False,
    cull: str = "none",
) -> Frame:
    """Render ``scene`` at width x height; see FrameSettings for the arguments."""
    settings = FrameSettings(trace=trace, roi=roi, prims=prims, rules=rules, samples=samples,
                             centroid=centroid, deferred=deferred, cull=cull)  # fmt: skip
    return run_frame(scene, width, height, settings)


def warm_up() -> float:
    """Compile (or load from numba's cache) every kernel on a one-triangle frame, through
    both drivers (the streaming one untraced, the recording one at ``fragments``), and the
    culling stage's tests (hierarchical in the untraced frame, flat beside it).

    Returns:
        Seconds it took: the JIT cost a first render would otherwise hide in its frame time.
    """
    import time

    from rtgp_lab.scene.model import Camera, Mesh

    start = time.perf_counter()
    tri = np.array([[-1.0, -1.0, 0.0, 1.0], [1.0, -1.0, 0.0, 1.0], [0.0, 1.0, -2.0, 1.0]])
    mesh = Mesh("warm-up", tri, np.array([[0, 1, 2]]), colors=np.ones((3, 4)))
    scene = Scene("warm-up", Camera(np.eye(4), np.eye(4)), (mesh,))
    run_frame(scene, 4, 4, FrameSettings(trace="counters", cull="hierarchical"))
    run_frame(scene, 4, 4, FrameSettings(trace="fragments"))
    cull_objects(scene, "flat")
    return time.perf_counter() - start
