"""The studies ``rtgp study NAME`` can run: name -> ``run(out)``.

Each study prints its terminal table, writes its chart(s) into ``out`` (None: print only) and
returns its results as a JSON-ready dict. Entries import their module only when called, so
listing the studies stays cheap. Register a new study by adding one entry here.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any


def _ao(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.ao import run

    return run(out)


def _brdf_furnace(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.brdf_furnace import run

    return run(out)


def _fresnel(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.fresnel import run

    return run(out)


def _integrators(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.integrators import run

    return run(out)


def _shadow_bias(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.shadow_bias import run

    return run(out)


def _ray_sphere(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.ray_sphere import run

    return run(out)


def _ray_triangle(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.ray_triangle import run

    return run(out)


def _noise(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.noise import run

    return run(out)


def _procedural_aa(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.procedural_aa import run

    return run(out)


def _texture_filtering(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.texture_filtering import run

    return run(out)


def _antialiasing(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.antialiasing import run

    return run(out)


def _bounding_volumes(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.bounding_volumes import run

    return run(out)


def _broad_phase(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.broad_phase import run

    return run(out)


def _solvers(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.solvers import run

    return run(out)


def _springs(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.springs import run

    return run(out)


def _spatial(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.spatial import run

    return run(out)


def _simplification(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.simplification import run

    return run(out)


def _lod(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.lod import run

    return run(out)


def _shadow_volumes(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.shadow_volumes import run

    return run(out)


def _culling(out: Path | None) -> dict[str, Any]:
    from rtgp_lab.study.culling import run

    return run(out)


STUDIES: dict[str, Callable[[Path | None], dict[str, Any]]] = {
    "antialiasing": _antialiasing,
    "ao": _ao,
    "bounding-volumes": _bounding_volumes,
    "brdf-furnace": _brdf_furnace,
    "broad-phase": _broad_phase,
    "fresnel": _fresnel,
    "culling": _culling,
    "integrators": _integrators,
    "lod": _lod,
    "noise": _noise,
    "procedural-aa": _procedural_aa,
    "ray-sphere": _ray_sphere,
    "ray-triangle": _ray_triangle,
    "shadow-bias": _shadow_bias,
    "shadow-volumes": _shadow_volumes,
    "simplification": _simplification,
    "solvers": _solvers,
    "spatial": _spatial,
    "springs": _springs,
    "texture-filtering": _texture_filtering,
}
