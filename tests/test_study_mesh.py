"""The simplification and culling studies run headless, chart their figures and mark
their failures; assertions on counts and errors, never on times."""

from __future__ import annotations

import pathlib
from typing import Any

import pytest

from rtgp_lab.mesh.lod import (
    BAYER4,
    cross_fade,
    dither,
    fade_weight,
    lod_chain,
    projected_error,
    select_level,
)
from rtgp_lab.study.culling import CullingStudySettings
from rtgp_lab.study.culling import run as run_culling
from rtgp_lab.study.lod import FOVY, LodStudySettings, bumpy_sphere
from rtgp_lab.study.lod import run as run_lod
from rtgp_lab.study.registry import STUDIES
from rtgp_lab.study.simplification import PEER_BOUND, SimplificationStudySettings
from rtgp_lab.study.simplification import run as run_simplification


@pytest.fixture(scope="module")
def simplification(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_simplification")
    settings = SimplificationStudySettings(fractions=(0.1,), samples=2000, repeats=1)
    return run_simplification(out, settings), out


@pytest.fixture(scope="module")
def culling(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_culling")
    settings = CullingStudySettings(blocks=12, width=64, height=48, repeats=1, sizes=(4, 8, 12))
    return run_culling(out, settings), out


def test_studies_are_registered() -> None:
    assert {"simplification", "culling", "lod"} <= set(STUDIES)


def test_simplification_reaches_the_targets_within_the_bound(simplification) -> None:
    """Both methods reach (about) the target; ours is within the bound of the peer at 10 %
    on every mesh and far better on the airplane, where the peer tears the non-manifold
    joints; the chart is written."""
    result, out = simplification
    for name, data in result["meshes"].items():
        for method, rows in data["rows"].items():
            for r in rows:
                assert 0.9 * r["target"] <= r["faces"] <= r["target"], (name, method, r)
        assert data["ratio_at_10"] <= PEER_BOUND, name
        assert not data["rows"]["ours"][0]["failed"] or name == "ant"  # the ant's legs go
    assert result["meshes"]["airplane"]["ratio_at_10"] < 0.5
    assert (out / "simplification.png").stat().st_size > 20_000


def test_culling_keeps_the_image_and_saves_the_outside(culling) -> None:
    """Every mode's image is the unculled one; flat and hierarchical submit the same
    objects and triangles, fewer than none from the street; the hierarchy tests less; the
    overlook (everything in view) is marked failed for both frustum culling modes."""
    result, out = culling
    for name, rows in result["views"].items():
        assert all(r["same_image"] for r in rows.values()), name
        assert rows["flat"]["objects"] == rows["hierarchical"]["objects"]
        assert rows["flat"]["triangles"] == rows["hierarchical"]["triangles"]
        assert rows["hierarchical"]["plane_tests"] < rows["flat"]["plane_tests"]
    street = result["views"]["street"]
    assert street["flat"]["triangles"] < street["none"]["triangles"]
    assert street["none"]["triangles"] - street["flat"]["triangles"] == 12 * (
        street["none"]["objects"] - street["flat"]["objects"]
    )
    # Occlusion keeps at most what the frustum keeps, and from the street, fewer.
    for rows in result["views"].values():
        assert rows["occlusion"]["objects"] <= rows["hierarchical"]["objects"]
    assert street["occlusion"]["objects"] < street["hierarchical"]["objects"]
    overlook = result["views"]["overlook"]
    assert overlook["flat"]["failed"] and overlook["hierarchical"]["failed"]
    assert not street["occlusion"]["failed"]
    assert not street["flat"]["failed"] and not street["none"]["failed"]
    # The city has no cells: portals submit what the frustum does, marked failed.
    assert street["portals"]["blocker"] == "the scene has no cells" and street["portals"]["failed"]
    assert street["portals"]["objects"] == street["hierarchical"]["objects"]
    assert set(result["per_object"]) == set(result["views"])
    assert (out / "culling.png").stat().st_size > 20_000


def test_culling_study_portals_on_the_rooms(culling) -> None:
    """On the rooms, portals keep the image, submit fewer draws and triangles than the
    frustum alone (the rooms behind walls), having reached more than one cell; the
    triangles saved are those of the draws not submitted (two a panel, twelve a box, so
    between 2 and 12 times as many)."""
    result, _ = culling
    rooms = result["rooms"]
    assert all(r["same_image"] for r in rooms.values())
    portals, frustum = rooms["portals"], rooms["hierarchical"]
    assert portals["objects"] < frustum["objects"] < rooms["none"]["objects"]
    assert portals["cells"] >= 2 and not portals["failed"]
    fewer = frustum["objects"] - portals["objects"]
    assert 2 * fewer <= frustum["triangles"] - portals["triangles"] <= 12 * fewer


@pytest.fixture(scope="module")
def lod(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path]:
    out = tmp_path_factory.mktemp("study_lod")
    settings = LodStudySettings(distances=(3.0, 8.0, 20.0), thresholds=(1.0, 4.0), width=120,
                                height=90, subdivisions=3, dolly_frames=10)  # fmt: skip
    return run_lod(out, settings), out


def test_select_level_is_the_coarsest_within_the_threshold() -> None:
    """The chosen level's projected error ρ = ε·H / (2 d tan(fovy/2)) (d to the nearest
    point of the bounding sphere) is within τ, the next coarser level's is not; nearer or
    a smaller τ never picks a coarser level."""
    import numpy as np

    v, f = bumpy_sphere(2)
    chain = lod_chain(v, f, (0.5, 0.25, 0.125))
    assert [len(x.faces) for x in chain.levels] == [320, 160, 80, 40]
    assert chain.levels[0].error == 0 and all(x.error > 0 for x in chain.levels[1:])
    for d in (2.0, 5.0, 12.0, 40.0):
        for tau in (0.5, 2.0):
            k = select_level(chain, [0, 0, d], np.eye(4), FOVY, 240, tau)
            near = d - chain.radius
            rho = [projected_error(x.error, near, FOVY, 240) for x in chain.levels]
            assert rho[k] <= tau
            assert all(r > tau for r in rho[k + 1 :])
            assert select_level(chain, [0, 0, d / 2], np.eye(4), FOVY, 240, tau) <= k
            assert select_level(chain, [0, 0, d], np.eye(4), FOVY, 240, tau / 4) <= k
    with pytest.raises(ValueError, match="threshold_px must be finite and >= 0"):
        select_level(chain, [0, 0, 5], np.eye(4), FOVY, 240, float("nan"))


def test_lod_study_draws_fewer_triangles_far_away(lod) -> None:
    """Triangles drawn fall with distance and with a larger threshold; the silhouette moves
    by less than the threshold (no failure); the chart is written."""
    result, out = lod
    rows = result["rows"]
    for t, series in rows.items():
        tris = [r["triangles"] for r in series]
        assert tris == sorted(tris, reverse=True) and tris[-1] < tris[0], t
        assert not any(r["failed"] for r in series), t
    for a, b in zip(rows["1.0"], rows["4.0"], strict=True):
        assert b["triangles"] <= a["triangles"]
    assert (out / "lod.png").stat().st_size > 20_000


def test_transitions() -> None:
    """The fade weight is 1 nearer than the band, 0 beyond, 1/2 at the switch; a cross-fade
    of weight 1 is the fine frame; the dither shows the fine frame on k of 16 pixels of
    every 4x4 tile for w just above k/16 (the Bayer thresholds are 1/32 .. 31/32)."""
    import numpy as np

    assert fade_weight(1.0, 2.0, 1.5) == 1.0 and fade_weight(4.0, 2.0, 1.5) == 0.0
    assert fade_weight(2.0, 2.0, 1.5) == pytest.approx(0.5)
    rng = np.random.default_rng(0)
    fine, coarse = (rng.integers(0, 256, (8, 12, 4), dtype=np.uint8) for _ in range(2))
    assert np.array_equal(cross_fade(fine, coarse, 1.0), fine)
    assert np.array_equal(cross_fade(fine, coarse, 0.0), coarse)
    for k in range(17):
        mixed = dither(fine, coarse, k / 16 + 1e-9)
        shown = np.all(mixed == fine, axis=2) & np.any(fine != coarse, axis=2)
        assert shown.sum() == np.sum((k / 16 + 1e-9 > np.tile(BAYER4, (2, 3))) &
                                     np.any(fine != coarse, axis=2))  # fmt: skip
    with pytest.raises(ValueError, match="band must be > 1"):
        fade_weight(1.0, 2.0, 1.0)


def test_lod_study_pops_only_with_a_hard_switch(lod) -> None:
    """Across the switch the hard switch's frame-to-frame change of its own error peaks at
    the switch frame, above anything the cross-fade or the dither shows."""
    import numpy as np

    result, _ = lod
    pop = result["popping"]
    switch_frame = int(np.searchsorted(pop["distances"], pop["switch_distance"]))
    hard = pop["methods"]["hard switch"]["change"]
    assert int(np.argmax(hard)) == switch_frame
    for name in ("cross-fade", "dither"):
        assert max(pop["methods"][name]["change"]) < max(hard), name
