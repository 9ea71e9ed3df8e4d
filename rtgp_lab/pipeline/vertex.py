"""Vertex shading: model -> world -> view -> clip positions, and the varyings.

Shapes (N vertices of all draws, concatenated in draw order):
    model: (N, 4) float64 homogeneous model coordinates
    world, view: (N, 4) float64
    clip: (N, 4) float32, as gl_Position (computed in float32 from a float32 clip_from_model,
        like a GPU vertex shader)
    color: (N, 4) float64 base colour, or the lit colour for gouraud / flat shading
    normal: (N, 3) float64 world-space unit normal (zeros when the draw is unlit and not
        environment-mapped)
    position: (N, 3) float64 world position (the point-light and view vectors need it)
    uv: (N, 2) float64 (zeros when the mesh has none)
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from rtgp_lab.pipeline.shade import SHADING_CODES, DrawShading, lit_color
from rtgp_lab.scene.meshes import vertex_normals
from rtgp_lab.scene.model import Scene

#: Draws of at least this many vertices divide by w a column at a time (three calls: on
#: the eight-vertex boxes of the city scene's 2,500 draws one call was cheaper).
_COLUMNS_FROM = 256


@dataclass(frozen=True)
class Vertices:
    """Output of the vertex stage; ``vertex_id`` is the row index."""

    vertex_id: np.ndarray  # (N,) int64, global over the frame
    draw_id: np.ndarray  # (N,) int32
    local_id: np.ndarray  # (N,) int64 index inside its mesh
    model: np.ndarray
    world: np.ndarray
    view: np.ndarray
    clip: np.ndarray
    color: np.ndarray
    normal: np.ndarray
    position: np.ndarray
    uv: np.ndarray


@dataclass(frozen=True)
class Draws:
    """Per-draw constants: the index ranges and the shading of each mesh (a draw not
    submitted has no vertices and no primitives: its range is empty)."""

    vertex_base: np.ndarray  # (D,) int64 first global vertex id of each draw
    prim_base: np.ndarray  # (D,) int64 first global primitive id of each draw
    shading: np.ndarray  # (D,) int8 SHADING_CODES


def resolve_shading(scene: Scene) -> list[str]:
    """The shading mode of every draw, with ``auto`` resolved (unlit without lights)."""
    modes: list[str] = []
    for mesh in scene.meshes:
        mode: str = mesh.material.shading
        if mode == "auto":
            mode = "blinn_phong" if scene.lights else "unlit"
        modes.append(mode)
    return modes


def shade_vertices(scene: Scene, submitted: np.ndarray | None = None) -> tuple[Vertices, Draws]:
    """Run the vertex shader of every draw submitted (``submitted``: their ids in draw order,
    None = all; the others culled, pipeline/cull.py), each writing its rows of the frame's
    arrays (in draw order; no per-draw arrays concatenated afterwards)."""
    clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
    view_from_world_t = np.asarray(scene.camera.view_from_world, dtype=np.float64).T
    eye = scene.camera.eye
    modes = resolve_shading(scene)
    meshes = scene.meshes
    submitted = np.arange(len(meshes)) if submitted is None else submitted
    counts = np.zeros(len(meshes), dtype=np.int64)
    n_prims = np.zeros(len(meshes), dtype=np.int64)
    for d in submitted.tolist():
        counts[d] = len(meshes[d].positions)
        n_prims[d] = len(meshes[d].indices)
    vertex_base = np.cumsum(counts) - counts
    n_all = int(counts.sum())
    out = Vertices(
        vertex_id=np.arange(n_all, dtype=np.int64),
        draw_id=np.repeat(np.arange(len(counts), dtype=np.int32), counts),
        local_id=np.arange(n_all, dtype=np.int64) - np.repeat(vertex_base, counts),
        model=np.ones((n_all, 4)),
        world=np.empty((n_all, 4)),
        view=np.empty((n_all, 4)),
        clip=np.empty((n_all, 4), dtype=np.float32),
        color=np.empty((n_all, 4)),
        normal=np.zeros((n_all, 3)),
        position=np.empty((n_all, 3)),
        uv=np.zeros((n_all, 2)),
    )
    # The normal matrices of the draws that need normals (lit or environment-mapped), in
    # one batch.
    with_normals = [
        d
        for d in submitted.tolist()
        if modes[d] != "unlit" or meshes[d].material.environment is not None
    ]
    matrices = _normal_matrices([meshes[d].world_from_model for d in with_normals])
    normal_matrix = dict(zip(with_normals, matrices, strict=True))
    # The GPU sees a float32 uniform and float32 attributes and computes in float32.
    with np.errstate(all="ignore"):  # NaN / inf inputs are dropped by assembly
        for draw_id in submitted.tolist():
            mesh = meshes[draw_id]
            rows = slice(int(vertex_base[draw_id]), int(vertex_base[draw_id] + counts[draw_id]))
            model = out.model[rows]
            model[:, : mesh.positions.shape[1]] = mesh.positions
            world_from_model = np.asarray(mesh.world_from_model, dtype=np.float64)
            clip_from_model = clip_from_world @ world_from_model
            world = out.world[rows]
            np.matmul(model.astype(np.float32), clip_from_model.astype(np.float32).T,
                      out=out.clip[rows])  # fmt: skip
            np.matmul(model, world_from_model.T, out=world)
            np.matmul(world, view_from_world_t, out=out.view[rows])
            if len(world) < _COLUMNS_FROM:
                np.divide(world[:, :3], world[:, 3:4], out=out.position[rows])
            else:  # (the same quotients a column at a time: 3x faster on large draws)
                for c in range(3):
                    np.divide(world[:, c], world[:, 3], out=out.position[rows, c])
            base = mesh.colors if mesh.colors is not None else [mesh.material.color]
            out.color[rows] = np.asarray(base, dtype=np.float64)
            if draw_id in normal_matrix:
                normals = (mesh.normals if mesh.normals is not None
                           else vertex_normals(mesh.positions[:, :3], mesh.indices))  # fmt: skip
                np.matmul(np.asarray(normals, dtype=np.float64), normal_matrix[draw_id],
                          out=out.normal[rows])  # fmt: skip
            if mesh.uvs is not None:
                out.uv[rows] = mesh.uvs
    # Unit normals, only on the rows of the draws that have them (the others stay zero):
    # runs of consecutive such draws' rows at a time.
    for start, stop in _runs([(int(vertex_base[d]), int(vertex_base[d] + counts[d]))
                              for d in with_normals]):  # fmt: skip
        out.normal[start:stop] = _unit(out.normal[start:stop])
    # Gouraud and flat draws are lit per vertex, by the unit normals.
    for draw_id in with_normals:
        mode = modes[draw_id]
        if mode in ("gouraud", "flat"):
            rows = slice(int(vertex_base[draw_id]), int(vertex_base[draw_id] + counts[draw_id]))
            out.color[rows] = lit_color(
                DrawShading.of(meshes[draw_id].material, mode), out.normal[rows],
                out.position[rows], out.color[rows], scene.lights, eye,
            )  # fmt: skip
    draws = Draws(
        vertex_base=vertex_base,
        prim_base=np.cumsum(n_prims) - n_prims,
        shading=np.asarray([SHADING_CODES[m] for m in modes], dtype=np.int8),
    )
    return out, draws


def _normal_matrices(world_from_model: list[np.ndarray]) -> np.ndarray:
    """(K, 3, 3) the transposes M = inverse(W_3x3)^T of the draws' normal matrices, so that
    n_world = normalize(inverse(W_3x3)^T · n) = normalize(n · M) for row vectors n:
    normals need the inverse transpose. One batched inverse for all the draws."""
    if not world_from_model:  # (an unlit frame's: no inverse to take)
        return np.empty((0, 3, 3))
    w = np.asarray(world_from_model, dtype=np.float64).reshape(-1, 4, 4)
    return np.linalg.inv(w[:, :3, :3])


def _runs(ranges: list[tuple[int, int]]) -> list[tuple[int, int]]:
    """Row ranges (start, stop), ascending, with each one that starts where the last
    stopped merged into it."""
    runs: list[tuple[int, int]] = []
    for start, stop in ranges:
        if runs and runs[-1][1] == start:
            runs[-1] = (runs[-1][0], stop)
        else:
            runs.append((start, stop))
    return runs


def _unit(n: np.ndarray) -> np.ndarray:
    """n / |n| row by row (zero where |n| is zero or NaN)."""
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)
