"""The built-in collision worlds: rebuilt identically, named uniquely, and each showing what
it is for (the chain's fates are pinned in test_collision_fates.py)."""

from __future__ import annotations

import json

import numpy as np
import pytest

from rtgp_lab.collision.worlds import BOUNCE_E, WORLDS, make_world, simulate


@pytest.mark.parametrize("name", list(WORLDS))
def test_worlds_rebuild_identically_with_unique_names(name):
    a, b = WORLDS[name].bodies(), WORLDS[name].bodies()
    assert json.dumps([x.describe() for x in a]) == json.dumps([x.describe() for x in b])
    names = [x.name for x in a]
    assert len(set(names)) == len(names) and all(names)
    assert make_world(name).trace.meta["name"] == name


def test_unknown_world_lists_the_worlds():
    with pytest.raises(KeyError, match="chain, pile, bounce"):
        make_world("moon")


def test_pile_starts_apart_lands_and_stays_in_its_bin():
    """No two bodies touch at step 0; by 90 steps every dynamic body has landed (touched
    something in the last ten steps: resting contacts flicker), none has left the bin or
    sunk through the ground."""
    world = make_world("pile")
    simulate(world, 90, WORLDS["pile"].dt)
    t = world.trace
    assert len(t.step_table("contacts", 0)["pair"]) == 0
    touching: set[int] = set()
    for s in range(80, 90):
        c = t.step_table("contacts", s)
        touching |= set(c["body_a"].tolist()) | set(c["body_b"].tolist())
    dynamic = [i for i, b in enumerate(world.bodies) if not b.static]
    assert set(dynamic) <= touching
    assert np.all(np.abs(world.position[dynamic][:, [0, 2]]) < 1.5)
    assert np.all(world.position[dynamic][:, 1] > 0.0)
    assert any(b.kind == "mesh" for b in world.bodies)


def test_bounce_rebounds_with_its_restitution():
    """At the first impact the ball leaves at −e times its approach speed."""
    world = make_world("bounce")
    simulate(world, 200, WORLDS["bounce"].dt)
    imp = world.trace.table("impulses")
    first = np.flatnonzero(imp["vn_before"] < -1.0)[0]
    assert imp["vn_after"][first] == pytest.approx(-BOUNCE_E * imp["vn_before"][first])
