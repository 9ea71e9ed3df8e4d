"""The formula panel: each stage's equation with the selection's actual numbers.

    vertex     world = world_from_model · model, view, clip = clip_from_model · model,
               ndc = clip.xyz / w, window = viewport(ndc), with the matrices
    triangle   outcodes and trivial reject, eye-space facing, the snapped signed area and the
               cull decision, the pieces clipping made
    clip vtx   P = N + t·(F − N), its plane distances, and P = Σ b_k·P_k against the triangle
    piece      snapping, a2, the edge functions e_k = A_k·x + B_k·y + C_k at the pixel cursor
               with the tie bias, the bounding box
    fragment   E_k at the pixel centre, λ_k = E_k / ΣE, z = Σ λ_k z_k, the perspective
               weights ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j), the colour (times the texel of a
               textured draw), the depth test, the blend
    sample     uv, derivatives, ρ, λ, λ', levels, bilinear taps (``texture_formulas.py``)
    pixel      its history (every fragment, in order)

The text is a rich Text; its plain string is what tests read.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from rich.text import Text

from rtgp_lab.gi.cubemap import FACE_NAMES
from rtgp_lab.pipeline.assemble import PLANES, STATUS_NAMES
from rtgp_lab.pipeline.setup import SETUP_STATUS_NAMES
from rtgp_lab.tui.data import DECISIONS
from rtgp_lab.tui.formula_text import BAD, EQ, HEAD, NUM, OK, Lines
from rtgp_lab.tui.model import DebuggerModel
from rtgp_lab.tui.texture_formulas import explain_sample


def _v(values: Sequence[float] | np.ndarray, digits: int = 4) -> str:
    return "(" + ", ".join(f"{float(x):.{digits}f}" for x in values) + ")"


def _matrix(name: str, m: np.ndarray) -> list[str]:
    rows = ["  [" + " ".join(f"{x:8.3f}" for x in r) + " ]" for r in m]
    return [f"{name} =", *rows]


def explain(model: DebuggerModel, width: int = 41, height: int = 11) -> Text:
    """The formula text for the model's selection (or a hint when nothing is selected),
    its figures drawn to fit a panel of ``width`` × ``height`` cells (its content size)."""
    sel = model.focus
    out = Lines(width, height)
    if sel is None:
        empty = model.n_rows() == 0
        out.add(
            ("Nothing to explain: this table has no rows." if empty else "Nothing selected.", HEAD)
        )
        out.add(
            "Move in a table (↑ ↓) or step (n): the row under the cursor is the selection, "
            "its equation appears here with the actual numbers, and ● marks the rows linked "
            "to it in every stage's table. f (or Enter) follows it to its products, b to its "
            "sources; : goes to a pixel, triangle, vertex or fragment; ? lists every key."
        )
        return out.text
    anchor = model.selection
    if anchor is not None and anchor != sel:
        n = model.related.count(model.view.name)
        out.add(
            (f"following {anchor.label(model.data.width)}", EQ),
            f" · {n} related row{'s' * (n != 1)} here (●) · this row:",
        )
    handler = {
        "draw": _draw,
        "vertex": _vertex,
        "prim": _triangle,
        "cv": _clip_vertex,
        "piece": _piece,
        "frag": _fragment,
        "sample": _sample,
        "pixel": _pixel,
    }[sel.kind]
    handler(model, sel.id, out)
    return out.text


def _sample(model: DebuggerModel, i: int, out: Lines) -> None:
    explain_sample(model, i, out)


def _draw(model: DebuggerModel, i: int, out: Lines) -> None:
    d = model.data.tables["draws"]
    out.add((f"draw {i} · {d['name'][i]}", HEAD))
    out.add(f"vertices {d['first_vertex'][i]}..{d['first_vertex'][i] + d['vertices'][i] - 1}")
    out.add(f"triangles {d['first_prim'][i]}..{d['first_prim'][i] + d['triangles'][i] - 1}")
    out.add(f"shading {d['shading'][i]} · cull {d['cull'][i]} · depth {d['depth_test'][i]}")
    out.add(f"depth write {bool(d['depth_write'][i])} · blend {d['blend'][i]}")
    out.add(f"fragments {d['fragments'][i]} · written {d['written'][i]}")
    m = model.data.scene.meshes[i]
    for line in _matrix("world_from_model", np.asarray(m.world_from_model)):
        out.add(line)


def _vertex(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    v = data.tables["vertices"]
    draw = int(v["draw_id"][i])
    out.add((f"vertex {i} · draw {draw} {data.draw_name(draw)} · local {v['local_id'][i]}", HEAD))
    model_p = [v[f"model_{c}"][i] for c in "xyzw"]
    clip = [float(v[f"clip_{c}"][i]) for c in "xyzw"]
    out.add("model  = ", (_v(model_p), NUM))
    out.add(("world  = world_from_model · model", EQ))
    out.add("       = ", (_v([v[f"world_{c}"][i] for c in "xyz"]), NUM))
    out.add(("view   = view_from_world · world", EQ))
    out.add("       = ", (_v([v[f"view_{c}"][i] for c in "xyz"]), NUM))
    out.add(("clip   = clip_from_model · model", EQ), "  (float32, like the GPU)")
    out.add("       = ", (_v(clip), NUM))
    w = clip[3]
    out.add(("ndc    = clip.xyz / w", EQ), f"   w = {w:.4f}")
    if w > 0:
        out.add("       = ", (_v([v[f"ndc_{c}"][i] for c in "xyz"]), NUM))
    else:
        out.add(("       w ≤ 0: behind the eye, meaningless until clipped", BAD))
    W, H = data.width, data.height
    out.add(("window = (W/2·(x+1), H/2·(y+1), (z+1)/2)", EQ), f"  W={W} H={H}")
    if w > 0:
        out.add("       = ", (_v([v[f"window_{c}"][i] for c in "xyz"], 3), NUM))
        px, py = float(v["window_x"][i]), float(v["window_y"][i])
        out.add(
            f"         pixel ({int(np.floor(px))}, {int(np.floor(py))}) y up, "
            f"row {H - 1 - int(np.floor(py))}"
        )
    mesh = data.scene.meshes[draw]
    cam = data.scene.camera
    clip_from_model = cam.clip_from_view @ cam.view_from_world @ np.asarray(mesh.world_from_model)
    for line in _matrix("clip_from_model", clip_from_model):
        out.add(line)
    for line in _matrix("view_from_world", np.asarray(cam.view_from_world)):
        out.add(line)
    p = data.tables["primitives"]
    uses = np.flatnonzero((p["v0"] == i) | (p["v1"] == i) | (p["v2"] == i))
    out.add(f"used by triangles {_list(uses)}")


def _list(ids: np.ndarray, limit: int = 8) -> str:
    values = [int(x) for x in ids]
    if not values:
        return "none"
    more = f" … (+{len(values) - limit})" if len(values) > limit else ""
    return ", ".join(str(x) for x in values[:limit]) + more


def _signed(v: int) -> str:
    return f"+ {v}" if v >= 0 else f"− {-v}"


def _bits(code: int) -> str:
    return "".join("RLTBNF"[k] if code >> k & 1 else "·" for k in range(6))


def _triangle(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    p, s = data.tables["primitives"], data.tables["setup"]
    draw = int(p["draw_id"][i])
    status = STATUS_NAMES[int(p["status"][i])]
    decision = DECISIONS[int(p["decision"][i])]
    out.add((f"triangle {i} · draw {draw} {data.draw_name(draw)} · local {p['local_id'][i]}", HEAD))
    ids = [int(p[f"v{k}"][i]) for k in range(3)]
    codes = [int(p[f"outcode{k}"][i]) for k in range(3)]
    out.add(f"vertices v{ids[0]} v{ids[1]} v{ids[2]}")
    out.add(("outcode bit k: outside plane k (R L T B N F)", EQ))
    out.add("  " + "  ".join(f"v{ids[k]} {_bits(codes[k])}" for k in range(3)))
    both = codes[0] & codes[1] & codes[2]
    out.add(
        ("reject ⇔ o0 & o1 & o2 ≠ 0", EQ),
        f": {_bits(both)} → ",
        ("rejected" if both else "not rejected", BAD if both else OK),
    )
    out.add(f"assembly status: {status}")
    eye = float(p["eye_facing"][i])
    out.add(("eye facing = (p1 − p0) × (p2 − p0) · (eye − p0)", EQ))
    out.add("           = ", (f"{eye:.6g}", NUM), f" → {'front' if eye > 0 else 'back'}")
    pieces = np.flatnonzero(s["prim_id"] == i)
    if len(pieces):
        k = int(pieces[0])
        facing = int(s["facing"][k])
        a2 = facing * int(s["area2"][k])
        out.add(("a2 = (X1 − X0)(Y2 − Y0) − (X2 − X0)(Y1 − Y0)", EQ), f"  snapped, piece {k}")
        if facing >= 0:
            X = [int(s[f"X{j}"][k]) for j in range(3)]
            Y = [int(s[f"Y{j}"][k]) for j in range(3)]
            out.add(f"   = ({X[1] - X[0]})({Y[2] - Y[0]}) − ({X[2] - X[0]})({Y[1] - Y[0]})")
        else:
            out.add("   (setup stored the corners reordered 0, 2, 1: a2 = −|a2|)")
        side = "counter-clockwise (front)" if a2 > 0 else "clockwise (back)"
        out.add("   = ", (str(a2), NUM), f" → {side if a2 else 'degenerate'}")
    cull = data.tables["draws"]["cull"][draw]
    out.add(f"cull {cull} → ", (decision, OK if decision == "raster" else BAD))
    if status == "clipped":
        cv = data.tables["clip_vertices"]
        rows = np.flatnonzero(cv["prim_id"] == i)
        planes = sorted({PLANES[int(x)] for x in cv["plane"][rows] if x >= 0})
        out.add(("clipped against ", EQ), ", ".join(planes) or "nothing")
        new = rows[cv["vertex_id"][rows] < 0]
        out.add(f"polygon: {len(rows)} vertices, {len(new)} new (c{_list(new)})")
    out.add(f"pieces {_list(pieces)}")
    f = data.tables["fragments"]
    lo, hi = np.searchsorted(f["prim_id"], [i, i + 1])
    m = data.tables["merge"]
    span = f" (frag {lo}..{hi - 1})" if hi > lo else ""
    out.add(f"fragments {hi - lo}{span} · written {int(m['written'][lo:hi].sum())}")


def _clip_vertex(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    cv, v = data.tables["clip_vertices"], data.tables["vertices"]
    prim = int(cv["prim_id"][i])
    plane = int(cv["plane"][i])
    vid = int(cv["vertex_id"][i])
    head = f"clip vertex {i} of triangle {prim} · "
    head += f"original vertex v{vid}" if vid >= 0 else f"made on the {PLANES[plane]} plane"
    out.add((head, HEAD))
    clip = [float(cv[f"clip_{c}"][i]) for c in "xyzw"]
    if vid < 0:
        t = float(cv["t"][i])
        out.add(("P = N + t·(F − N)", EQ), "  N: the edge's endpoint nearer the plane")
        out.add(("t = d_N / (d_N − d_F)", EQ), " = ", (f"{t:.6f}", NUM))
    out.add("clip P = ", (_v(clip), NUM))
    out.add(("plane distances (≥ 0 inside):", EQ))
    names = ("w − x", "w + x", "w − y", "w + y", "w + z", "w − z")
    for k, name in enumerate(PLANES):
        d = float(cv[f"d_{name}"][i])
        mark = " ← on it" if k == plane else ""
        out.add(f"  {name:<6} {names[k]} = ", (f"{d:10.5f}", OK if d >= 0 else BAD), mark)
    b = [float(cv[f"b{k}"][i]) for k in range(3)]
    p = data.tables["primitives"]
    corners = [int(p[f"v{k}"][prim]) for k in range(3)]
    P = np.array([[float(v[f"clip_{c}"][k]) for c in "xyzw"] for k in corners])
    out.add(("P = Σ b_k·P_k", EQ), " b = ", (_v(b), NUM))
    out.add("  = ", (_v(np.asarray(b) @ P), NUM), " (clip space is linear)")
    s = data.tables["setup"]
    uses = np.flatnonzero((s["cv0"] == i) | (s["cv1"] == i) | (s["cv2"] == i))
    out.add(f"corner of pieces {_list(uses)}")


def _piece(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    s = data.tables["setup"]
    status = SETUP_STATUS_NAMES[int(s["status"][i])]
    facing = int(s["facing"][i])
    out.add((f"piece {i} of triangle {s['prim_id'][i]} · {status} · facing {facing:+d}", HEAD))
    bits = int(data.trace.meta["rules"]["subpixel_bits"])
    one = 1 << bits
    out.add((f"snap: X = round(2^{bits}·(x_w − ½)), Y likewise", EQ))
    for k in range(3):
        src = int(s[f"src{k}"][i])
        name = f"v{src}" if src >= 0 else f"c{-1 - src}"
        out.add(
            f"  {k} {name:>6} x_w {float(s[f'wx{k}'][i]):9.3f} y_w {float(s[f'wy{k}'][i]):9.3f}"
            f" → X {int(s[f'X{k}'][i])} Y {int(s[f'Y{k}'][i])}"
        )
    out.add(
        ("a2 = (X1 − X0)(Y2 − Y0) − (X2 − X0)(Y1 − Y0)", EQ),
        " = ",
        (str(facing * int(s["area2"][i])), NUM),
    )
    out.add(("e_k(P) = A_k·P_x + B_k·P_y + C_k", EQ), "  (edge k is opposite corner k)")
    x, row = model.pixel
    y = data.height - 1 - row
    Px, Py = x * one, y * one
    out.add(f"at the pixel cursor ({x}, {y}↑): lattice P = ({Px}, {Py})")
    inside = True
    for k in range(3):
        A, B, C = (int(s[f"{n}{k}"][i]) for n in "ABC")
        bias = int(s[f"bias{k}"][i])
        e = A * Px + B * Py + C
        ok = e + bias >= 0
        inside &= ok
        out.add(
            f"  e{k} = {A}·{Px} {_signed(B)}·{Py} {_signed(C)} = ",
            (str(e), NUM),
            f"; + bias {bias} → ",
            ("≥ 0" if ok else "< 0", OK if ok else BAD),
        )
    x0, y0, x1, y1 = (int(s[c][i]) for c in ("x0", "y0", "x1", "y1"))
    in_box = x0 <= x <= x1 and y0 <= y <= y1
    covered = inside and in_box and status == "raster"
    out.add(
        "covered: ",
        ("yes" if covered else "no", OK if covered else BAD),
        f"   bbox x {x0}..{x1}, y {y0}..{y1}{'' if in_box else ' (pixel outside)'}",
    )
    out.add(("tie rule: bias 0 on left and bottom edges (they own their samples), −1 else", EQ))


def _fragment(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    f, s, m = data.tables["fragments"], data.tables["setup"], data.tables["merge"]
    k = int(f["piece_id"][i])
    prim = int(f["prim_id"][i])
    draw = int(f["draw_id"][i])
    x, y, row = int(f["x"][i]), int(f["y"][i]), int(f["row"][i])
    out.add(
        (f"fragment {i} · piece {k} · triangle {prim} · draw {draw} {data.draw_name(draw)}", HEAD)
    )
    out.add(f"pixel ({x}, {y}↑) · image row {row} · centre P = ({x + 0.5}, {y + 0.5})")
    wx = np.array([float(s[f"wx{j}"][k]) for j in range(3)])
    wy = np.array([float(s[f"wy{j}"][k]) for j in range(3)])
    wz = np.array([float(s[f"wz{j}"][k]) for j in range(3)])
    px, py = x + 0.5, y + 0.5
    e = np.array(
        [
            (wx[b] - wx[a]) * (py - wy[a]) - (wy[b] - wy[a]) * (px - wx[a])
            for a, b in ((1, 2), (2, 0), (0, 1))
        ]
    )
    out.add(("E_k(P) = (x_b − x_a)(P_y − y_a) − (y_b − y_a)(P_x − x_a)", EQ))
    out.add("  E = ", (_v(e, 3), NUM), f"  ΣE = {e.sum():.3f}")
    lam = [float(f[f"lam{j}"][i]) for j in range(3)]
    out.add(("λ_k = E_k / ΣE", EQ), " = ", (_v(lam), NUM))
    z = float(f["z"][i])
    out.add(
        ("z = Σ λ_k z_k", EQ),
        " = " + " + ".join(f"{lam[j]:.3f}·{wz[j]:.4f}" for j in range(3)),
        " = ",
        (f"{z:.6f}", NUM),
    )
    w = np.array([float(s[f"w{j}"][k]) for j in range(3)])
    q = np.array(lam) / w
    omega = q / q.sum()
    out.add(("ω_k = (λ_k / w_k) / Σ_j (λ_j / w_j)", EQ), "  w = ", (_v(w, 3), NUM))
    out.add("    = " + _v(q, 5) + f" / {q.sum():.5f} = ", (_v(omega), NUM))
    p = [float(f[f"p{j}"][i]) for j in range(3)]
    clipped = int(s["cv0"][k]) >= 0
    if clipped:
        out.add(("p = Σ_k ω_k β_k", EQ), " (β_k: the clip vertices' barycentrics) = ", (_v(p), NUM))
    else:
        swapped = int(s["src1"][k]) != int(data.tables["primitives"]["v1"][prim])
        order = " (setup swapped corners 1, 2)" if swapped else ""
        out.add(("p = ω", EQ), f" in the triangle's corner order{order} = ", (_v(p), NUM))
    color = [float(f[f"color_{c}"][i]) for c in "rgba"]
    mode = str(data.tables["draws"]["shading"][draw])
    sample = int(f["sample"][i])
    texel = " · texel" if sample >= 0 else ""
    if _procedural(model, i, draw, out):
        texel = " · pattern"
    if sample >= 0:
        t = data.tables["texture_samples"]
        out.add(
            ("texel = sample(texture, uv, ∂uv)", EQ),
            " = ",
            (_v([float(t[c][sample]) for c in "rgba"], 3), NUM),
            f"  sample {sample}, λ' {float(t['lam'][sample]):.3f} (texturing stage)",
        )
    if _post(model, i, draw, out):
        mp = data.scene.meshes[draw].material.post
        fogged = mp is not None and mp.effect == "fog"
        rule = "colour = f·c + (1 − f)·fog_color" if fogged else "colour = f·c"
        out.add((rule, EQ), " (alpha c.a) = ", (_v(color, 3), NUM))
    elif mode in ("unlit", "gouraud"):
        out.add((f"colour = Σ p_k c_k{texel} ({mode})", EQ), " = ", (_v(color, 3), NUM))
    elif mode == "flat":
        out.add(
            (f"colour = c_2{texel} (flat: the provoking vertex)", EQ), " = ", (_v(color, 3), NUM)
        )
    elif _lighting(model, i, mode, out):
        out.add((f"colour = e + k_a·ρ + Σ π·I·a·s·f·(n·l) ({mode}, ρ = base{texel})", EQ), " = ",
                (_v(color, 3), NUM))  # fmt: skip
    else:
        base = f"base{texel}"
        out.add((f"colour = {mode}(N, X, {base}) per fragment", EQ), " = ", (_v(color, 3), NUM))
    _environment(model, i, draw, out)
    src = [int(m[f"src_{c}"][i]) for c in "rgba"]
    out.add(("src = round(clamp(colour, 0, 1)·255)", EQ), " = ", (str(tuple(src)), NUM))
    _merge(model, i, out)


#: Light samples the shading lines list per light (an area light has up to 256).
LIGHTING_ROWS = 3


def _lighting(model: DebuggerModel, i: int, mode: str, out: Lines) -> bool:
    """The BRDF terms of fragment ``i`` per light sample from the lighting table
    (pipeline/lighting.py); False when it has none (not a BRDF draw)."""
    t = model.data.tables.get("lighting")
    if t is None:
        return False
    rows = np.flatnonzero(t["frag_id"] == i)
    if not len(rows):
        return False
    lights = model.data.scene.lights
    for light in np.unique(t["light"][rows]):
        mine = rows[t["light"][rows] == light]
        kind = lights[int(light)].kind
        total = [float(t[f"contribution_{c}"][mine].sum()) for c in "rgb"]
        out.add((f"light {int(light)} ({kind}), {len(mine)} sample(s)", HEAD), ": Σ = ",
                (_v(total), NUM))  # fmt: skip
        if kind == "hemisphere":  # ρ·H(n), the sky's weight in the attenuation column
            r = int(mine[0])
            out.add(("  ρ·I·mix(ground, sky, a)", EQ), f" (a = ½(1 + n·up) = "
                    f"{float(t['attenuation'][r]):.4f}) = ", (_v(total), NUM))  # fmt: skip
            continue
        for r in (int(x) for x in mine[:LIGHTING_ROWS]):
            dots: list[str | tuple[str, str]] = [f"  sample {int(t['sample'][r])}:"]
            for name in ("n_dot_l", "n_dot_v", "n_dot_h", "v_dot_h"):
                dots += [f"  {name.replace('_dot_', '·')} ", (f"{float(t[name][r]):.4f}", NUM)]
            out.add(*dots)

            def rgb(name: str, r: int = r) -> str:
                return _v([float(t[f"{name}_{c}"][r]) for c in "rgb"])

            d, g = f"{float(t['D'][r]):.4g}", f"{float(t['G'][r]):.4f}"
            out.add(("    D", EQ), " = ", (d, NUM), ("  F", EQ), " = ", (rgb("F"), NUM),
                    ("  G", EQ), " = ", (g, NUM))  # fmt: skip
            out.add(("    f = diffuse + D·F·G/(4 n·l n·v)", EQ), " = ", (rgb("diffuse"), NUM),
                    " + ", (rgb("specular"), NUM))  # fmt: skip
            out.add(("    π·I·a·s·f·(n·l)", EQ), f" (a = {float(t['attenuation'][r]):.4g}, "
                    f"s = {float(t['shadow'][r]):g}) = ", (rgb("contribution"), NUM))  # fmt: skip
        if len(mine) > LIGHTING_ROWS:
            out.add(f"  … {len(mine) - LIGHTING_ROWS} more samples")
        _shadow_lookup(model, i, int(light), out)
    _lobe(model, rows, mode, out)
    return True


def _shadow_lookup(model: DebuggerModel, i: int, light: int, out: Lines) -> None:
    """Light ``light``'s shadow-map lookup of fragment ``i`` (the shadow table,
    pipeline/shadow.py), when it has one."""
    t = model.data.tables.get("shadow")
    if t is None:
        return
    rows = np.flatnonzero((t["frag_id"] == i) & (t["light"] == light))
    if not len(rows):
        return
    r = int(rows[0])
    uvr = _v([float(t[c][r]) for c in ("u", "v", "ref")])
    d, stored = float(t["compared"][r]), float(t["stored"][r])
    out.add(("    shadow map (u, v, r)", EQ), " = ", (uvr, NUM),
            f"  texel ({int(t['texel_i'][r])}, {int(t['texel_j'][r])})")  # fmt: skip
    out.add(("    d = clamp(r − bias, 0, 1)", EQ), " = ", (f"{d:.7f}", NUM),
            " ≤ " if d <= stored else " > ", ("D", EQ), " = ", (f"{stored:.7f}", NUM),
            f"  ({int(t['lit_taps'][r])} of {int(t['taps'][r])} taps lit) → s = ",
            (f"{float(t['visibility'][r]):.4g}", NUM))  # fmt: skip


def _lobe(model: DebuggerModel, rows: np.ndarray, mode: str, out: Lines) -> None:
    """The BRDF lobe f·cos θ for the l of the fragment's first light sample lit from above
    its surface, in the plane of incidence (``tui/lobe.py``; ρ the material's colour),
    drawn to fit the panel (a note when it is narrower than ``PLOT_MIN_WIDTH``)."""
    from rtgp_lab.pipeline.lighting import tangent_frame
    from rtgp_lab.shading.material import material_brdf
    from rtgp_lab.tui.lobe import incidence_plane, lobe, plot_size, polar_plot

    t = model.data.tables["lighting"]
    lights = model.data.scene.lights
    lit = [int(r) for r in rows if lights[int(t["light"][r])].kind != "hemisphere"
           and t["n_dot_l"][r] > 0]  # fmt: skip
    if not lit:
        return
    r = lit[0]
    n, ell = (np.array([[float(t[f"{k}_{c}"][r]) for c in "xyz"]]) for k in ("n", "l"))
    tx, bx = tangent_frame(n)
    l_local = np.array([float(ell[0] @ tx[0]), float(ell[0] @ bx[0]), float(ell[0] @ n[0])])
    draw = int(t["draw_id"][r])
    material = model.data.scene.meshes[draw].material
    rho = np.array(material.color[:3], dtype=np.float64)  # the material's, not the texel's
    brdf = material_brdf(material, mode)
    theta, radius = lobe(brdf, l_local, rho)
    _, theta_l = incidence_plane(l_local)
    peak = float(np.degrees(theta[int(np.argmax(radius))]))
    out.add((f"BRDF lobe f·cos θ for l of light {int(t['light'][r])}", HEAD),
            f" (plane of incidence, θ_l = {np.degrees(theta_l):.1f}°, peak at θ = ",
            (f"{peak:.1f}°", NUM), f", max {float(radius.max()):.4g})")  # fmt: skip
    size = plot_size(out.width, out.height)
    if size is None:
        out.add("(too narrow to plot)")
        return
    for line in polar_plot(theta, radius, theta_l, *size):
        out.add(line)


def _procedural(model: DebuggerModel, i: int, draw: int, out: Lines) -> bool:
    """The procedural pattern's lines for fragment ``i`` (False: its draw has none)."""
    data = model.data
    t = data.tables.get("procedural_samples")
    mp = data.scene.meshes[draw].material.procedural
    if t is None or mp is None or not len(t["frag_id"]):
        return False
    r = int(np.searchsorted(t["frag_id"], i))
    if r >= len(t["frag_id"]) or int(t["frag_id"][r]) != i:
        return False
    axes = "xy" if mp.space == "uv" else "xyz"
    q = [float(t[f"q_{c}"][r]) for c in axes]
    dx = [float(t[f"dqdx_{c}"][r]) for c in axes]
    dy = [float(t[f"dqdy_{c}"][r]) for c in axes]
    filtered = "filtered" if mp.filtered else "unfiltered"
    out.add((f"pattern {mp.pattern} in {mp.space} space · scale {mp.scale:g} · {filtered}",
             HEAD))  # fmt: skip
    out.add((f"q = scale · Σ p_k c_k ({mp.space})", EQ), " = ", (_v(q), NUM))
    out.add(("∂q/∂x, ∂q/∂y (fine, in the 2×2 quad; R18)", EQ), " = ", (_v(dx, 5), NUM), ", ",
            (_v(dy, 5), NUM), f"  helpers {int(t['helpers'][r])}")  # fmt: skip
    out.add(("width = max_k |∂q_k/∂x| + |∂q_k/∂y|", EQ), " = ",
            (f"{float(t['width'][r]):.5f}", NUM), " pattern units per pixel")  # fmt: skip
    if mp.pattern in ("noise", "marble", "wood"):
        terms = [float(t[f"octave_{k}"][r]) for k in range(mp.octaves)]
        out.add(("octaves wᵢ·½ⁱ·noise(2ⁱ q)", EQ), " = ", (_v(terms), NUM))
    rgba = [float(t[c][r]) for c in "rgba"]
    out.add((f"m = {mp.pattern}(q, width)", EQ), " = ", (f"{float(t['mask'][r]):.4f}", NUM),
            ";  mix(a, b, m) = ", (_v(rgba, 3), NUM))  # fmt: skip
    return True


def _first_row(model: DebuggerModel, table: str, i: int) -> tuple[Any, int] | None:
    """The table ``table`` and its first row of fragment ``i`` (None: no such row)."""
    t = model.data.tables.get(table)
    if t is None:
        return None
    rows = np.flatnonzero(t["frag_id"] == i)
    return (t, int(rows[0])) if len(rows) else None


def _post(model: DebuggerModel, i: int, draw: int, out: Lines) -> bool:
    """A post pass's effect at fragment ``i`` (the post table, pipeline/post.py; False: its
    draw runs none)."""
    mp = model.data.scene.meshes[draw].material.post
    found = _first_row(model, "post", i)
    if mp is None or found is None:
        return False
    t, r = found
    c = [float(t[f"in_{k}"][r]) for k in "rgba"]
    if mp.effect == "fog":
        out.add((f"post effect fog · ρ = {mp.density:g} · fog {_v(list(mp.fog_color), 3)}",
                 HEAD))  # fmt: skip
    else:
        out.add(("post effect ssao (AO from a gbuffer pass, gi/ao.py)", HEAD))
    out.add(("c = texelFetch(colour, (x, y))", EQ), " = ", (_v(c, 3), NUM),
            ("  z = texelFetch(depth, (x, y)).r", EQ), " = ",
            (f"{float(t['depth'][r]):.7f}", NUM))  # fmt: skip
    out.add(("d = −z_v / w_v of view_from_clip·(0, 0, 2z − 1, 1)", EQ), " = ",
            (f"{float(t['distance'][r]):.4f}", NUM),
            ("  f = exp(−ρ·d)" if mp.effect == "fog" else "  f = 1 − AO(x, y)", EQ), " = ",
            (f"{float(t['factor'][r]):.6f}", NUM))  # fmt: skip
    return True


def _environment(model: DebuggerModel, i: int, draw: int, out: Lines) -> bool:
    """The environment lookup's lines for fragment ``i`` (pipeline/environment.py; False:
    its draw has none)."""
    me = model.data.scene.meshes[draw].material.environment
    found = _first_row(model, "environment_samples", i)
    if me is None or found is None:
        return False
    t, r = found

    def vec(name: str) -> str:
        return _v([float(t[f"{name}_{c}"][r]) for c in "xyz"], 4)

    law = "reflect(−v, n)" if me.mode == "reflect" else f"refract(−v, n, 1/{me.ior:g})"
    out.add((f"environment {me.map} {me.size}² · {me.mode} · mix {me.mix:g}", HEAD))
    out.add(("n", EQ), " = ", (vec("n"), NUM), ("  v = normalize(eye − X)", EQ), " = ",
            (vec("v"), NUM))  # fmt: skip
    face = FACE_NAMES[int(t["face"][r])]
    out.add((f"r = {law}", EQ), " = ", (vec("dir"), NUM), f"  face {face}, (s, t) = ",
            (_v([float(t["s"][r]), float(t["t"][r])], 4), NUM))  # fmt: skip
    env = [float(t[c][r]) for c in "rgba"]
    out.add(("env = texture(cube, r) (LINEAR)", EQ), " = ", (_v(env, 3), NUM),
            ";  colour.rgb = (1 − mix)·colour.rgb + mix·env.rgb")  # fmt: skip
    return True


def _merge(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    m, f = data.tables["merge"], data.tables["fragments"]
    draws = data.tables["draws"]
    draw = int(f["draw_id"][i])
    bits = int(data.trace.meta["rules"]["depth_bits"])
    d, stored = int(m["depth"][i]), int(m["depth_before"][i])
    func = str(draws["depth_test"][draw])
    ok = bool(m["depth_pass"][i])
    out.add((f"d = round(z·(2^{bits} − 1))", EQ), " = ", (str(d), NUM))
    ops = {
        "less": "<",
        "lequal": "≤",
        "greater": ">",
        "gequal": "≥",
        "equal": "=",
        "notequal": "≠",
        "always": "always",
        "never": "never",
        "false": "off",
    }
    if func == "false":
        out.add("depth test off → ", ("pass", OK))
    else:
        out.add(
            f"depth test {func}: {d} {ops[func]} stored {stored} → ",
            ("pass" if ok else "fail", OK if ok else BAD),
        )
    src = [int(m[f"src_{c}"][i]) for c in "rgba"]
    dst = [int(m[f"before_{c}"][i]) for c in "rgba"]
    res = [int(m[f"after_{c}"][i]) for c in "rgba"]
    blend = str(draws["blend"][draw])
    if not bool(m["written"][i]):
        out.add("not written: the pixel keeps ", (str(tuple(dst)), NUM))
        return
    if blend == "alpha":
        out.add(("result = S·α + D·(1 − α)", EQ), f" (8-bit lerp, α = {src[3]}/255)")
    elif blend == "additive":
        out.add(("result = min(S + D, 255)", EQ))
    else:
        out.add(("result = S", EQ), " (blending off)")
    out.add(f"  S {tuple(src)}  D {tuple(dst)} → ", (str(tuple(res)), NUM))


def _pixel(model: DebuggerModel, i: int, out: Lines) -> None:
    data = model.data
    x, row = i % data.width, i // data.width
    out.add((f"pixel ({x}, {row}) · window y {data.height - 1 - row}", HEAD))
    events = data.trace.pixel_history(x, row)
    if not events:
        out.add("no fragment reached it: the clear colour stands")
        return
    out.add(("history in draw order: depth test, then blend", EQ))
    for e in events:
        test = ("pass", OK) if e.depth_pass else ("fail", BAD)
        out.add(
            f"  tri {e.prim_id} ({data.draw_name(e.draw_id)}) z {e.depth:.6f} vs "
            f"{e.depth_before:.6f} ",
            test,
            f" → {e.color_after}",
        )
        for k, depth, passed, written in e.samples:  # a multisampled frame's samples
            out.add(f"      sample {k} z {depth:.6f} ", ("pass", OK) if passed else ("fail", BAD),
                    " written" if written else "")  # fmt: skip
