"""``rtgp simplify MESH --target N``: a quadric-error simplification, collapse by collapse.

    rtgp simplify icosphere --target 200     the simplification screen (``tui.simplify``)
    rtgp simplify nut --target 10%           a mesh pyvista ships, to a tenth of its faces
    rtgp simplify part.obj --target 500      a mesh file (whatever trimesh reads)
    rtgp simplify --list                     the built-in meshes

MESH is a built-in mesh (``MESHES``) or a mesh file; ``--target`` is a face count from 1 to
the mesh's faces, or a percentage of them. Every error (an unknown mesh, an unreadable file,
a target out of range) is one line, exit status 2, before the screen opens.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable
from pathlib import Path

import numpy as np

from rtgp_lab.commands.args import UsageError, need_terminal

Mesh = tuple[np.ndarray, np.ndarray]


def _icosphere() -> Mesh:
    from rtgp_lab.scene.meshes import icosphere

    m = icosphere(3)
    return m.positions, m.indices


def _slab(holes: int) -> Callable[[], Mesh]:
    def make() -> Mesh:
        from rtgp_lab.mesh.shapes import torus_slab

        return torus_slab(holes)

    return make


def _pyvista(name: str) -> Callable[[], Mesh]:
    def make() -> Mesh:
        from rtgp_lab.study.simplification import pyvista_mesh

        return pyvista_mesh(name)

    return make


#: name -> (what it is, its maker).
MESHES: dict[str, tuple[str, Callable[[], Mesh]]] = {
    "icosphere": ("an icosphere of 1280 faces (3 subdivisions)", _icosphere),
    "torus": ("a one-hole slab, genus 1 (voxel faces)", _slab(1)),
    "two_torus": ("a two-hole slab, genus 2 (voxel faces)", _slab(2)),
    "nut": ("pyvista's nut", _pyvista("nut")),
    "airplane": ("pyvista's airplane", _pyvista("airplane")),
    "ant": ("pyvista's ant", _pyvista("ant")),
}


def add_arguments(c: argparse.ArgumentParser) -> None:
    """The ``simplify`` command's arguments."""
    c.add_argument("mesh", nargs="?", help=f"a built-in mesh ({', '.join(MESHES)}) or a "
                   "mesh file (obj, ply, stl, glb, off ...)")  # fmt: skip
    c.add_argument("--target", help="faces to keep: a count from 1 to the mesh's faces, or "
                   "a percentage such as 10%%")  # fmt: skip
    c.add_argument("--list", action="store_true", help="list the built-in meshes")


def load_mesh(name: str) -> Mesh:
    """(vertices, faces) of a built-in mesh or a mesh file."""
    if name in MESHES:
        return MESHES[name][1]()
    path = Path(name)
    if not path.suffix:
        raise UsageError(f"mesh {name!r}: not a built-in mesh ({', '.join(MESHES)}) "
                         "nor a mesh file")  # fmt: skip
    from rtgp_lab.scene.meshes import MeshFileError, load_mesh_file

    try:
        m = load_mesh_file(path)
    except MeshFileError as error:
        raise UsageError(f"mesh {name!r}: {error}") from None
    return m.positions, m.indices


def parse_target(text: str | None, faces: int) -> int:
    """``--target``: N (1..faces) or P% (of the faces, rounded, at least 1)."""
    expected = f"expected a face count from 1 to {faces} or a percentage from 0 to 100"
    if text is None:
        raise UsageError(f"--target is required: {expected}")
    try:
        if text.endswith("%"):
            percent = float(text[:-1])
            if not 0.0 < percent <= 100.0:  # also refuses NaN
                raise ValueError
            value = max(1, round(faces * percent / 100.0))
        else:
            value = int(text)
    except ValueError:
        raise UsageError(f"--target {text!r}: {expected}") from None
    if not 1 <= value <= faces:
        raise UsageError(f"--target {text!r}: {expected}")
    return value


def prepare(args: argparse.Namespace):
    """The screen's model: the mesh loaded, checked and simplified (errors are one line)."""
    if args.mesh is None:
        raise UsageError(f"a mesh is required: one of {', '.join(MESHES)} or a mesh file")
    vertices, faces = load_mesh(args.mesh)
    target = parse_target(args.target, len(faces))
    from rtgp_lab.mesh.simplify import simplify_recorded
    from rtgp_lab.tui.simplify.model import SimplifyModel

    record = simplify_recorded(vertices, faces, target)
    return SimplifyModel(vertices, faces, record, Path(args.mesh).stem)


def cmd_simplify(args: argparse.Namespace) -> int:
    """Run ``rtgp simplify``."""
    if args.list:
        for name, (summary, _) in MESHES.items():
            print(f"{name:<10} {summary}")
        return 0
    model = prepare(args)
    need_terminal("simplification screen")
    from rtgp_lab.tui.simplify import run

    return run(model)
