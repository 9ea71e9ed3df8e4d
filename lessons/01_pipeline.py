"""Lesson 01: the rendering pipeline, stage by stage (notes: "Rendering Pipeline").

One tiny scene, four triangles, each there for one reason:

    near      red, drawn first, nearer the camera
    far       green, drawn second, behind ``near`` where they overlap (the depth test fails)
    behind    behind the camera: all three corners are outside the near plane (rejected)
    backface  clockwise on screen: removed by back-face culling (state.cull = "back")

The lesson prints the work each stage did (the frame's counters), the journey of one vertex
through model -> world -> view -> clip -> NDC -> window, the z-buffer algorithm at one pixel
(its pixel history), draw order with and without the depth test, double buffering, and a
forward-versus-deferred cost model on a second scene with overdraw.

Run: ``python lessons/01_pipeline.py [--out DIR | --no-figures]`` (default folder
``./out/lesson_01``).
"""

from __future__ import annotations

import pathlib

import numpy as np

import rtgp_lab
from rtgp_lab.lesson import lesson_main
from rtgp_lab.pipeline.framebuffer import Framebuffer
from rtgp_lab.scene.model import State

WIDTH, HEIGHT = 160, 120
#: Image pixel (x from the left, y from the top) that both overlapping triangles cover.
PIXEL = (WIDTH // 2, HEIGHT // 2)
#: Numbers of lights in the forward-versus-deferred cost model.
LIGHT_COUNTS = (1, 2, 4, 8, 16)
#: Global vertex id followed through the spaces (the apex of ``near``, drawn first).
JOURNEY_VERTEX = 2

CAMERA = {
    "eye": [0.0, 0.0, 4.0],
    "target": [0.0, 0.0, 0.0],
    "up": [0.0, 1.0, 0.0],
    "fovy": 60.0,
    "aspect": WIDTH / HEIGHT,
    "near": 0.5,
    "far": 20.0,
}
UNIT_TRIANGLE = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]


def _triangle(name: str, rgb: list[float], positions=None, **transform) -> dict:
    return {
        "name": name,
        "positions": positions or UNIT_TRIANGLE,
        "colors": [[*rgb, 1.0]] * 3,
        "material": {"shading": "unlit"},
        **transform,
    }


MESHES = {
    # Rotated and moved, so that model, world and view coordinates all differ.
    "near": _triangle(
        "near", [0.9, 0.15, 0.1], rotate=[0.0, 0.0, 1.0, 15.0], translate=[-0.42, 0.07, 0.5]
    ),
    "far": _triangle("far", [0.1, 0.75, 0.2], scale=1.3, translate=[0.57, 0.21, -0.5]),
    "behind": _triangle("behind", [0.9, 0.9, 0.1], translate=[0.0, 0.0, 6.0]),
    "backface": _triangle(
        "backface",
        [0.8, 0.1, 0.8],
        positions=[[0.0, 0.0, 0.0], [0.0, 0.8, 0.0], [0.8, 0.0, 0.0]],
        translate=[-2.3, 0.9, 0.0],
    ),
}


def pipeline_scene(
    order: tuple[str, ...] = ("near", "far", "behind", "backface"), depth_test: str = "less"
) -> dict:
    """The lesson's scene as a dict, meshes drawn in ``order``."""
    return {
        "name": "lesson01",
        "camera": CAMERA,
        "mesh": [MESHES[name] for name in order],
        "state": {"cull": "back", "depth_test": depth_test, "clear_color": [0.15, 0.15, 0.18, 1.0]},
    }


def stack_scene(lights: int, back_to_front: bool = True) -> dict:
    """Four lit quads facing the camera, overlapping: every pixel is covered 1 to 4 times."""
    quads = []
    for k in range(4):
        cx, cy, z = -0.9 + 0.6 * k, -0.43 + 0.3 * k, -1.5 + 0.5 * k
        hw, hh = 1.2, 0.9
        quads.append(
            {
                "name": f"quad{k}",
                "positions": [
                    [cx - hw, cy - hh, z],
                    [cx + hw, cy - hh, z],
                    [cx + hw, cy + hh, z],
                    [cx - hw, cy + hh, z],
                ],
                "indices": [[0, 1, 2], [0, 2, 3]],
                "normals": [[0.0, 0.0, 1.0]] * 4,
                "material": {
                    "shading": "lambert",
                    "color": [0.3 + 0.2 * k, 0.8 - 0.15 * k, 0.5, 1.0],
                },
            }
        )
    if not back_to_front:
        quads.reverse()
    light = [
        {
            "kind": "directional",
            "direction": [np.cos(2 * np.pi * i / lights), np.sin(2 * np.pi * i / lights), -2.0],
            "intensity": 0.9 / lights,
        }
        for i in range(lights)
    ]
    return {
        "name": "stack",
        "camera": CAMERA,
        "mesh": quads,
        "light": light,
        "state": {"clear_color": [0.15, 0.15, 0.18, 1.0]},
    }


def _render(d: dict, trace: str = "counters") -> rtgp_lab.Frame:
    return rtgp_lab.render(rtgp_lab.load_scene(d), WIDTH, HEIGHT, trace=trace)


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x: .4f}" for x in v) + ")"


def stage_counters(frame: rtgp_lab.Frame) -> dict[str, float]:
    """Print the counters of each stage; returns them."""
    c = frame.counters
    print("1. The stages and the work they did (frame.counters)")
    rows = [
        ("vertex shading", "vertices_shaded", "vertices run through the vertex shader"),
        ("assembly", "triangles", "triangles assembled from the indices"),
        ("  trivial reject", "triangles_rejected", "all 3 corners outside one clip plane"),
        ("  clipping", "triangles_clipped", "triangles cut by a plane (lesson 06)"),
        ("setup", "triangles_culled", "back faces: snapped signed area < 0"),
        ("  rasterized", "triangles_rasterized", "triangles handed to traversal"),
        ("traversal", "fragments", "pixel centres covered (the fragments shaded)"),
        ("merge", "depth_pass", "fragments nearer than the z-buffer (written)"),
        ("  ", "depth_fail", "fragments behind the stored depth (discarded)"),
        ("  ", "pixels_covered", "pixels written at least once"),
        ("  ", "overdraw", "fragments_written / pixels_covered"),
    ]
    for stage, key, what in rows:
        value = c[key]
        shown = f"{value:.3f}" if isinstance(value, float) else f"{value}"
        print(f"   {stage:<16} {key:<21} = {shown:>7}   {what}")
    print(
        f"   depth complexity = fragments / pixels_covered = {c['fragments']} / "
        f"{c['pixels_covered']} = {c['fragments'] / c['pixels_covered']:.3f}\n"
        f"   (the overdraw counter counts only the fragments written)"
    )
    keys = (
        "vertices_shaded",
        "triangles",
        "triangles_rejected",
        "triangles_clipped",
        "triangles_culled",
        "triangles_rasterized",
        "fragments",
        "depth_pass",
        "depth_fail",
        "pixels_covered",
        "overdraw",
    )
    return {k: float(c[k]) for k in keys}


def vertex_journey(frame: rtgp_lab.Frame) -> dict[str, float]:
    """Print one vertex's coordinates in every space (from the trace)."""
    j = frame.trace.vertex_journey(JOURNEY_VERTEX)
    w = j["clip"][3]
    print(
        f"\n2. The journey of vertex {JOURNEY_VERTEX} (mesh {j['draw_id']}, local "
        f"{j['local_id']}), from frame.trace.vertex_journey"
    )
    print(f"   model  p_m                              = {_fmt(j['model'])}")
    print(f"   world  world_from_model · p_m           = {_fmt(j['world'])}")
    print(f"   view   view_from_world · world          = {_fmt(j['view'])}   (eye at 0, -z ahead)")
    print(f"   clip   clip_from_view · view            = {_fmt(j['clip'])}   (w = -z_view)")
    print(f"   NDC    clip.xyz / w (w = {w:.4f})        = {_fmt(j['ndc'])}")
    print(
        f"   window (W/2·x+W/2, H/2·y+H/2, z/2+1/2)  = {_fmt(j['window'])}   (y up)\n"
        f"   with W x H = {WIDTH} x {HEIGHT}"
    )
    out = {}
    for space, comps in (("clip", "xyzw"), ("ndc", "xyz"), ("window", "xyz")):
        for k, c in enumerate(comps):
            out[f"journey_{space}_{c}"] = float(j[space][k])
    return out


def z_buffer_pixel(frame: rtgp_lab.Frame) -> dict[str, float]:
    """Print the z-buffer algorithm at PIXEL from its pixel history."""
    x, y = PIXEL
    events = frame.trace.pixel_history(x, y)
    print(f"\n3. The z-buffer at pixel {PIXEL} (frame.trace.pixel_history)")
    print("   depth_test = less: pass if z < z_buffer, then z_buffer := z and colour := fragment")
    for k, e in enumerate(events):
        verdict = "PASS, written" if e.depth_pass else "FAIL, discarded"
        print(
            f"   fragment {k}: triangle {e.prim_id}: z = {e.depth:.6f}, z_buffer before = "
            f"{e.depth_before:.6f} -> {verdict}"
        )
        print(f"      colour {e.color_before[:3]} -> {e.color_after[:3]}")
    final = float(frame.depth[y, x])
    print(
        f"   z_buffer after = {final:.6f}, colour = {tuple(int(v) for v in frame.color[y, x, :3])}"
    )
    out: dict[str, float] = {"history_fragments": float(len(events)), "history_depth_after": final}
    for k, e in enumerate(events):
        out[f"history{k}_depth"] = e.depth
        out[f"history{k}_depth_before"] = e.depth_before
        out[f"history{k}_pass"] = float(e.depth_pass)
    return out


def draw_order() -> tuple[dict[str, float], dict[str, np.ndarray]]:
    """Render both draw orders with and without the depth test and count differing pixels."""
    print("\n4. Draw order versus the depth test (near, far) vs (far, near)")
    out, images = {}, {}
    for depth_test in ("less", "false"):
        a = _render(pipeline_scene(("near", "far"), depth_test)).color
        b = _render(pipeline_scene(("far", "near"), depth_test)).color
        differ = int((a != b).any(axis=2).sum())
        label = "with the depth test   " if depth_test == "less" else "without the depth test"
        print(f"   {label}: pixels that differ between the orders = {differ}")
        out[f"order_differ_{'depth' if depth_test == 'less' else 'nodepth'}"] = float(differ)
        images[depth_test] = np.concatenate([a, b], axis=1)
    print("   With the z-buffer the nearest fragment wins whatever the order; without it the")
    print("   last one drawn wins (the painter's algorithm needs back-to-front order).")
    return out, images


def double_buffering() -> dict[str, float]:
    """Show the swap on the pipeline's own Framebuffer: drawing goes to the back buffer."""
    fb = Framebuffer.cleared(4, 1, State(clear_color=(0.0, 0.0, 1.0, 1.0)), 24)
    fb.back[:] = (255, 0, 0, 255)  # "rendering" into the back buffer
    before = int((fb.front != 0).any(axis=1).sum())
    fb.swap()
    after = int((fb.front == (255, 0, 0, 255)).all(axis=1).sum())
    print("\n5. Double buffering: merge writes the BACK buffer; after the last fragment the frame")
    print("   is presented by a swap (Framebuffer.swap), so the viewer never sees a half-drawn")
    print("   frame. Frame.color is the front buffer after that swap.")
    print(
        f"   4-pixel framebuffer: drawn pixels visible before the swap = {before}, after = {after}"
    )
    return {"swap_visible_before": float(before), "swap_visible_after": float(after)}


def forward_deferred() -> tuple[dict[str, float], rtgp_lab.Frame]:
    """The cost model: lighting evaluations per frame, forward vs deferred."""
    frame = _render(stack_scene(4))
    ftb = _render(stack_scene(4, back_to_front=False)).counters
    c = frame.counters
    frags, covered = int(c["fragments"]), int(c["pixels_covered"])
    print("\n6. Forward vs deferred on four overlapping lit quads drawn back to front")
    print(
        f"   fragments = {frags}, pixels covered = {covered}, overdraw = fragments / pixels "
        f"= {c['overdraw']:.3f} (max {c['overdraw_max']})"
    )
    print("   forward : every fragment is lit, the depth test comes after the fragment shader:")
    print("             cost = fragments · lights = O(num_fragments · num_lights)")
    print("   deferred: the geometry pass writes the G-buffer unlit, the lighting pass lights")
    print("             each covered pixel once: cost = pixels · lights = O(resolution · lights)")
    print(
        f"   drawn front to back: depth_pass = {ftb['depth_pass']}, depth_fail = "
        f"{ftb['depth_fail']}\n   (an early depth test would then light only the passing ones)"
    )
    print(f"   {'lights':>6} {'forward':>9} {'deferred':>9} {'ratio':>6}")
    out = {
        "stack_fragments": float(frags),
        "stack_pixels": float(covered),
        "stack_overdraw": float(c["overdraw"]),
        "stack_front_to_back_depth_pass": float(ftb["depth_pass"]),
    }
    for n in LIGHT_COUNTS:
        fwd, dfr = frags * n, covered * n
        print(f"   {n:>6} {fwd:>9} {dfr:>9} {fwd / dfr:>6.3f}")
        out[f"forward_cost_{n}"] = float(fwd)
        out[f"deferred_cost_{n}"] = float(dfr)
    return out, frame


def _save_image(rgba: np.ndarray, path: pathlib.Path, zoom: int = 3) -> None:
    from PIL import Image

    img = Image.fromarray(np.ascontiguousarray(rgba[..., :3]))
    img.resize((img.width * zoom, img.height * zoom), Image.Resampling.NEAREST).save(path)


def write_figures(
    out: pathlib.Path, frame: rtgp_lab.Frame, orders: dict[str, np.ndarray], stack: rtgp_lab.Frame
) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    marked = frame.color.copy()
    x, y = PIXEL
    marked[y, x, :3] = 255  # the pixel whose history is printed
    _save_image(marked, out / "scene.png")
    _save_image(orders["less"], out / "order_depth_test.png")
    _save_image(orders["false"], out / "order_no_depth_test.png")

    fig, axes = plt.subplots(1, 2, figsize=(10, 3.6))
    d = frame.depth.astype(np.float64)
    axes[0].imshow(np.where(d < 1.0, d, np.nan), cmap="viridis")
    axes[0].set_title("depth buffer (window z; clear = 1 left blank)")
    im = axes[1].imshow(stack.overdraw, cmap="magma", vmin=0)
    axes[1].set_title("stack scene: fragments written per pixel")
    fig.colorbar(im, ax=axes[1])
    fig.tight_layout()
    fig.savefig(out / "buffers.png", dpi=90)
    plt.close(fig)

    c = stack.counters
    fig, ax = plt.subplots(figsize=(5, 3.5))
    n = np.array(LIGHT_COUNTS)
    ax.plot(n, c["fragments"] * n, "o-", label="forward: fragments · lights")
    ax.plot(n, c["pixels_covered"] * n, "s-", label="deferred: pixels · lights")
    ax.set_xlabel("lights")
    ax.set_ylabel("lighting evaluations per frame")
    ax.set_title("forward vs deferred (stack scene)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(out / "forward_deferred.png", dpi=90)
    plt.close(fig)
    print(f"\nfigures written to {out}")


def run(out: pathlib.Path | None) -> dict[str, float]:
    """Run the lesson, print its figures, write the PNGs to ``out`` (None: no files)."""
    frame = _render(pipeline_scene(), trace="fragments")
    figures = stage_counters(frame)
    figures.update(vertex_journey(frame))
    figures.update(z_buffer_pixel(frame))
    order_figures, orders = draw_order()
    figures.update(order_figures)
    figures.update(double_buffering())
    cost, stack = forward_deferred()
    figures.update(cost)
    if out is not None:
        write_figures(out, frame, orders, stack)
    return figures


def main(argv: list[str] | None = None) -> int:
    return lesson_main("01", __doc__, run, argv)


if __name__ == "__main__":
    raise SystemExit(main())
