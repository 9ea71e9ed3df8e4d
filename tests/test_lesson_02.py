"""Lesson 02 (polygon meshes) runs headless and prints the figures theory predicts."""

from __future__ import annotations

import itertools
import pathlib

import pytest

from lessons import load_lesson


@pytest.fixture(scope="module")
def lesson02(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, float], pathlib.Path]:
    out = tmp_path_factory.mktemp("lesson_02")
    return load_lesson("02_meshes.py").run(out), out


def test_grid_walks(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """A 3x2 grid: 36 inner half-edges and one per rim edge (2·(3 + 2) = 10); an inner vertex
    of a regular grid has 6 neighbours; the loop visits the 10 rim vertices."""
    f, _ = lesson02
    assert f["grid_boundary_half_edges"] == 10 and f["grid_half_edges"] == 36 + 10
    assert f["ring_size"] == 6 and f["loop_size"] == 10


def test_euler(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """χ = 2 − 2g − b: sphere 2, torus 0, two-holed torus −2, disc 1, tube 0."""
    f, _ = lesson02
    for name, chi, genus, loops in (("sphere", 2, 0, 0), ("torus", 0, 1, 0),
                                    ("two_holed", -2, 2, 0), ("disc", 1, 0, 1),
                                    ("tube", 0, 0, 2)):  # fmt: skip
        assert (f[f"chi_{name}"], f[f"genus_{name}"], f[f"loops_{name}"]) == (chi, genus, loops)


def test_consolidation(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """14 triangles' 42 corners weld into the cube's 8; one repeat, one sliver, one flip."""
    f, _ = lesson02
    assert (f["soup_corners"], f["welded_vertices"]) == (42, 8)
    assert (f["degenerate"], f["duplicates"], f["flipped"], f["soup_chi"]) == (1, 1, 1, 2)


def test_normals(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """Angle weighting gives the corner its diagonal; the others lean to the face split in
    two (normal (1, 2, 2)/3: acos(5/(3√3)) = 15.79°)."""
    f, _ = lesson02
    assert f["normal_off_angle"] == pytest.approx(0.0, abs=1e-9)
    for w in ("uniform", "area"):
        assert f[f"normal_off_{w}"] == pytest.approx(15.7932, abs=1e-3)


def test_simplification(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """The nut keeps its genus; the face counts are the targets; 10 % errs more than 50 %
    in RMS; the replay is the same mesh; the figure is written."""
    f, out = lesson02
    assert f["genus_after"] == 1 and f["replay_same"] == 1
    assert 521 <= f["faces_50"] <= 523 and 259 <= f["faces_25"] <= 261
    assert 102 <= f["faces_10"] <= 104
    assert f["rms_10"] > f["rms_50"] > 0
    assert (out / "simplification.png").stat().st_size > 10_000


def test_subdivision(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """Each Loop level quadruples the faces and keeps χ = 2; the octahedron rounds: the
    spread of the surface's radii falls level by level (about 1 − 1/√3 on the octahedron,
    whose face centres are at 1/√3 and corners at 1)."""
    f, _ = lesson02
    assert f["subdiv_spread_0"] == pytest.approx(1 - 1 / 3**0.5, abs=0.02)
    for level in range(4):
        assert f[f"subdiv_faces_{level}"] == 8 * 4**level and f[f"subdiv_chi_{level}"] == 2
    for level in range(1, 4):
        assert f[f"subdiv_spread_{level}"] < f[f"subdiv_spread_{level - 1}"]


def test_catmull_clark(lesson02: tuple[dict[str, float], pathlib.Path]) -> None:
    """The cube's quads ×4 a level; its corner steps to 5/9 (Q = 1/3, R = 2/3, valence 3)
    and converges on the limit point 1/2 (hand-derived from the limit mask), which the mask
    gives at every level."""
    f, _ = lesson02
    assert f["cc_corner_1"] == pytest.approx(5 / 9)
    for level in range(5):
        assert f[f"cc_quads_{level}"] == 6 * 4**level
        assert f[f"cc_limit_{level}"] == pytest.approx(0.5, abs=1e-12)
    gaps = [f[f"cc_corner_{level}"] - 0.5 for level in range(5)]
    assert all(a > b > 0 for a, b in itertools.pairwise(gaps))
