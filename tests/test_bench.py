"""``rtgp bench``: what it measures, how it labels it, and how it refuses bad input.

The structure and the labels are asserted, and the arithmetic that ties the figures
together (rates and ratios from the medians, the same counts for ours and llvmpipe), never
a time: timing goes in no assertion. Like the other OpenGL tests these never skip.
"""

from __future__ import annotations

import json
from typing import Any

import pytest

from rtgp_lab.cli import main
from rtgp_lab.study import bench
from rtgp_lab.study.bench import (
    LLVMPIPE_END_TO_END_INCLUDES,
    LLVMPIPE_FAIR_INCLUDES,
    OURS_INCLUDES,
    STANDARD_SCENES,
    WARMUPS,
    BenchSettings,
    _interleaved,
    run_bench,
    scene_names,
)
from rtgp_lab.trace.schema import LEVELS


def bench_json(capsys: pytest.CaptureFixture[str], *args: str) -> dict[str, Any]:
    assert main(["bench", "--size", "64x48", "--repeats", "1", "--json", *args]) == 0
    result: dict[str, Any] = json.loads(capsys.readouterr().out)
    return result


@pytest.fixture(scope="module")
def triangles_json() -> dict[str, Any]:
    """One run of ``rtgp bench triangles --size 64x48 --repeats 2 --json``, every level."""
    return run_bench(BenchSettings(("triangles",), 64, 48, 2))


def test_json_top_level(triangles_json: dict[str, Any]) -> None:
    result = triangles_json
    assert result["size"] == [64, 48] and result["repeats"] == 2
    assert result["levels"] == list(LEVELS) and result["warmups"] == WARMUPS
    env = result["environment"]
    assert env["cpus"] >= 1 and "llvmpipe" in env["gl_renderer"]
    assert "lp_num_threads" in env and env["gl_version"]
    assert result["first_call"]["seconds"] > 0 and "JIT" in result["first_call"]["what"]
    assert result["first_call_gl"]["seconds"] > 0


def test_json_labels_say_what_each_figure_contains(triangles_json: dict[str, Any]) -> None:
    inc = triangles_json["includes"]
    assert inc == {
        "ours": OURS_INCLUDES,
        "llvmpipe_fair": LLVMPIPE_FAIR_INCLUDES,
        "llvmpipe_end_to_end": LLVMPIPE_END_TO_END_INCLUDES,
    }
    assert "render(" in inc["ours"] and "trace" in inc["ours"]
    fair, e2e = inc["llvmpipe_fair"], inc["llvmpipe_end_to_end"]
    assert "TimedFrame" in fair and "not included" in fair and "glDrawElements" in fair
    assert "render_gl" in e2e and "über-shader" in e2e and "upload per draw" in e2e
    for text in (fair, e2e):
        assert "glFinish" in text and "depth (float)" in text


def test_json_scene_has_both_llvmpipe_figures(triangles_json: dict[str, Any]) -> None:
    (s,) = triangles_json["scenes"]
    assert s["scene"] == "triangles" and s["triangles"] == 2 and s["fragments"] > 0
    assert set(s["llvmpipe"]) == {"fair", "end_to_end"}
    fair, e2e = s["llvmpipe"]["fair"], s["llvmpipe"]["end_to_end"]
    assert fair["programs"] == [["unlit", False]] and fair["setup_s"] > 0
    assert len(fair["warmup_s"]) == WARMUPS["llvmpipe_fair"] == 2
    assert len(e2e["warmup_s"]) == WARMUPS["llvmpipe_end_to_end"]
    for t in (fair, e2e):
        assert len(t["samples_s"]) == 2 and 0 < t["min_s"] <= t["median_s"]
    replay = s["replay_pixel_history"]
    assert replay["median_s"] > 0 and replay["pixel"] == [32, 24] and replay["events"] >= 1


def test_json_rates_and_ratios_follow_from_the_medians(triangles_json: dict[str, Any]) -> None:
    """Mfragments/s and Mtriangles/s from the same counts for ours and llvmpipe; every
    ratio_to_llvmpipe is over the fair figure, the end-to-end one under its own key."""
    (s,) = triangles_json["scenes"]
    fair, e2e = s["llvmpipe"]["fair"], s["llvmpipe"]["end_to_end"]
    assert set(s["ours"]) == set(LEVELS)
    for t in [*s["ours"].values(), fair, e2e]:
        assert t["mfragments_per_s"] == pytest.approx(s["fragments"] / t["median_s"] / 1e6)
        assert t["mtriangles_per_s"] == pytest.approx(s["triangles"] / t["median_s"] / 1e6)
    for level in LEVELS:
        t = s["ours"][level]
        assert len(t["warmup_s"]) == WARMUPS["ours"] and len(t["samples_s"]) == 2
        assert t["ratio_to_llvmpipe"] == pytest.approx(t["median_s"] / fair["median_s"])
        assert t["ratio_to_llvmpipe_end_to_end"] == pytest.approx(t["median_s"] / e2e["median_s"])


def test_cli_positional_and_flag_scenes_and_levels(capsys: pytest.CaptureFixture[str]) -> None:
    result = bench_json(capsys, "triangles", "--scene", "lattice", "--levels", "off,counters")
    assert [s["scene"] for s in result["scenes"]] == ["triangles", "lattice"]
    assert result["levels"] == ["off", "counters"]
    for s in result["scenes"]:
        assert set(s["ours"]) == {"off", "counters"}
        assert set(s["llvmpipe"]) == {"fair", "end_to_end"}


def test_cli_table(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["bench", "triangles", "--size", "32x24", "--repeats", "1"]) == 0
    text = capsys.readouterr().out
    assert "first call incl. JIT/cache load" in text and "LP_NUM_THREADS" in text
    assert "llvmpipe ms" in text and "ours off / llvmpipe" in text
    header = next(line for line in text.splitlines() if line.startswith("scene"))
    for column in ("triangles", "fragments", *LEVELS, "fair", "end-to-end"):
        assert column in header
    assert any(line.startswith("triangles ") for line in text.splitlines())
    assert "Mfrag/s" in text and "Mtri/s" in text and "pixel_history" in text
    for label in ("ours: render(", "llvmpipe fair: TimedFrame", "llvmpipe end-to-end: render_gl"):
        assert label in text


def test_default_scenes() -> None:
    assert STANDARD_SCENES == (
        "icosphere",
        "layers",
        "near_plane",
        "default",
        "textured",
        "small_triangles",
    )
    assert scene_names(None) == scene_names([]) == STANDARD_SCENES
    assert BenchSettings().scenes == STANDARD_SCENES and BenchSettings().levels == LEVELS


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["--repeats", "0"], "at least 1"),
        (["--repeats", "x"], "whole number"),
        (["nosuchscene"], "nosuchscene"),
        (["--scene", "nosuchscene"], "nosuchscene"),
        (["--levels", "off,bogus"], "expected comma-separated trace levels"),
        (["--levels", ""], "expected comma-separated trace levels"),
        (["--size", "64by48"], "expected WIDTHxHEIGHT"),
    ],
)
def test_cli_bad_arguments_exit_2(capsys: pytest.CaptureFixture[str], args, message) -> None:
    assert main(["bench", "--size", "64x48", *args]) == 2
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err
    assert captured.out == ""


@pytest.mark.parametrize(
    ("settings", "message"),
    [
        (BenchSettings(("triangles",), 8, 8, 0), "repeats must be at least 1"),
        (BenchSettings((), 8, 8, 1), "no scenes"),
        (BenchSettings(("triangles",), 8, 8, 1, ()), "no trace levels"),
        (BenchSettings(("triangles",), 8, 8, 1, ("off", "all")), "unknown trace level 'all'"),
    ],
)
def test_run_bench_refuses_bad_settings(settings: BenchSettings, message: str) -> None:
    with pytest.raises(ValueError, match=message):
        run_bench(settings)


def test_measurements_are_timed_in_rounds(monkeypatch: pytest.MonkeyPatch) -> None:
    """Every function's warm-ups come first, then each round times every function once in
    turn, so a slow spell of the machine falls on all of them alike; each timed run (*)
    right after an untimed run of its own."""
    calls: list[str] = []

    def timed(fn: Any) -> float:
        calls.append("*")
        fn()
        return float(len(calls))

    monkeypatch.setattr(bench, "_time", timed)
    fns = {name: (lambda name=name: calls.append(name), warm)
           for name, warm in (("a", 1), ("b", 2), ("c", 0))}  # fmt: skip
    times = _interleaved(fns, 3)
    warm = ["*", "a", "*", "b", "*", "b"]
    assert calls == warm + ["a", "*", "a", "b", "*", "b", "c", "*", "c"] * 3
    for name, warm in (("a", 1), ("b", 2), ("c", 0)):
        t = times[name]
        assert len(t["warmup_s"]) == warm and len(t["samples_s"]) == 3
        assert t["min_s"] == min(t["samples_s"]) <= t["median_s"] == sorted(t["samples_s"])[1]
