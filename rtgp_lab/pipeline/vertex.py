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
    """Per-draw constants: the index ranges and the shading of each mesh."""

    vertex_base: np.ndarray  # (D,) int64 first global vertex id of each draw
    prim_base: np.ndarray  # (D,) int64 first global primitive id of each draw
    shading: np.ndarray  # (D,) int8 SHADING_CODES
    clip_from_model: np.ndarray  # (D, 4, 4) float64
    world_from_model: np.ndarray  # (D, 4, 4) float64


def resolve_shading(scene: Scene) -> list[str]:
    """The shading mode of every draw, with ``auto`` resolved (unlit without lights)."""
    modes: list[str] = []
    for mesh in scene.meshes:
        mode: str = mesh.material.shading
        if mode == "auto":
            mode = "blinn_phong" if scene.lights else "unlit"
        modes.append(mode)
    return modes


def shade_vertices(scene: Scene) -> tuple[Vertices, Draws]:
    """Run the vertex shader of every draw and concatenate the results in draw order."""
    clip_from_world = scene.camera.clip_from_view @ scene.camera.view_from_world
    eye = scene.camera.eye
    modes = resolve_shading(scene)
    parts: dict[str, list[np.ndarray]] = {k: [] for k in Vertices.__dataclass_fields__}
    vertex_base, prim_base, shading, cfm, wfm = [], [], [], [], []
    n_vertices = n_prims = 0
    for draw_id, (mesh, mode) in enumerate(zip(scene.meshes, modes, strict=True)):
        n = len(mesh.positions)
        model = np.ones((n, 4))
        model[:, : mesh.positions.shape[1]] = mesh.positions
        world_from_model = np.asarray(mesh.world_from_model, dtype=np.float64)
        clip_from_model = clip_from_world @ world_from_model
        # The GPU sees a float32 uniform and float32 attributes and computes in float32.
        with np.errstate(all="ignore"):  # NaN / inf inputs are dropped by assembly
            clip = (model.astype(np.float32) @ clip_from_model.astype(np.float32).T).astype(
                np.float32
            )
            world = model @ world_from_model.T
            view = world @ scene.camera.view_from_world.T
            position = world[:, :3] / world[:, 3:4]
        base = (
            np.asarray(mesh.colors, dtype=np.float64)
            if mesh.colors is not None
            else np.tile(np.asarray(mesh.material.color, dtype=np.float64), (n, 1))
        )
        normal = np.zeros((n, 3))
        color = base
        if mode != "unlit" or mesh.material.environment is not None:
            normals = (
                mesh.normals
                if mesh.normals is not None
                else vertex_normals(mesh.positions[:, :3], mesh.indices)
            )
            normal = _world_normals(world_from_model, np.asarray(normals, dtype=np.float64))
            if mode in ("gouraud", "flat"):
                color = lit_color(
                    DrawShading.of(mesh.material, mode), normal, position, base, scene.lights, eye
                )
        uv = np.zeros((n, 2)) if mesh.uvs is None else np.asarray(mesh.uvs, dtype=np.float64)
        parts["vertex_id"].append(np.arange(n_vertices, n_vertices + n, dtype=np.int64))
        parts["draw_id"].append(np.full(n, draw_id, dtype=np.int32))
        parts["local_id"].append(np.arange(n, dtype=np.int64))
        for name, value in (
            ("model", model),
            ("world", world),
            ("view", view),
            ("clip", clip),
            ("color", color),
            ("normal", normal),
            ("position", position),
            ("uv", uv),
        ):
            parts[name].append(value)
        vertex_base.append(n_vertices)
        prim_base.append(n_prims)
        shading.append(SHADING_CODES[mode])
        cfm.append(clip_from_model)
        wfm.append(world_from_model)
        n_vertices += n
        n_prims += len(mesh.indices)
    widths = {
        "model": 4,
        "world": 4,
        "view": 4,
        "clip": 4,
        "color": 4,
        "normal": 3,
        "position": 3,
        "uv": 2,
    }
    arrays = {}
    for name, chunks in parts.items():
        if chunks:
            arrays[name] = np.concatenate(chunks)
        else:
            dtype = {
                "vertex_id": np.int64,
                "draw_id": np.int32,
                "local_id": np.int64,
                "clip": np.float32,
            }.get(name, np.float64)
            arrays[name] = np.zeros((0, widths[name]) if name in widths else 0, dtype=dtype)
    arrays["clip"] = np.ascontiguousarray(arrays["clip"], dtype=np.float32)
    draws = Draws(
        vertex_base=np.asarray(vertex_base, dtype=np.int64),
        prim_base=np.asarray(prim_base, dtype=np.int64),
        shading=np.asarray(shading, dtype=np.int8),
        clip_from_model=np.asarray(cfm, dtype=np.float64).reshape(-1, 4, 4),
        world_from_model=np.asarray(wfm, dtype=np.float64).reshape(-1, 4, 4),
    )
    return Vertices(**arrays), draws


def _world_normals(world_from_model: np.ndarray, normals: np.ndarray) -> np.ndarray:
    """n_world = normalize(inverse(W_3x3)^T · n): normals need the inverse transpose."""
    normal_matrix = np.linalg.inv(world_from_model[:3, :3]).T
    n = normals @ normal_matrix.T
    length = np.linalg.norm(n, axis=1, keepdims=True)
    return np.divide(n, length, out=np.zeros_like(n), where=length > 0)
