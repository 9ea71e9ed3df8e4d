"""The collision screen's model without a screen: stepping, following a pair, filters,
events, the pair table's cells and the text panels.

Oracles: the rows and counts are recomputed here from the trace's own tables (broad_pairs,
mid_phase, contacts), not from collision.fates; events are recounted pair by pair.
"""

from __future__ import annotations

import numpy as np
import pytest

from rtgp_lab.collision import World, WorldTrace, sphere_body
from rtgp_lab.collision.fates import FATE_BROAD, FATE_CONTACT, FATE_OBBS, FATE_SPHERES
from rtgp_lab.collision.worlds import WORLDS, ground, make_world, simulate
from rtgp_lab.tui.collision.formulas import pair_text, step_text
from rtgp_lab.tui.collision.model import EVENT_WINDOW, FILTERS, STRIP_METRICS, CollisionModel
from rtgp_lab.tui.collision.pair_table import (
    COLUMNS,
    FIXED,
    PairSource,
    broad_cell,
    friction_cell,
)
from rtgp_lab.tui.widgets.step_strip import bar_levels, cell_steps

STEPS = 60


@pytest.fixture(scope="module")
def trace() -> WorldTrace:
    world = make_world("chain")
    simulate(world, STEPS, WORLDS["chain"].dt)
    return world.trace


@pytest.fixture
def model(trace) -> CollisionModel:
    return CollisionModel(trace)


def _pair(model: CollisionModel) -> tuple[int, int]:
    k = model.current
    assert k is not None
    return int(model.pairs.body_a[k]), int(model.pairs.body_b[k])


def _names(model: CollisionModel, *names: str) -> tuple[int, int]:
    return model.names.index(names[0]), model.names.index(names[1])


def test_stepping_keeps_the_cursor_on_the_followed_pair(model, trace):
    """Put the cursor on crate · ball, step forward and back: the cursor row holds that pair
    at every step, and step i shows the rows of step i (its own broad-phase pair ids)."""
    target = _names(model, "crate", "ball")
    model.move_row(
        to=int(
            np.flatnonzero((model.pairs.body_a == target[0]) & (model.pairs.body_b == target[1]))[0]
        )
    )
    assert model.followed == target
    path = [1, 1, 1, -1, 5, -2, 10, -7]
    for delta in path:
        model.step_by(delta)
        assert _pair(model) == target
        broad = trace.step_table("broad_pairs", model.step)
        k = model.current
        assert k is not None
        pid = model.pairs.pair[k]
        if pid >= 0:
            assert (broad["body_a"][pid], broad["body_b"][pid]) == target
    assert model.step == sum(path)


def test_a_filter_that_hides_the_followed_pair_keeps_it(model):
    """Following ball-a · ball-b (dropped by the spheres at step 0) with the contact filter:
    the cursor rests elsewhere and says so; back on all pairs it returns to the pair."""
    target = _names(model, "ball-a", "ball-b")
    model.move_row(to=model.pairs.find(*target))
    model.set_filter("contact")
    assert "not among the pairs in contact" in model.message
    assert model.followed == target and _pair(model) != target
    model.set_filter("all")
    assert _pair(model) == target


@pytest.mark.parametrize("step", [0, 7, STEPS - 1])
def test_filter_counts_equal_the_tables(model, trace, step):
    """all = n(n − 1)/2; broad = the broad_pairs rows of the step; narrow = mid_phase rows
    with outcome 0; contact = the distinct pairs of the contacts rows."""
    model.step_to(step)
    n = len(trace.bodies())
    counts = model.filter_counts()
    mid = trace.step_table("mid_phase", step)
    contacts = trace.step_table("contacts", step)
    assert counts == {
        "all": n * (n - 1) // 2,
        "broad": len(trace.step_table("broad_pairs", step)["pair"]),
        "narrow": int((mid["outcome"] == 0).sum()),
        "contact": len(np.unique(contacts["pair"])),
    }
    for name in FILTERS:
        model.set_filter(name)
        assert len(model.rows) == counts[name]
    # The contact filter lists exactly the contacts' (body_a, body_b).
    listed = {(int(model.pairs.body_a[k]), int(model.pairs.body_b[k])) for k in model.rows}
    assert listed == set(zip(contacts["body_a"].tolist(), contacts["body_b"].tolist(), strict=True))


def test_events_are_pairs_touching_after_a_gap(model, trace):
    """An event step has a pair in contact that touched in none of the EVENT_WINDOW steps
    before; ] and [ visit exactly those steps in order."""
    c = trace.table("contacts")
    touching = [set() for _ in range(trace.n_steps)]
    for s, a, b in zip(c["step"].tolist(), c["body_a"].tolist(), c["body_b"].tolist(), strict=True):
        touching[s].add((a, b))
    expected = [
        s
        for s in range(trace.n_steps)
        if any(
            all(p not in touching[t] for t in range(max(s - EVENT_WINDOW, 0), s))
            for p in touching[s]
        )
    ]
    assert model.events.tolist() == expected and len(expected) >= 3
    visited = []
    model.step_to(0)
    while True:
        before = model.step
        model.next_event(1)
        if model.step == before:
            break
        visited.append(model.step)
    assert visited == [s for s in expected if s > 0]
    assert model.message == "no later contact event"
    model.next_event(-1)
    assert model.step == expected[-2]


def test_ends_and_jumps(model):
    model.step_by(-1)
    assert model.step == 0 and model.message == "at the first step"
    model.goto(True)
    assert model.step == STEPS - 1
    model.step_by(1)
    assert model.step == STEPS - 1 and model.message == "at the last step"
    model.step_to(10_000)
    assert model.step == STEPS - 1
    for _ in STRIP_METRICS:
        model.cycle_metric()
        assert len(model.series()) == STEPS
    assert model.metric == "contacts"


def test_pair_cells_say_why(model, trace):
    """Every cell fits its column; a broad-dropped pair's cell names the axis and the gap
    of the recorded AABBs; kept pairs read 'kept'."""
    src = PairSource(model)
    p = model.pairs
    rows = np.arange(len(model.rows))
    for column in (*FIXED, *COLUMNS):
        cells = src.cells(column, rows)
        assert len(cells) == len(rows) and all(len(c) <= column.width for c in cells)
    v = trace.step_table("volumes", 0)
    for k in np.flatnonzero(p.fate == FATE_BROAD)[:10]:
        axis = "xyz"[p.broad_axis[k]]
        a, b = p.body_a[k], p.body_b[k]
        gap = max(
            v[f"aabb_lo_{axis}"][b] - v[f"aabb_hi_{axis}"][a],
            v[f"aabb_lo_{axis}"][a] - v[f"aabb_hi_{axis}"][b],
        )
        assert broad_cell(p, int(k)) == f"{axis} gap {gap:.3f} m"
    assert {broad_cell(p, int(k)) for k in np.flatnonzero(p.fate != FATE_BROAD)} == {"kept"}
    in_contact, followed, dimmed = src.marks(rows)
    assert in_contact.sum() == (p.fate == FATE_CONTACT).sum() and dimmed is None
    assert followed is None  # nothing chosen yet: no ▶


def _text_of(model: CollisionModel, *names: str) -> str:
    model.move_row(to=model.pairs.find(*_names(model, *names)))
    return pair_text(model).plain


def test_pair_text_shows_the_numbers_of_each_test(model):
    """The formulas panel carries the numbers of the test that decided: the sphere distance
    against the radius sum, the OBB axis and gap, the contact's depth and impulse."""
    p = model.pairs
    text = _text_of(model, "ball-a", "ball-b")
    k = model.current
    assert p.fate[k] == FATE_SPHERES
    assert f"|c_a − c_b| = {p.centre_distance[k]:.3f} > {p.radius_sum[k]:.3f}" in text
    assert "never sees this pair" in text
    text = _text_of(model, "plank-a", "plank-b")
    assert p.fate[model.current] == FATE_OBBS
    assert "L = a2" in text and f"{p.obb_gap[model.current]:.4f} m" in text
    text = _text_of(model, "crate", "ball")
    assert "sphere–box (exact)" in text and "depth 0.0100" in text
    assert "4 response" in text and "m_a m_b (1 + e')(−v_n)/(m_a + m_b)" in text
    text = _text_of(model, "ground", "post")
    assert "both bodies static" in text
    text = _text_of(model, "ground", "rock")
    assert "triangle pairs" in text and "mesh (BVH + tri_tri)" in text
    text = _text_of(model, "beam", "ball-c")
    assert "no contact: the exact test found a gap" in text


def test_step_text_counts_and_the_cost_model(trace, tmp_path):
    """The counters are the steps table's; with timings the cost model's terms appear,
    from a file saved without them the panel says they are not there."""
    live = CollisionModel(trace)
    live.step_to(3)
    st = {k: v[3] for k, v in trace.table("steps").items()}
    text = step_text(live).plain
    assert f"{st['broad_tests']} box tests" in text
    assert f"n_v {st['broad_tests']} + {st['mid_tests']} + {st['bvh_tests']} = {st['n_v']}" in text
    assert "measured t_v" in text and "model" in text
    path = tmp_path / "w.npz"
    trace.save(path)
    saved = CollisionModel(WorldTrace.load(path))
    assert "no wall times in this file" in step_text(saved).plain


def test_strip_cells_cover_every_step():
    """More steps than cells: the cells' ranges tile 0..S−1; fewer: each step has a cell.
    The largest value gets the full bar, zero none."""
    for steps, width in ((150, 80), (120, 160), (7, 7), (1000, 33)):
        first, stop = cell_steps(steps, width)
        if steps >= width:
            assert first[0] == 0 and stop[-1] == steps and np.all(first[1:] == stop[:-1])
        else:
            assert set(first.tolist()) == set(range(steps))
    values = np.array([0, 0, 3, 9, 1, 0], dtype=float)
    first, stop = cell_steps(6, 6)
    assert bar_levels(values, first, stop).tolist() == [0, 0, 3, 8, 1, 0]


def test_friction_cells_and_panels_show_the_impulses_table(model, trace):
    """The friction cell is Σ |j_t| and how many points slide, recounted from the impulses
    table; the pair's panel gives μ = √(μ_a μ_b), each point's v_t, |j_t| against μ j and
    stick / slide; the counters give the step's Σ |j_t| and sliding points."""
    seen = set()
    for step in (0, 5, 15, 17, 20, 40):
        model.step_to(step)
        p = model.pairs
        imp = trace.step_table("impulses", step)
        for k in np.flatnonzero(p.fate == FATE_CONTACT):
            mine = imp["pair"] == p.pair[k]
            n, sliding = int(mine.sum()), int(imp["sliding"][mine].sum())
            state = "slide" if sliding == n else "stick" if sliding == 0 else f"{sliding}/{n} slide"
            assert friction_cell(p, int(k)) == f"jt {imp['jt'][mine].sum():.3f} {state}"
            seen.add(state.split()[-1])
        assert (
            f"Σ |j_t| {imp['jt'].sum():.3f} N s · {int(imp['sliding'].sum())}/{len(imp['jt'])}"
            " points slide"
        ) in step_text(model).plain
    assert seen == {"stick", "slide"}  # ball-c knocks the beam: it slides on steps 15–18
    model.step_to(16)
    text = _text_of(model, "ground", "beam")
    imp = trace.step_table("impulses", 16)
    mine = np.flatnonzero(imp["pair"] == model.pairs.pair[model.current])
    assert imp["sliding"][mine].all()
    assert "friction μ = √(μ_a μ_b) = √(0.5·0.5) = 0.5" in text
    assert "cone |j_t| ≤ μ j" in text
    for r in mine:
        state = "slide" if imp["sliding"][r] else "stick"
        assert f"#{imp['contact'][r]} v_t {imp['vt_before'][r]:.3f}" in text
        assert f"j_t {imp['jt'][r]:.4f}" in text
        assert f"μj {0.5 * imp['impulse'][r]:.4f} {state}" in text
    assert f"Σ |j_t| {imp['jt'][mine].sum():.4f}" in text


def test_the_response_panel_names_the_threshold_the_step_used():
    """At dt = 1/60 World.step raises the restitution threshold from 0.1 m/s to 2 |g| dt =
    0.327 m/s: a ball resting on the ground approaches at |g| dt = 0.164 m/s, gets e' = 0,
    and the panel says so with that threshold."""
    world = World([ground(1.0), sphere_body(0.2, 1.0, [0, 0.2 - 1e-6, 0], restitution=0.8)])
    for _ in range(3):
        world.step(1 / 60)
    model = CollisionModel(world.trace)
    model.step_to(2)
    text = _text_of(model, "ground", "body 1")
    assert world.trace.settings().restitution_threshold(1 / 60) == pytest.approx(2 * 9.81 / 60)
    assert "target v_n = −e' v_n = +0.0000 (e' = 0: |v_n| < 0.327 m/s, resting)" in text
