"""Lesson 09: collision detection and response (notes: "Collision Detection", "Collision
Response").

1. The broad → mid → narrow chain on a small scene: the pairs each phase passes on, and for
   every pair the test that dropped it (bounding spheres, OBBs) or the contact it made.
2. Sweep-and-prune's temporal coherence: insertion-sort swaps per frame when 1000 boxes move
   a little, against a frame in which they all teleport.
3. The cost model t = n_v c_v + n_p c_p + n_u c_u measured on a falling pile.
4. A bouncing ball: the coefficient of restitution measured back as C_r = √(h/H) and as
   −v_after/v_before.

Run: ``python lessons/09_collision.py [--out DIR | --no-figures]``; the charts go to
``DIR/sap_coherence.png`` and ``DIR/bounce.png`` (default folder ``./out/lesson_09``).
``rtgp collide chain`` steps through part 1's world on screen, pair by pair and phase by
phase; ``rtgp collide pile`` and ``rtgp collide bounce`` show worlds like those of parts 3
and 4.
"""

from __future__ import annotations

import math
import pathlib

import numpy as np
import trimesh

from rtgp_lab.collision import (
    CONTACT_KINDS,
    MID_OUTCOMES,
    Body,
    SweepAndPrune,
    World,
    WorldSettings,
    box_body,
    broad_phase,
    mesh_body,
    sphere_body,
)
from rtgp_lab.collision.mid import world_volumes
from rtgp_lab.collision.response import ResponseSettings
from rtgp_lab.collision.worlds import chain_bodies, ground
from rtgp_lab.geometry import quat_from_axis_angle
from rtgp_lab.lesson import lesson_main

SAP_BOXES = 1000  # part 2
SAP_FRAMES = 20
BALL_E = 0.8  # part 4
BALL_DROP = 1.0  # metres from the ball's bottom to the ground
BALL_DT = 1.0 / 1000.0
BALL_TIME = 2.4  # seconds: three full bounces (impacts near 0.45, 1.17, 1.75, 2.21 s)


def chain_scene() -> list[Body]:
    """Part 1's bodies, each placed to show one outcome of the chain (the built-in world
    ``chain``: ``rtgp collide chain`` steps through it on screen)."""
    return chain_bodies()


def broad_mid_narrow() -> dict[str, float]:
    """Part 1: one step of the chain on ``chain_scene``; the fate of every pair."""
    bodies = chain_scene()
    world = World(bodies, WorldSettings(broad_phase="sap"))
    tables = world.step(1e-6)  # detection happens at the initial poses
    names = [b.name for b in bodies]
    n = len(bodies)
    vol = world_volumes(bodies, np.array([b.position for b in bodies]), world.rotations())
    tests = {m: broad_phase(vol.aabb_lo, vol.aabb_hi, m).tests for m in ("brute", "sap", "grid")}
    broad, mid = tables["broad_pairs"], tables["mid_phase"]
    contacts, tri = tables["contacts"], tables["triangle_pairs"]
    print("1. Broad → mid → narrow phase on", n, "bodies (one step, initial poses)")
    print(f"   broad phase: {len(broad['pair'])} AABB pairs of n(n − 1)/2 = {n * (n - 1) // 2}"
          f"; box tests: brute {tests['brute']}, sweep-and-prune {tests['sap']}, "
          f"grid {tests['grid']}")  # fmt: skip
    print("   (the grid's cell is the largest box edge, the ground's 12 m: one cell holds every"
          " body, so here it tests every pair)")  # fmt: skip
    print(f"   {'pair':>4}  {'bodies':<20} {'|c_a − c_b|':>11} {'r_a + r_b':>9}  {'outcome':<32}"
          f" narrow")  # fmt: skip
    for k in range(len(broad["pair"])):
        a, b = int(mid["body_a"][k]), int(mid["body_b"][k])
        outcome = int(mid["outcome"][k])
        mine = contacts["pair"] == k
        if outcome != 0:
            narrow = ""
        elif mine.any():
            kind = CONTACT_KINDS[int(contacts["kind"][mine][0])]
            narrow = f"{mine.sum()} point(s), depth {contacts['depth'][mine].max():.4f} m, {kind}"
        else:
            narrow = "no contact (exact test: apart)"
        tris = tri["pair"] == k
        if tris.any():
            narrow += f"; triangle pairs tested {tris.sum()}, intersecting {tri['hit'][tris].sum()}"
        print(f"   {k:>4}  {names[a] + ' · ' + names[b]:<20} {mid['centre_distance'][k]:>11.4f}"
              f" {mid['radius_sum'][k]:>9.4f}  {MID_OUTCOMES[outcome]:<32} {narrow}")  # fmt: skip
    outcomes = np.asarray(mid["outcome"])
    pairs_with_contact = len(np.unique(contacts["pair"]))
    steps = tables["steps"]
    print(f"   mid phase: {int((outcomes == 1).sum())} dropped by the spheres, "
          f"{int((outcomes == 2).sum())} by the OBBs, {int((outcomes == 3).sum())} untested "
          f"(both static), {int((outcomes == 0).sum())} kept "
          f"({int(steps['mid_tests'][0])} BV tests); narrow phase: {pairs_with_contact} pairs "
          f"in contact, {len(contacts['pair'])} contact points, "
          f"{int(steps['bvh_tests'][0])} BVH tests, {len(tri['pair'])} triangle pairs"
          "\n")  # fmt: skip
    rock_pair = tri["pair"][0] if len(tri["pair"]) else -1
    return {
        "chain_bodies": float(n),
        "chain_broad_pairs": float(len(broad["pair"])),
        "chain_brute_tests": float(tests["brute"]),
        "chain_sap_tests": float(tests["sap"]),
        "chain_grid_tests": float(tests["grid"]),
        "chain_dropped_sphere": float((outcomes == 1).sum()),
        "chain_dropped_obb": float((outcomes == 2).sum()),
        "chain_dropped_static": float((outcomes == 3).sum()),
        "chain_kept": float((outcomes == 0).sum()),
        "chain_pairs_in_contact": float(pairs_with_contact),
        "chain_contact_points": float(len(contacts["pair"])),
        "chain_triangle_pairs": float(len(tri["pair"])),
        "chain_triangle_hits": float(tri["hit"].sum()),
        "chain_rock_depth": float(contacts["depth"][contacts["pair"] == rock_pair].max())
        if rock_pair >= 0
        else math.nan,
        "chain_crate_depth": float(
            contacts["depth"][(contacts["body_a"] == 0) & (contacts["body_b"] == 1)].max()
        ),
    }


def sap_coherence() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 2: swaps per frame, slow motion against teleports, n boxes at constant density."""
    rng = np.random.default_rng(9)
    n = SAP_BOXES
    side = (n / 0.05) ** (1 / 3)  # 0.05 boxes per m³
    centres = rng.uniform(0, side, (n, 3))
    half = rng.uniform(0.2, 0.5, (n, 3))
    velocity = rng.normal(0, 1.0, (n, 3))  # about 1.7 m/s
    dt = 1 / 60
    sap = SweepAndPrune(axis=0)
    sap.update(centres - half, centres + half)
    slow, jump, tests = [], [], []
    for _ in range(SAP_FRAMES):
        centres = centres + velocity * dt
        r = sap.update(centres - half, centres + half)
        slow.append(r.swaps)
        tests.append(r.tests)
    for _ in range(SAP_FRAMES // 4):
        centres = rng.uniform(0, side, (n, 3))
        jump.append(sap.update(centres - half, centres + half).swaps)
    random_inversions = (2 * n) * (2 * n - 1) / 4
    med_slow, med_jump = float(np.median(slow)), float(np.median(jump))
    print(f"2. Sweep-and-prune coherence: {n} boxes, the x list of 2n = {2 * n} endpoints")
    print(f"   moving ~{np.linalg.norm(velocity, axis=1).mean() * dt * 100:.1f} cm per frame:"
          f" median {med_slow:.0f} swaps per frame ({med_slow / n:.2f} per box: O(n))")  # fmt: skip
    print(f"   teleporting:             median {med_jump:.0f} swaps per frame; a random order "
          f"has m(m − 1)/4 = {random_inversions:.0f} inversions (O(n²))")  # fmt: skip
    print(f"   ratio {med_jump / max(med_slow, 1):.0f}×; the sweep's box tests per frame stay"
          f" ~{np.median(tests):.0f} either way (brute force: {n * (n - 1) // 2})\n")  # fmt: skip
    figures = {
        "sap_boxes": float(n),
        "sap_swaps_slow": med_slow,
        "sap_swaps_teleport": med_jump,
        "sap_swaps_random_inversions": random_inversions,
        "sap_tests_per_frame": float(np.median(tests)),
    }
    return figures, {"slow": np.array(slow), "teleport": np.array(jump)}


def pile_scene() -> list[Body]:
    """Part 3: crates, balls and mesh rocks dropped onto the ground."""
    rng = np.random.default_rng(3)
    rock = trimesh.creation.icosphere(subdivisions=1, radius=0.25)
    bodies: list[Body] = [ground(0.3)]
    for k in range(12):
        x, z = rng.uniform(-1.2, 1.2, 2)
        y = 0.4 + 0.45 * k
        q = quat_from_axis_angle(rng.normal(size=3), float(rng.uniform(0, math.pi)))
        if k % 3 == 0:
            bodies.append(box_body([0.2, 0.15, 0.25], 1.0, [x, y, z], orientation=q,
                                   restitution=0.3, name=f"crate-{k}"))  # fmt: skip
        elif k % 3 == 1:
            bodies.append(sphere_body(0.2, 1.0, [x, y, z], restitution=0.3, name=f"ball-{k}"))
        else:
            bodies.append(mesh_body(rock.vertices, rock.faces, 1.0, [x, y, z], orientation=q,
                                    restitution=0.3, name=f"rock-{k}"))  # fmt: skip
    return bodies


def cost_model(steps: int = 90) -> dict[str, float]:
    """Part 3: the cost model's counts and measured unit costs over a falling pile."""
    world = World(pile_scene(), WorldSettings(broad_phase="sap"))
    for _ in range(steps):
        world.step(1 / 60)
    s, timings = world.trace.table("steps"), world.trace.table("timings")
    n_v, n_p, n_u = (int(s[k].sum()) for k in ("n_v", "n_p", "n_u"))
    t_v, t_p, t_u = (float(timings[k].sum()) for k in ("time_v", "time_p", "time_u"))
    total = t_v + t_p + t_u
    # Unit costs: each stage's total time over its total count.
    c_v, c_p, c_u = t_v / max(n_v, 1), t_p / max(n_p, 1), t_u / max(n_u, 1)
    model = s["n_v"] * c_v + s["n_p"] * c_p + s["n_u"] * c_u
    measured = timings["time_v"] + timings["time_p"] + timings["time_u"]
    busy, quiet = int(np.argmax(s["n_p"])), int(np.argmin(s["n_p"]))
    print(f"3. Cost model t = n_v c_v + n_p c_p + n_u c_u over {steps} steps of a falling pile"
          f" ({len(world.bodies)} bodies)")  # fmt: skip
    print(f"   n_v = {n_v} BV tests (broad + mid + BVH), n_p = {n_p} primitive tests "
          f"(triangle pairs + analytic pairs), n_u = {n_u} BV updates")  # fmt: skip
    print(f"   unit costs (stage time / count): c_v = {c_v * 1e6:.3f} µs, "
          f"c_p = {c_p * 1e6:.3f} µs, c_u = {c_u * 1e6:.3f} µs")  # fmt: skip
    print(f"   shares of t: BV tests {t_v / total:.0%}, primitive tests {t_p / total:.0%}, "
          f"updates {t_u / total:.0%}")  # fmt: skip
    for label, k in (("busiest", busy), ("quietest", quiet)):
        print(f"   {label} step {k}: n_v {s['n_v'][k]}, n_p {s['n_p'][k]}, n_u {s['n_u'][k]}: "
              f"model {model[k] * 1e3:.2f} ms, measured {measured[k] * 1e3:.2f} ms")  # fmt: skip
    print("   (the c's are not constants here: each stage also pays per-call Python overheads"
          " that do not grow with its count)\n")  # fmt: skip
    return {
        "cost_n_v": float(n_v),
        "cost_n_p": float(n_p),
        "cost_n_u": float(n_u),
        "cost_c_v_s": c_v,
        "cost_c_p_s": c_p,
        "cost_c_u_s": c_u,
        "cost_model_busiest_s": float(model[busy]),
        "cost_measured_busiest_s": float(measured[busy]),
        "cost_bodies": float(len(world.bodies)),
        "cost_steps": float(steps),
    }


def bouncing_ball() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Part 4: drop a ball of restitution e on a static ground (e = 1); measure e back."""
    r = 0.1
    ball = sphere_body(r, 1.0, [0, r + BALL_DROP, 0], restitution=BALL_E, name="ball")
    world = World([ground(1.0), ball])
    heights, impacts, v_before, v_after = [], [], [], []
    for _ in range(int(BALL_TIME / BALL_DT)):
        tables = world.step(BALL_DT)
        heights.append(world.position[1, 1] - r)
        imp = tables["impulses"]
        if len(imp["impulse"]) and imp["vn_before"][0] < -0.5:
            impacts.append(world.step_index - 1)
            v_before.append(float(imp["vn_before"][0]))
            v_after.append(float(imp["vn_after"][0]))
    h = np.array(heights)
    # Apexes: the highest point between consecutive impacts.
    apexes = [float(h[a:b].max()) for a, b in zip(impacts, [*impacts[1:], len(h)], strict=True)]
    drops = [BALL_DROP, *apexes[:-1]]
    ratios = [math.sqrt(up / down) for up, down in zip(apexes, drops, strict=True)]
    v_ratio = -v_after[0] / v_before[0]
    bound = (2 * abs(v_before[0]) * BALL_DT + ResponseSettings().slop) / (2 * BALL_E * BALL_DROP)
    print(f"4. A ball (e = {BALL_E}) dropped from H = {BALL_DROP} m onto a static ground,"
          f" dt = {BALL_DT * 1e3:g} ms")  # fmt: skip
    print(f"   impulse: v_before {v_before[0]:.4f} m/s, v_after {v_after[0]:.4f} m/s, "
          f"−v_after/v_before = {v_ratio:.6f} (exact by construction)")  # fmt: skip
    for k, (up, down, cr) in enumerate(zip(apexes[:3], drops[:3], ratios[:3], strict=False)):
        print(f"   bounce {k + 1}: from {down:.4f} m to h = {up:.4f} m, "
              f"C_r = √(h/H) = {cr:.4f} (error {cr - BALL_E:+.4f})")  # fmt: skip
    print(
        f"   the discrete step bounds the error by (2 v dt + slop)/(2 e H) = {bound:.4f}: the"
        " contact is seen up to one step late and the correction lifts the ball out\n"
    )
    figures = {
        "ball_e": BALL_E,
        "ball_drop": BALL_DROP,
        "ball_first_apex": apexes[0],
        "ball_cr_first": ratios[0],
        "ball_cr_velocity": v_ratio,
        "ball_cr_error_bound": bound,
        "ball_bounces": float(len(impacts)),
    }
    return figures, {"t": np.arange(1, len(h) + 1) * BALL_DT, "height": h}


def write_figures(out: pathlib.Path, swaps: dict[str, np.ndarray], ball: dict[str, np.ndarray]):
    """``out/sap_coherence.png`` and ``out/bounce.png``; returns their paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.semilogy(swaps["slow"], marker=".", label="slow motion (~3 cm per frame)")
    ax.semilogy(np.arange(len(swaps["teleport"])) + len(swaps["slow"]), swaps["teleport"],
                marker="x", label="teleport")  # fmt: skip
    ax.set(xlabel="frame", ylabel="insertion-sort swaps", title="Sweep-and-prune coherence")
    ax.legend()
    fig.tight_layout()
    sap_path = out / "sap_coherence.png"
    fig.savefig(sap_path, dpi=100)
    plt.close(fig)
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(ball["t"], ball["height"])
    ax.axhline(BALL_E**2 * BALL_DROP, color="grey", linewidth=0.8, label="e²H")
    ax.set(xlabel="time (s)", ylabel="height of the ball's bottom (m)",
           title=f"Bouncing ball, e = {BALL_E}")  # fmt: skip
    ax.legend()
    fig.tight_layout()
    ball_path = out / "bounce.png"
    fig.savefig(ball_path, dpi=100)
    plt.close(fig)
    print(f"charts: {sap_path}, {ball_path}")
    return sap_path, ball_path


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the four parts; write the charts to ``out`` unless it is None.

    Returns:
        The printed key figures by name.
    """
    figures = broad_mid_narrow()
    sap, swaps = sap_coherence()
    figures |= sap
    figures |= cost_model()
    ball, trajectory = bouncing_ball()
    figures |= ball
    if out is not None:
        write_figures(out, swaps, trajectory)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("09", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
