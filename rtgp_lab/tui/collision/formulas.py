"""The collision screen's text panels: the selected pair's tests with their numbers, and the
step's counters with the notes' cost model.

    pair_text(model)    broad: the AABB intervals per axis and their gaps; mid: |c_a − c_b|
                        against r_a + r_b, the OBBs' separating axis; narrow: the contact
                        points, normals, depths (triangle pairs for meshes); response: e,
                        v_n, the impulse j (the notes' two-body formula beside the rigid-body
                        one the world uses); friction: μ, the slip v_t, j_t against the cone
                        μ j, stick or slide; the positional correction
    step_text(model)    n_u, broad tests, SAP swaps, mid and narrow counts, and
                        t = n_v c_v + n_p c_p + n_u c_u with the measured times

Each returns a rich Text; its plain string is what tests read.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from rich.text import Text

from rtgp_lab.collision.bodies import Body
from rtgp_lab.collision.fates import (
    FATE_BROAD,
    FATE_CONTACT,
    FATE_OBBS,
    FATE_SPHERES,
    FATE_STATIC,
    FATES,
    StepPairs,
    volumes_at,
)
from rtgp_lab.collision.mid import DROPPED_STATIC, KEPT
from rtgp_lab.collision.narrow import CONTACT_KINDS
from rtgp_lab.collision.reasons import AXES, OBB_AXIS_NAMES
from rtgp_lab.tui.collision.model import CollisionModel

HEAD = "bold"
EQ = "cyan"
OK = "green"
BAD = "red"
#: Contact points listed per pair (a mesh pair can have dozens).
MAX_POINTS = 8


def _n(x: float, digits: int = 4, sign: str = "") -> str:
    """``x`` to ``digits`` places, never ``-0.0000`` (rounded to zero reads as zero)."""
    return f"{round(float(x), digits) + 0.0:{sign}.{digits}f}"


def _count(n: int, noun: str) -> str:
    """``1 pair``, ``2 pairs``."""
    return f"{n} {noun}{'s' * int(n != 1)}"


def _ms(seconds: float) -> str:
    """Milliseconds to three significant digits."""
    return f"{seconds * 1e3:.3g}"


def _v(values: Sequence[float] | np.ndarray, digits: int = 3) -> str:
    return "(" + ", ".join(_n(x, digits) for x in values) + ")"


def narrow_kind(a: Body, b: Body) -> int:
    """The narrow-phase method (``narrow.CONTACT_KINDS``) for two bodies' kinds."""
    kinds = {a.kind, b.kind}
    if "mesh" in kinds:
        return 3
    return {frozenset({"sphere"}): 0, frozenset({"box"}): 2}.get(frozenset(kinds), 1)


def _add(text: Text, *parts: str | tuple[str, str]) -> None:
    """Append one line made of plain and (string, style) parts."""
    for part in parts:
        if isinstance(part, tuple):
            text.append(part[0], style=part[1])
        else:
            text.append(part)
    text.append("\n")


def body_label(body: Body) -> str:
    """``box ½ 0.30×0.30×0.30 m, 1 kg, e 0.5`` (static: ``static``)."""
    if body.kind == "sphere":
        shape = f"sphere r {body.radius:.2f} m"
    elif body.kind == "box":
        shape = "box ½ " + "×".join(f"{h:.2f}" for h in body.half_extents) + " m"
    else:
        shape = f"mesh of {len(body.faces)} triangles"
    mass = "static" if body.static else f"{body.mass:g} kg"
    return f"{shape}, {mass}, e {body.restitution:g}"


def pair_text(model: CollisionModel) -> Text:
    """The selected pair through every phase it reached (module docstring)."""
    text = Text()
    k = model.current
    if k is None:
        _add(text, (f"No pair listed ({model.filter}).", HEAD))
        _add(text, "f cycles the filter: all pairs, broad-phase pairs, narrow phase, contacts.")
        return text
    p = model.pairs
    bodies = model.trace.bodies()
    a, b = int(p.body_a[k]), int(p.body_b[k])
    fate = int(p.fate[k])
    where = f"broad pair {p.pair[k]}" if p.pair[k] >= 0 else "not a broad pair"
    _add(text, (f"{model.names[a]} · {model.names[b]}", HEAD), f"  ({where}, step {model.step})")
    _add(text, f" a {model.names[a]}: {body_label(bodies[a])}")
    _add(text, f" b {model.names[b]}: {body_label(bodies[b])}")
    _add(text, ("→ " + FATES[fate], OK if fate == FATE_CONTACT else BAD))
    _broad(text, model, p, k)
    if fate == FATE_BROAD:
        _add(text, ("(the mid and narrow phases never see this pair)", "dim"))
        return text
    _mid(text, model, p, k)
    if p.mid_outcome[k] != KEPT:
        _add(text, ("(the narrow phase never sees this pair)", "dim"))
        return text
    _narrow(text, model, p, k)
    if fate == FATE_CONTACT:
        _response(text, model, p, k)
    return text


def _broad(text: Text, model: CollisionModel, p: StepPairs, k: int) -> None:
    vol = volumes_at(model.trace, model.step)
    a, b = int(p.body_a[k]), int(p.body_b[k])
    _add(text, ("1 broad · AABBs", HEAD), " (closed intervals per axis)")
    _add(text, ("  apart iff g = max(lo_b − hi_a, lo_a − hi_b) > 0", EQ))
    for i, axis in enumerate(AXES):
        g = float(p.broad_gaps[k, i])
        lo_a, hi_a = vol["aabb_lo"][a, i], vol["aabb_hi"][a, i]
        lo_b, hi_b = vol["aabb_lo"][b, i], vol["aabb_hi"][b, i]
        verdict = (f"g {_n(g, 3)}", BAD if g > 0 else OK)
        _add(
            text,
            f"  {axis} a [{_n(lo_a, 3)}, {_n(hi_a, 3)}] b [{_n(lo_b, 3)}, {_n(hi_b, 3)}] ",
            verdict,
        )
    if p.fate[k] == FATE_BROAD:
        axis = AXES[p.broad_axis[k]]
        _add(text, ("  → dropped: ", BAD), f"{axis} intervals {p.broad_gap[k]:.3f} m apart")
    else:
        _add(text, ("  → kept: ", OK), "they overlap on x, y and z")


def _mid(text: Text, model: CollisionModel, p: StepPairs, k: int) -> None:
    if p.mid_outcome[k] == DROPPED_STATIC:
        _add(text, ("2 mid · ", HEAD), "both bodies static: they never move")
        _add(text, ("  → dropped before any test", BAD))
        return
    vol = volumes_at(model.trace, model.step)
    a, b = int(p.body_a[k]), int(p.body_b[k])
    d, r = float(p.centre_distance[k]), float(p.radius_sum[k])
    _add(text, ("2 mid · spheres ", HEAD), ("|c_a − c_b| ≤ r_a + r_b", EQ))
    _add(text, f"  c_a {_v(vol['sphere'][a])} r_a {vol['radius'][a]:.3f}")
    _add(text, f"  c_b {_v(vol['sphere'][b])} r_b {vol['radius'][b]:.3f}")
    if p.fate[k] == FATE_SPHERES:
        _add(text, f"  |c_a − c_b| = {d:.3f} > {r:.3f} ", ("→ dropped", BAD))
        return
    _add(text, f"  |c_a − c_b| = {d:.3f} ≤ {r:.3f} ", ("→ OBBs next", OK))
    _add(text, ("  OBBs ", HEAD), "15 axes: a0–a2, b0–b2, a_i × b_j")
    _add(text, ("  apart on L iff |t·L| > r_a(L) + r_b(L)", EQ))
    if p.fate[k] == FATE_OBBS:
        axis = OBB_AXIS_NAMES[p.obb_axis[k]]
        _add(text, f"  L = {axis} = {_v(p.obb_direction[k])}")
        _add(text, f"  gap (|t·L| − r_a − r_b)/|L| = {p.obb_gap[k]:.4f} m ", ("→ dropped", BAD))
    else:
        _add(text, "  no axis separates them ", ("→ kept", OK))


def _narrow(text: Text, model: CollisionModel, p: StepPairs, k: int) -> None:
    c = model.trace.step_table("contacts", model.step)
    mine = np.flatnonzero(c["pair"] == p.pair[k])
    bodies = model.trace.bodies()
    kind = narrow_kind(bodies[p.body_a[k]], bodies[p.body_b[k]])
    _add(text, ("3 narrow · ", HEAD), CONTACT_KINDS[kind])
    if p.tri_tested[k]:
        _add(text, f"  BVHs → {p.tri_tested[k]} triangle pairs, {p.tri_hit[k]} intersect")
    if not len(mine):
        _add(text, ("  → no contact: ", BAD), "the exact test found a gap")
        return
    normal = [c[f"normal_{x}"][mine[0]] for x in "xyz"]
    _add(text, f"  {len(mine)} point{'s' * (len(mine) > 1)}, normal n {_v(normal, 2)} a → b")
    for r in mine[:MAX_POINTS]:
        point = [c[f"point_{x}"][r] for x in "xyz"]
        _add(text, f"  #{c['contact'][r]} p {_v(point)} depth {c['depth'][r]:.4f}")
    if len(mine) > MAX_POINTS:
        _add(text, (f"  … {len(mine) - MAX_POINTS} more points", "dim"))


def _response(text: Text, model: CollisionModel, p: StepPairs, k: int) -> None:
    imp = model.trace.step_table("impulses", model.step)
    mine = np.flatnonzero(imp["pair"] == p.pair[k])
    bodies = model.trace.bodies()
    ba, bb = bodies[int(p.body_a[k])], bodies[int(p.body_b[k])]
    e = float(imp["restitution"][mine[0]])
    # The threshold the step used (World.step raises the settings' to 2 |g| dt).
    dt = float(model.trace.table("steps")["dt"][model.step])
    threshold = model.trace.settings().restitution_threshold(dt)
    _add(text, ("4 response · ", HEAD), f"e = min(e_a, e_b) = {e:g}")
    _add(text, ("  v_n = (v_b + ω_b×r_b − v_a − ω_a×r_a)·n", EQ))
    _add(text, ("  j = −(1 + e') v_n / (1/m_a + 1/m_b", EQ))
    _add(text, ("      + n·[(I_a⁻¹(r_a×n))×r_a + (I_b⁻¹(r_b×n))×r_b])", EQ))
    for r in mine[:MAX_POINTS]:
        _add(
            text,
            f"  #{imp['contact'][r]} v_n {_n(imp['vn_before'][r], 4, '+')} → "
            f"{_n(imp['vn_after'][r], 4, '+')}  j {imp['impulse'][r]:.4f}",
        )
    if len(mine) > MAX_POINTS:
        _add(text, (f"  … {len(mine) - MAX_POINTS} more points", "dim"))
    # e' = e for an impact, 0 below the threshold (a resting contact does not bounce).
    vn = float(p.vn_before[k])
    resting = vn >= -threshold
    e_eff = 0.0 if resting else e
    why = f"e' = 0: |v_n| < {threshold:.3g} m/s, resting" if resting else "e' = e: an impact"
    _add(text, f"  Σ j = {p.impulse[k]:.4f} N s (sequential impulses)")
    _add(text, f"  target v_n = −e' v_n = {_n(-e_eff * vn, 4, '+')} ({why})")
    # The notes' two-body formula, for point masses (no rotation, one point).
    if ba.static or bb.static:
        m = bb.mass if ba.static else ba.mass
        j0 = m * (1 + e_eff) * -vn
        formula = f"m (1 + e')(−v_n) = {m:g}·{1 + e_eff:g}·{_n(-vn)}"
    else:
        j0 = ba.mass * bb.mass * (1 + e_eff) * -vn / (ba.mass + bb.mass)
        formula = (
            f"m_a m_b (1 + e')(−v_n)/(m_a + m_b) = {ba.mass:g}·{bb.mass:g}·{1 + e_eff:g}·"
            f"{_n(-vn)}/{ba.mass + bb.mass:g}"
        )
    _add(text, ("  the notes, point masses:", "dim"))
    _add(text, f"  j = {formula} = {_n(j0)} N s")
    if len(mine) > 1 or abs(j0 - float(p.impulse[k])) > 1e-9:
        _add(
            text,
            (
                "  (the world's j differs: rotation, and all points and pairs are solved together)",
                "dim",
            ),
        )
    _friction(text, imp, mine, ba, bb)
    if p.correction[k] > 0:
        r = model.trace.settings().response
        _add(
            text,
            f"  correction {p.correction[k]:.5f} m = {r.correction:g} (depth − slop {r.slop:g})",
        )


def _friction(text: Text, imp: dict[str, np.ndarray], mine: np.ndarray, ba: Body, bb: Body) -> None:
    """The Coulomb friction lines of the response (collision.response module docstring)."""
    mu = float(imp["friction"][mine[0]])
    combined = f"μ = √(μ_a μ_b) = √({ba.friction:g}·{bb.friction:g}) = {mu:g}"
    _add(text, ("  friction ", HEAD), combined)
    if mu == 0.0:
        _add(text, ("  (μ = 0: no friction impulse, the points slide)", "dim"))
        return
    _add(text, ("  v_t = v_rel − v_n n (the slip), t = v_t/|v_t|", EQ))
    _add(text, ("  Δj_t = −v_t / k(t), k(t) = 1/m_a + 1/m_b", EQ))
    _add(text, ("      + t·[(I_a⁻¹(r_a×t))×r_a + (I_b⁻¹(r_b×t))×r_b]", EQ))
    _add(text, ("  cone |j_t| ≤ μ j · inside: stick · edge: slide", EQ))
    _add(text, ("  (on the edge but no longer slipping: held, sticks)", "dim"))
    for r in mine[:MAX_POINTS]:
        slides = bool(imp["sliding"][r])
        cone = mu * float(imp["impulse"][r])
        edge = float(imp["jt"][r]) >= cone * (1 - 1e-9)  # on the cone's edge, up to round-off
        _add(
            text,
            f"  #{imp['contact'][r]} v_t {_n(imp['vt_before'][r], 3)}→{_n(imp['vt_after'][r], 3)}"
            f" j_t {imp['jt'][r]:.4f} {'=' if edge else '<'} μj {cone:.4f} ",
            ("slide", BAD) if slides else ("stick", OK),
        )
    if len(mine) > MAX_POINTS:
        _add(text, (f"  … {len(mine) - MAX_POINTS} more points", "dim"))
    total = float(imp["jt"][mine].sum())
    net = float(np.linalg.norm([imp[f"jt_{x}"][mine].sum() for x in "xyz"]))
    _add(text, f"  Σ |j_t| {total:.4f} · net |Σ j_t| {net:.4f} N s")
    _add(text, f"  {int(imp['sliding'][mine].sum())} of {_count(len(mine), 'point')} slide")
    if len(mine) > 1 and net < 0.5 * total:
        _add(text, ("  (most j_t cancel between the points: the sweeps", "dim"))
        _add(text, ("   leave balanced friction inside a resting face)", "dim"))
    _add(text, ("  the notes' F_k = μ_k F_⊥ → sliding: |j_t| = μ j", "dim"))


def step_text(model: CollisionModel) -> Text:
    """The step's counters and the cost model (module docstring)."""
    t = model.trace
    s = model.step
    st = {name: col[s] for name, col in t.table("steps").items()}
    bodies = t.bodies()
    n = len(bodies)
    mid = t.step_table("mid_phase", s)
    counts = np.bincount(model.pairs.fate, minlength=len(FATES))
    tri = t.step_table("triangle_pairs", s)
    imp = t.step_table("impulses", s)
    spheres = int((mid["outcome"] != DROPPED_STATIC).sum())
    text = Text()
    _add(
        text,
        (f"step {s}/{model.n_steps - 1}", HEAD),
        f" · t {st['time']:.3f} s · dt {st['dt'] * 1e3:.2f} ms · {t.settings().broad_phase}",
    )
    _add(text, f"{n} bodies ({sum(b.static for b in bodies)} static) · n_u {st['n_u']} updated")
    _add(
        text,
        ("broad  ", HEAD),
        f"{st['broad_tests']} box tests · {st['swaps']} swaps · "
        f"{st['broad_pairs']} of {n * (n - 1) // 2} overlap",
    )
    _add(
        text,
        ("mid    ", HEAD),
        f"{st['mid_tests']} BV tests ({spheres} spheres, "
        f"{int(mid['obb_tested'].sum())} OBBs) · kept {st['mid_kept']}",
    )
    _add(
        text,
        "       dropped: ",
        f"{counts[FATE_SPHERES]} spheres, {counts[FATE_OBBS]} OBBs, {counts[FATE_STATIC]} static",
    )
    _add(
        text,
        ("narrow ", HEAD),
        f"{_count(counts[FATE_CONTACT], 'pair')} touching · {st['contacts']} points"
        f" · {st['bvh_tests']} BVH tests",
    )
    _add(text, f"       {len(tri['hit'])} triangle pairs, {int(tri['hit'].sum())} intersect")
    _add(
        text,
        ("resp.  ", HEAD),
        f"Σ j {imp['impulse'].sum():.3f} N s · KE "
        f"{st['kinetic_energy']:.2f} J · PE {st['potential_energy']:.2f} J",
    )
    _add(
        text,
        f"       Σ |j_t| {imp['jt'].sum():.3f} N s · "
        f"{int(imp['sliding'].sum())}/{len(imp['jt'])} points slide",
    )
    _add(text, ("events ", HEAD), model.event_text(s))
    _add(text, ("cost   ", HEAD), ("t = n_v c_v + n_p c_p + n_u c_u", EQ))
    _add(
        text,
        f"  n_v {st['broad_tests']} + {st['mid_tests']} + {st['bvh_tests']} = "
        f"{st['n_v']} · n_p {st['n_p']} · n_u {st['n_u']}",
    )
    if not t.has_timings:
        _add(
            text,
            (
                "  no wall times in this file (saved without them, its bytes depend on "
                "the world alone; rtgp collide --timings keeps them)",
                "dim",
            ),
        )
        return text
    tm = t.table("timings")
    tv, tp, tu = (float(tm[c][s]) for c in ("time_v", "time_p", "time_u"))
    # The unit costs from every step but the first (it pays numba's compile or cache load).
    skip = 1 if model.n_steps > 1 else 0
    sums = {c: float(tm[c][skip:].sum()) for c in ("time_v", "time_p", "time_u")}
    totals = {c: int(t.table("steps")[c][skip:].sum()) for c in ("n_v", "n_p", "n_u")}
    cv, cp, cu = (sums[f"time_{x}"] / max(totals[f"n_{x}"], 1) for x in "vpu")
    predicted = st["n_v"] * cv + st["n_p"] * cp + st["n_u"] * cu
    _add(text, f"  measured t_v {_ms(tv)} · t_p {_ms(tp)} · t_u {_ms(tu)} ms")
    _add(
        text,
        f"  c_v {cv * 1e6:.3g} · c_p {cp * 1e6:.3g} · c_u {cu * 1e6:.3g} µs (steps "
        f"{skip}–{model.n_steps - 1})",
    )
    _add(
        text,
        f"  model {_ms(predicted)} ms · measured {_ms(tv + tp + tu)} ms (+ response "
        f"{_ms(float(tm['time_response'][s]))})",
    )
    return text
