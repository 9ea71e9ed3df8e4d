"""The formula panel for a texture sample: its derivation with the recorded numbers.

    uv, the quad derivatives, ρ = max(P_x, P_y) in level-0 texels (R9), λ (exact or
    llvmpipe's ½·fastlog2 ρ²), anisotropic probes, λ' = clamp(λ + bias, min, max), the
    level(s) (R10), per level read: u·w_k − ½ → i0, wrap (R11), α, likewise j0, β, the four
    texels and the filtered value (R12), then the blend between the levels. With llvmpipe's
    EWA filter (``texture/ewa.py``) instead of the taps: the footprint in level texels, the
    ellipse A, B, C, F, its centre and box, the weight rule, the texels weighted and Σ w.

Every number shown is a column of ``texture_samples`` except the intermediate steps the
table does not keep (P_x, P_y, the unwrapped i0, the texel values), which are recomputed
here from the recorded columns and the texture, as the notes write them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from rtgp_lab.texture.image import Texture
from rtgp_lab.texture.lod import footprint
from rtgp_lab.texture.sample import filter_level, uses_eight_bit
from rtgp_lab.texture.sampler import Sampler
from rtgp_lab.tui.formula_text import EQ, HEAD, NUM, OK, Lines
from rtgp_lab.tui.texture_view import ewa_box, level_is_linear, tap_uv

if TYPE_CHECKING:
    from rtgp_lab.tui.model import DebuggerModel


#: The wrap rule of each mode as the notes / GL Table 8.20 write it (R11).
WRAP_RULES: dict[str, str] = {
    "repeat": "i mod n",
    "mirrored_repeat": "(n − 1) − mirror((i mod 2n) − n)",
    "clamp_to_edge": "clamp(i, 0, n − 1)",
    "clamp_to_border": "clamp(i, −1, n), outside: border",
    "mirror_clamp_to_edge": "clamp(mirror(i), 0, n − 1)",
}


def _f(x: float, digits: int = 4) -> str:
    return f"{x:.{digits}f}"


def _sq(x: float) -> str:
    """x² written so that a negative x reads right: (-0.5)²."""
    return f"{x:.3f}²" if x >= 0 else f"({x:.3f})²"


def sampler_lines(s: Sampler) -> tuple[str, str]:
    """(``min linear_mipmap_linear · mag linear · wrap repeat × repeat``,
    ``lod llvmpipe · anisotropy 8 · bias 0.5``): the sampler state in two short lines."""
    first = f"min {s.min_filter} · mag {s.mag_filter} · wrap {s.wrap_s} × {s.wrap_t}"
    parts = [f"lod {s.lod}", f"precision {s.precision}"]
    if s.max_anisotropy > 1.0:
        parts.append(f"anisotropy {s.max_anisotropy:g} ({s.aniso_filter})")
    if s.lod_bias:
        parts.append(f"bias {s.lod_bias:g}")
    return first, " · ".join(parts)


def explain_sample(model: DebuggerModel, i: int, out: Lines) -> None:
    """Append the derivation of texture sample ``i`` (a row of texture_samples) to ``out``."""
    data = model.data
    t = data.tables["texture_samples"]
    frag, draw = int(t["frag_id"][i]), int(t["draw_id"][i])
    mt = data.draw_texture(draw)
    assert mt is not None, "a texture sample of an untextured draw"
    tex, s = mt.texture, mt.sampler
    f = data.tables["fragments"]
    out.add(
        (f"texture sample {i} · fragment {frag}", HEAD),
        f" · pixel ({int(f['x'][frag])}, {int(f['y'][frag])}↑)",
    )
    out.add(
        f"draw {draw} {data.draw_name(draw)} · {tex.name}: "
        f"{tex.width}×{tex.height} {tex.format}, {tex.n_levels} levels"
    )
    for line in sampler_lines(s):
        out.add(f"  {line}")
    u, v = float(t["u"][i]), float(t["v"][i])
    d = [float(t[c][i]) for c in ("dudx", "dvdx", "dudy", "dvdy")]
    out.add(("uv = Σ p_k uv_k", EQ), " = ", (f"({_f(u)}, {_f(v)})", NUM), "  perspective-correct")
    out.add(
        ("∂uv/∂x", EQ),
        f" = ({_f(d[0], 5)}, {_f(d[1], 5)})  ",
        ("∂uv/∂y", EQ),
        f" = ({_f(d[2], 5)}, {_f(d[3], 5)})",
    )
    out.add(f"  differences in the fragment's 2×2 quad, {int(t['helpers'][i])} helper pixel(s)")
    _lod(t, i, tex.width, tex.height, s, out)
    _levels(t, i, tex.n_levels, s, out)
    probes = int(t["n_probes"][i])
    levels = [int(t["level_a"][i])]
    if int(t["level_b"][i]) != levels[0]:
        levels.append(int(t["level_b"][i]))
    rgba = [float(t[c][i]) for c in "rgba"]
    result = f"({', '.join(_f(c, 3) for c in rgba)})"
    if s.ewa and int(t["ewa_texels"][i]) > 0:
        _ellipse(t, i, tex, s, out)
        out.add(("texel = Σ w·τ / Σ w", EQ), " = ", (result, NUM))
        out.add(("colour = (Σ p_k c_k) · texel", EQ), "  (fragment shading; GL's MODULATE)")
        return
    for lv, name in zip(levels, "ab", strict=False):
        _taps(model, i, lv, name, out)
    if probes > 1:
        out.add(("texel = (1/N)·Σ_k sample(uv_k)", EQ), f"  over the N = {probes} probes")
        out.add("      = ", (result, NUM))
    elif len(levels) == 2:
        rule = "8-bit lerp, weight ⌊256·w⌋" if uses_eight_bit(tex, s) else "float"
        out.add(("texel = (1 − w)·c_a + w·c_b", EQ), f"  ({rule})")
        out.add("      = ", (result, NUM))
    else:
        out.add(("texel = c_a", EQ), " = ", (result, NUM))
    out.add(("colour = (Σ p_k c_k) · texel", EQ), "  (fragment shading; GL's MODULATE)")


def _lod(t: dict[str, np.ndarray], i: int, w: int, h: int, s: Sampler, out: Lines) -> None:
    """ρ, λ, anisotropy and λ' (R9)."""
    d = np.array([[float(t[c][i]) for c in ("dudx", "dvdx", "dudy", "dvdy")]])
    px2, py2 = (float(x[0]) for x in footprint(d, w, h, s.lod == "llvmpipe"))
    px, py = np.sqrt(px2), np.sqrt(py2)
    out.add(("ρ = max(√((∂u/∂x·W)² + (∂v/∂x·H)²), √((∂u/∂y·W)² + (∂v/∂y·H)²))", EQ))
    out.add(
        f"  = max(√({_sq(d[0, 0] * w)} + {_sq(d[0, 1] * h)}), "
        f"√({_sq(d[0, 2] * w)} + {_sq(d[0, 3] * h)}))   W {w}, H {h}"
    )
    out.add(f"  = max({_f(px, 3)}, {_f(py, 3)}) = ", (_f(float(t["rho"][i])), NUM), " texels/px")
    lam_raw = float(t["lam_raw"][i])
    n = int(t["n_probes"][i])
    if s.ewa:
        pmin2 = min(px2, py2)
        if s.lod == "llvmpipe":
            out.add(("λ = ½·fastlog2(P_min²)", EQ), f" = ½·fastlog2({_f(pmin2, 3)}) = ",
                    (_f(lam_raw), NUM))  # fmt: skip
        else:
            out.add(("λ = log2 P_min", EQ), f" = log2 {_f(float(np.sqrt(pmin2)), 3)} = ",
                    (_f(lam_raw), NUM))  # fmt: skip
        out.add(
            f"  EWA (llvmpipe): the minor axis picks the level; anisotropy "
            f"{s.max_anisotropy:g} only switches it on (no cap on P_max/P_min)"
        )
    elif s.max_anisotropy > 1.0:
        pmax, pmin, a = max(px, py), min(px, py), s.max_anisotropy
        along = (
            "1 probe: magnified"
            if bool(t["magnified"][i])
            else f"probes along ∂uv/∂{'x' if px2 >= py2 else 'y'}"
        )
        out.add(
            ("N = min(⌈P_max / P_min⌉, A)", EQ),
            f" = min(⌈{_f(pmax, 3)} / {_f(pmin, 3)}⌉, {a:g}) → ",
            (str(n), NUM),
            f" {along}",
        )
        if s.lod == "llvmpipe":
            m = max(pmin * pmin, pmax * pmax / (a * a))
            out.add(
                ("λ = ½·fastlog2(max(P_min², P_max²/A²))", EQ),
                f" = ½·fastlog2({_f(m, 3)}) = ",
                (_f(lam_raw), NUM),
            )
        else:
            out.add(
                ("λ = log2(P_max / N)", EQ),
                f" = log2({_f(pmax, 3)} / {n}) = ",
                (_f(lam_raw), NUM),
            )
    elif s.lod == "llvmpipe":
        exact = 0.5 * np.log2(max(px2, py2)) if max(px2, py2) > 0 else -np.inf
        out.add(
            ("λ = ½·fastlog2(ρ²)", EQ),
            f" = ½·fastlog2({_f(max(px2, py2), 3)}) = ",
            (_f(lam_raw), NUM),
            "  (llvmpipe)",
        )
        out.add(f"  exact log2 ρ = {_f(float(exact))}")
    else:
        out.add(("λ = log2 ρ", EQ), " = ", (_f(lam_raw), NUM))
    lam = float(t["lam"][i])
    kind = ("magnified", OK) if bool(t["magnified"][i]) else ("minified", OK)
    out.add(("λ' = clamp(λ + bias, min_lod, max_lod)", EQ))
    out.add(
        f"   = clamp({_f(lam_raw)} + {s.lod_bias:g}, {s.min_lod:g}, {s.max_lod:g}) = ",
        (_f(lam), NUM),
        " → ",
        kind,
    )


def _levels(t: dict[str, np.ndarray], i: int, n_levels: int, s: Sampler, out: Lines) -> None:
    """Which level(s) λ' selects (R10)."""
    lam = float(t["lam"][i])
    a, b, w = int(t["level_a"][i]), int(t["level_b"][i]), float(t["weight"][i])
    q = n_levels - 1
    if s.ewa:
        if not s.mipmapped and s.min_filter == s.mag_filter:
            rule = "d = 0 (llvmpipe computes no λ: no mipmaps, min = mag filter)"
        else:
            rule = "d = clamp(⌊λ'⌋, 0, q)"
        out.add((rule, EQ), f" = {a} (EWA: one level, min / mag filters unused; q = {q})")
    elif bool(t["magnified"][i]):
        out.add(("magnification (λ' ≤ 0)", EQ), f": mag_filter {s.mag_filter} on level 0")
    elif not s.mipmapped:
        out.add(("minification (λ' > 0)", EQ), f": min_filter {s.min_filter}, level 0 only")
    elif s.max_anisotropy > 1.0 and s.lod == "llvmpipe":
        out.add(("d = ⌊λ'⌋", EQ), f" = {a} (llvmpipe with anisotropy: one level, q = {q})")
    elif s.min_filter.endswith("mipmap_nearest"):
        out.add(("d = ⌈λ' + ½⌉ − 1", EQ), f" clamped to q = {q}: ", (f"level {a}", NUM))
    else:
        past = ", λ' past the chain: w = 0" if lam >= q else ""
        out.add(("d1 = ⌊λ'⌋, d2 = d1 + 1 (clamped to q), w = frac(λ')", EQ))
        out.add(f"   d1 = {a}, d2 = {b}, w = ", (_f(w), NUM), f" (q = {q}{past})")


def _ellipse(t: dict[str, np.ndarray], i: int, tex: Texture, s: Sampler, out: Lines) -> None:
    """llvmpipe's EWA filter on level_a with the recorded ellipse (``texture/ewa.py``)."""
    k = int(t["level_a"][i])
    lh, lw = tex.levels[k].shape[:2]
    sw, sh = tex.width / 2.0**k, tex.height / 2.0**k  # llvmpipe's level size W·2^−k
    d = [float(t[c][i]) for c in ("dudx", "dvdx", "dudy", "dvdy")]
    ux, vx, uy, vy = d[0] * sw, d[1] * sh, d[2] * sw, d[3] * sh
    a, b, c, f = (float(t[f"ewa_{n}"][i]) for n in "abcf")
    out.add((f"level {k} ({lw}×{lh}) · EWA, elliptical weighted average", HEAD), " (llvmpipe)")
    out.add(
        f"  (u_x, v_x) = ({_f(ux, 3)}, {_f(vx, 3)})  (u_y, v_y) = ({_f(uy, 3)}, {_f(vy, 3)})"
        f"  level-{k} texels/px"
    )
    out.add(("  A = v_x² + v_y² + 1", EQ), " = ", (_f(a, 3), NUM), "   ",
            ("B = −2·(u_x·v_x + u_y·v_y)", EQ), " = ", (_f(b, 3), NUM))  # fmt: skip
    out.add(("  C = u_x² + u_y² + 1", EQ), " = ", (_f(c, 3), NUM), "   ",
            ("F = A·C − B²/4", EQ), " = ", (_f(f, 3), NUM))  # fmt: skip
    x, y = float(t["u"][i]) * sw - 0.5, float(t["v"][i]) * sh - 0.5
    i_lo, j_lo, i_hi, j_hi = ewa_box(np.array([a, b, c, f]), x, y)
    out.add(
        f"  centre (u·W·2^−{k} − ½, v·H·2^−{k} − ½) = ({_f(x, 3)}, {_f(y, 3)}); box "
        f"i {i_lo}..{i_hi}, j {j_lo}..{j_hi} → wrapped ",
        (f"i {int(t['i0_a'][i])}..{int(t['i1_a'][i])}, j {int(t['j0_a'][i])}..{int(t['j1_a'][i])}",
         NUM),
    )  # fmt: skip
    out.add(
        ("  w = LUT[⌊1023·Q/F⌋] ≈ exp(−2·Q/F)", EQ),
        ", Q = A·U² + B·U·V + C·V² ≤ F, (U, V) = texel − centre",
    )
    out.add(
        "  ",
        (f"{int(t['ewa_texels'][i])} texels", NUM),
        " weighted, ",
        ("Σ w", EQ),
        " = ",
        (_f(float(t["ewa_sum_w"][i])), NUM),
        f" · each fetched NEAREST at (i/{lw}, j/{lh}), wrap {s.wrap_s} × {s.wrap_t}",
    )


def _tap(t: dict[str, np.ndarray], i: int, tex: Texture, s: Sampler) -> np.ndarray:
    """(2,) uv where the recorded taps were read (``texture_view.tap_uv``)."""
    uv = np.array([float(t["u"][i]), float(t["v"][i])])
    d = np.array([float(t[c][i]) for c in ("dudx", "dvdx", "dudy", "dvdy")])
    return tap_uv(uv, d, int(t["n_probes"][i]), tex, s)


def _taps(model: DebuggerModel, i: int, level: int, name: str, out: Lines) -> None:
    """Where level ``level`` (column suffix ``name``) was read: u·w − ½ → i0, wrap, α (R12)."""
    data = model.data
    t = data.tables["texture_samples"]
    mt = data.draw_texture(int(t["draw_id"][i]))
    assert mt is not None
    tex, s = mt.texture, mt.sampler
    lh, lw = tex.levels[level].shape[:2]
    i0, j0 = int(t[f"i0_{name}"][i]), int(t[f"j0_{name}"][i])
    i1, j1 = int(t[f"i1_{name}"][i]), int(t[f"j1_{name}"][i])
    linear = level_is_linear(s, bool(t["magnified"][i]))
    uv = _tap(t, i, tex, s)
    where = " (the centre probe's taps)" if int(t["n_probes"][i]) > 1 else ""
    out.add((f"level {level} ({lw}×{lh}) · {'LINEAR' if linear else 'NEAREST'}", HEAD), where)
    for axis, coord, n, lo, hi, wrap_mode, weight in (
        ("u", uv[0], lw, i0, i1, s.wrap_s, float(t[f"alpha_{name}"][i])),
        ("v", uv[1], lh, j0, j1, s.wrap_t, float(t[f"beta_{name}"][i])),
    ):
        x = coord * n - (0.5 if linear else 0.0)
        index = "i" if axis == "u" else "j"
        frac = "α" if axis == "u" else "β"
        size = "w" if axis == "u" else "h"
        if linear:
            out.add(
                f"  {axis}·{size} − ½ = {_f(x, 3)} → {index}0 = {int(np.floor(x))}, ",
                (f"{frac} = {_f(weight)}", NUM),
            )
            out.add(f"    wrap {WRAP_RULES[wrap_mode]} → ", (f"{index}0 {lo}, {index}1 {hi}", NUM))
        else:
            out.add(
                f"  {index} = ⌊{axis}·{size}⌋ = ⌊{_f(x, 3)}⌋; wrap {WRAP_RULES[wrap_mode]} → ",
                (f"{index} {lo}", NUM),
            )
    level_texels = tex.levels[level]
    cells = []
    for jj, ii, label in ((j0, i0, "τ00"), (j0, i1, "τ10"), (j1, i0, "τ01"), (j1, i1, "τ11")):
        if ii < 0 or jj < 0:
            cells.append(f"{label} border")
        else:
            cells.append(f"{label} {tuple(level_texels[jj, ii].tolist())}")
    for pair in (cells[:2], cells[2:]) if linear else (cells[:1],):
        out.add("  " + "  ".join(pair))
    if int(t["n_probes"][i]) <= 1:
        value, _ = filter_level(tex, level, uv[None, :], linear, s, uses_eight_bit(tex, s))
        scale = 255.0 if uses_eight_bit(tex, s) else 1.0
        c = value[0].astype(np.float64) / scale
        out.add(f"  c_{name} = ", (f"({', '.join(_f(x, 3) for x in c)})", NUM))
