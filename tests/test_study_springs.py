"""``rtgp study springs`` run small: the stability boundaries are the closed forms, the map
agrees with them, and a spring chain's largest stable step is 2/ω_max."""

from __future__ import annotations

import contextlib
import io
import math
from typing import Any

import pytest

from rtgp_lab.study.registry import STUDIES
from rtgp_lab.study.springs import SpringStudySettings, run

SMALL = SpringStudySettings(zetas=(0.0, 0.1, 0.5, 1.0), steps=(0.5, 1.0, 1.9, 2.1, 3.0),
                            stiffness=(10.0, 1e3), lengths=(1, 4), bisections=40)  # fmt: skip


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], Any, str]:
    out = tmp_path_factory.mktemp("study_springs") / "not" / "yet"  # made by the study
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        result = run(out, SMALL)
    return result, out, buffer.getvalue()


def test_boundaries_are_the_closed_forms(study):
    result, out, text = study
    m = result["map"]
    for i, z in enumerate(SMALL.zetas):
        assert m["euler"]["boundary"][i] == pytest.approx(2 * z, abs=1e-6)
        ec = 2 * (math.sqrt(z * z + 1) - z)
        assert m["euler_cromer"]["boundary"][i] == pytest.approx(ec, rel=1e-6)
    assert m["rk4"]["boundary"][0] == pytest.approx(2 * math.sqrt(2), rel=1e-6)
    assert "springs" in STUDIES and (out / "springs.png").stat().st_size > 0
    assert "h* = 0.2000" in text  # explicit Euler at ζ = 0.1: 2ζ


def test_the_map_agrees_with_the_boundary(study):
    result, _, _ = study
    for method, data in result["map"].items():
        if method == "theory":
            continue
        for i, row in enumerate(data["stable"]):
            for y, stable in zip(SMALL.steps, row, strict=True):
                if abs(y - data["boundary"][i]) > 1e-3:
                    assert stable == (y < data["boundary"][i]), (method, SMALL.zetas[i], y)


def test_chain_steps_are_two_over_omega_max(study):
    result, _, _ = study
    chain = result["chain"]
    for method, rows in chain["methods"].items():
        for n, found in rows.items():
            for h, theory in zip(found, chain["theory"][method][n], strict=True):
                assert h == pytest.approx(theory, rel=1e-6), (method, n)
    # Stiffer by 100: a step 10 times smaller.
    ec = chain["methods"]["euler_cromer"]["4"]
    assert ec[0] / ec[1] == pytest.approx(10.0, rel=1e-6)
