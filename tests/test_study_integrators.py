"""``rtgp study integrators`` run small: its figures are the theory's.

Only counts and errors are asserted (the time per step is printed, never asserted).
"""

from __future__ import annotations

import contextlib
import io
import math
import pathlib
from typing import Any

import pytest

from rtgp_lab.cli import main as rtgp
from rtgp_lab.study.integrators import IntegratorStudySettings, run
from rtgp_lab.study.registry import STUDIES

SMALL = IntegratorStudySettings(
    steps=tuple(2**k for k in range(2, 12)), periods=20, reversal_steps=200, repeats=1
)
ORDERS = {"euler": 1, "euler_cromer": 1, "euler_richardson": 2, "rk4": 4, "verlet": 2,
          "stormer": 2}  # fmt: skip


@pytest.fixture(scope="module")
def study(tmp_path_factory: pytest.TempPathFactory) -> tuple[dict[str, Any], pathlib.Path, str]:
    out = tmp_path_factory.mktemp("study_integrators")
    buffer = io.StringIO()
    with contextlib.redirect_stdout(buffer):
        result = run(out, SMALL)
    return result, out, buffer.getvalue()


@pytest.mark.parametrize("method", list(ORDERS))
def test_slopes_are_minus_the_order(study: tuple[dict[str, Any], pathlib.Path, str],
                                    method: str) -> None:  # fmt: skip
    """log-log slope of error against evaluations = −p on the oscillator and the pendulum;
    on the closed Kepler orbit too, except Euler-Cromer (2: Verlet between two half kicks
    that cancel) and explicit Euler (no run in its asymptotic range)."""
    problems = study[0]["problems"]
    assert problems["oscillator"][method]["slope"] == pytest.approx(-ORDERS[method], abs=0.1)
    assert problems["pendulum"][method]["slope"] == pytest.approx(-ORDERS[method], abs=0.15)
    kepler = problems["kepler"][method]["slope"]
    if method == "euler":
        assert math.isnan(kepler)
    else:
        expected = 2 if method == "euler_cromer" else ORDERS[method]
        assert kepler == pytest.approx(-expected, abs=0.15)


def test_failures_are_marked_where_the_theory_puts_them(
    study: tuple[dict[str, Any], pathlib.Path, str],
) -> None:
    """Oscillator, T = 10, N = 4: h = 2.5 is beyond Euler-Cromer's and Verlet's limit 2 (the
    run blows up, marked failed) and within RK4's 2√2 (not failed)."""
    osc = study[0]["problems"]["oscillator"]
    for method in ("euler", "euler_cromer", "verlet", "stormer"):
        assert osc[method]["failed"][0] and osc[method]["first_failure_h"] == 2.5
    assert not any(osc["rk4"]["failed"])
    for data in study[0]["problems"].values():
        for d in data.values():
            # A failed run is never part of the fit.
            assert d["fitted_points"] <= len(d["failed"]) - sum(d["failed"])


def test_energy_and_stability_figures(study: tuple[dict[str, Any], pathlib.Path, str]) -> None:
    """After 20 periods at y = 0.1 (1256 steps): RK4 |R(iy)|^{2n}, Verlet
    1 − (y²/4) sin² nθ, Euler (1 + y²)^n; bisection limits 0, 2, 0, 2√2, 2, 2."""
    result = study[0]
    e = result["energy"]
    n, y = e["steps"], 0.1
    assert n == int(20 * 2 * math.pi / y) == 1256
    m = e["methods"]
    assert m["rk4"]["final"] == pytest.approx((1 - y**6 / 72 + y**8 / 576) ** n, rel=1e-9)
    theta = math.acos(1 - y * y / 2)
    assert m["verlet"]["final"] == pytest.approx(1 - y * y / 4 * math.sin(n * theta) ** 2, 1e-9)
    assert m["euler"]["final"] == pytest.approx((1 + y * y) ** n, rel=1e-9)
    assert m["euler_cromer"]["max"] <= 1 / (1 - y / 2) + 1e-9
    limits = {k: round(v["bisection"], 3) for k, v in result["stability"].items()}
    assert limits == {"euler": 0.0, "euler_cromer": 2.0, "euler_richardson": 0.0,
                      "rk4": 2.828, "verlet": 2.0, "stormer": 2.0}  # fmt: skip


def test_time_reversal(study: tuple[dict[str, Any], pathlib.Path, str]) -> None:
    """Verlet and Störmer are time-symmetric: back to the start to round-off; the others
    are not (their error is their truncation error)."""
    rev = study[0]["reversal"]
    assert rev["verlet"] < 1e-12 and rev["stormer"] < 1e-12
    for method in ("euler", "euler_cromer", "euler_richardson", "rk4"):
        assert rev[method] > 1e-8


def test_outputs(study: tuple[dict[str, Any], pathlib.Path, str], capsys) -> None:
    result, out, printed = study
    assert (out / "integrators.png").stat().st_size > 1000
    assert "×" in printed and "4 rk4" in printed  # the terminal chart, failures marked
    assert all(t > 0 for t in result["step_us"].values())  # measured, never bounded
    assert "integrators" in STUDIES
    assert rtgp(["study", "--list"]) == 0
    assert "integrators" in capsys.readouterr().out


def test_text_chart_places_points_and_failures() -> None:
    """The terminal chart: a point per (x, y) at its log position, failures on the top row."""
    from rtgp_lab.study.textplot import FAILED, loglog

    text = loglog({"a": ([1, 10, 100], [1.0, 0.1, 0.01]), "b": ([1, 100], [5.0, 1.0])},
                  {"a": "a", "b": "b"}, {"b": [True, False]}, width=21, height=5)  # fmt: skip
    rows = text.splitlines()[1:6]
    grid = [r.split("|", 1)[1] for r in rows]
    assert grid[0][0] == FAILED  # b failed at x = 1
    assert grid[0][20] == "b" and grid[4][20] == "a"  # y = 1 at the top, 0.01 at the bottom
    assert grid[2][10] == "a"  # x = 10, y = 0.1: the middle of both log axes
    # Every point failed (a configuration that never holds): the failures still show.
    text = loglog({"c": ([1, 10], [math.inf, 2.0])}, {"c": "c"}, {"c": [True, True]},
                  width=21, height=5)  # fmt: skip
    top = text.splitlines()[1].split("|", 1)[1]
    assert top[0] == FAILED and top[20] == FAILED
