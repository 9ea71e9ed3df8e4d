"""The physics screen: its model's texts carry the trace's numbers (the update formula
evaluated from the recorded stages gives the recorded velocity), and the keys drive it
(Textual's pilot)."""

from __future__ import annotations

import re

import numpy as np
import pytest
from test_tui import drive
from textual.pilot import Pilot

from rtgp_lab.physics import METHODS
from rtgp_lab.physics.world import PhysicsSettings
from rtgp_lab.physics.worlds import WORLDS, make_world, simulate
from rtgp_lab.tui.physics.app import PhysicsApp
from rtgp_lab.tui.physics.model import PhysicsModel
from rtgp_lab.tui.widgets.text_view import TextView


@pytest.fixture(scope="module", params=["ragdoll", "chain", "pyramid"])
def trace(request):
    world = make_world(request.param)
    simulate(world, 12, WORLDS[request.param].dt)
    return world.trace


def numbers(line: str) -> list[float]:
    return [float(v) for v in re.findall(r"[-+]?\d+\.?\d*(?:e[-+]?\d+)?", line)]


@pytest.mark.parametrize("method", METHODS)
def test_the_update_formula_gives_the_recorded_velocity(method):
    """v₁ (free) from the printed stages, plus the joints' Δv, is the recorded v₁."""
    world = make_world("pendulum", PhysicsSettings(method=method))
    simulate(world, 3, 1 / 120)
    m = PhysicsModel(world.trace)
    m.step_to(2)
    m.body_by(1)
    text = m.body_text().plain
    line = next(x for x in text.splitlines() if x.strip().startswith("v₁ = v₀ + h"))
    free = np.array(numbers(line.split("=")[-1])[:3])
    b = world.trace.step_table("bodies", 2)
    dv = np.array([b[f"dv_{c}"][1] for c in "xyz"])
    v1 = np.array([b[f"v1_{c}"][1] for c in "xyz"])
    np.testing.assert_allclose(free + dv, v1, rtol=1e-3, atol=1e-3)  # printed to 4 digits


def test_tables_and_iterations(trace):
    m = PhysicsModel(trace)
    rows = m.body_table().plain.splitlines()
    assert len(rows) == 1 + len(m.names) and rows[1].startswith("▶")
    m.joint_by(1)
    lines = m.joint_text().plain.splitlines()
    iters = trace.meta["settings"]["iterations"]
    if m.joint_names:
        assert len(lines) == 2 + iters + 1
    else:
        c = trace.step_table("contacts", 0)
        assert f"{len(c['depth'])} contacts this frame" in lines[0]
    e = trace.table("steps")["energy"]
    assert all(e[s] > e[s - 1] for s in m.events)


def test_keys_drive_the_screen(trace):
    app = PhysicsApp(PhysicsModel(trace))

    async def body(pilot: Pilot, app: PhysicsApp) -> None:
        m = app.model
        assert m is not None and m.step == 0
        await pilot.press("n", "n", "n")
        assert m.step == 3 and "frame 3/11" in app.status_line
        await pilot.press("G", "n")
        assert m.step == 11 and "at the last frame" in app.status_line
        await pilot.press("b")
        assert m.body == 1 and m.names[1] in app.query_one("#detail", TextView).plain
        await pilot.press("j")
        panel = app.query_one("#joint", TextView).plain
        assert ("iter" in panel) if m.joint_names else ("contacts this frame" in panel)
        await pilot.press("o")
        assert m.metric == "momentum"

    drive(app, body, size=(140, 40))


def test_loading_in_a_worker(trace):
    app = PhysicsApp(loader=lambda progress: trace, name="w")

    async def body(pilot: Pilot, app: PhysicsApp) -> None:
        assert app.model is not None and app.model.step == 0

    drive(app, body)
