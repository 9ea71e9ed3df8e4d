"""Post effects: what a post pass's full-screen quad computes at each pixel (its colour
replaces the quad's; pipeline/passes.py draws the quad).

    inputs    c = C[y, x] / 255, the input's colour texel at the fragment's pixel (x, y
              window, y up: texelFetch, no filtering), and z = Z[y, x] its window depth
    distance  (x_v, y_v, z_v, w_v) = view_from_clip · (0, 0, 2z − 1, 1),  d = −z_v / w_v:
              the eye-space depth the window depth encodes (for a perspective z is affine
              in 1/d, not in d: most of [0, 1] is spent near the near plane)
    fog       f = exp(−ρ·d) (GL_EXP fog), rgb = f·c.rgb + (1 − f)·fog_color, alpha = c.a;
              the cleared background (z = 1) is at the far plane
    ssao      f = 1 − AO[y, x], rgb = f·c.rgb, alpha = c.a: AO the screen-space ambient
              occlusion (gi/ao.py's ssao, its blur included) of a gbuffer pass drawn from
              the same camera at the same size, from its window depth and its normals
              turned to view space and normalized, n_v = normalize(R·n) (R the view
              matrix's 3 × 3: a rigid view); pixels the G-buffer holds no BRDF draw of
              count as background (depth 1: they neither receive nor cast occlusion)

Shapes: F fragments; C (H, W, 4) uint8 and Z (H, W, 4) float32 texels, row 0 at y = 0.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.gi.ao import SsaoSettings, ssao
from rtgp_lab.pipeline.deferred import GBuffer
from rtgp_lab.pipeline.shadow import ShadowSamples
from rtgp_lab.scene.model import Camera, MaterialPost

#: Columns of the ``post`` trace table after frag_id, draw_id and helpers.
POST_COLUMNS = ("in_r", "in_g", "in_b", "in_a", "depth", "distance", "factor")


def eye_distance(z: np.ndarray, view_from_clip: np.ndarray) -> np.ndarray:
    """(F,) d = −z_v / w_v of window depths z (module docstring)."""
    m = np.asarray(view_from_clip, dtype=np.float64)
    ndc = 2.0 * np.asarray(z, dtype=np.float64) - 1.0
    z_v = m[2, 2] * ndc + m[2, 3]
    w_v = m[3, 2] * ndc + m[3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        return -z_v / w_v


def fog(c: np.ndarray, d: np.ndarray, fog_color, density: float) -> tuple[np.ndarray, np.ndarray]:
    """(F, 4) the fogged colours of colours c (F, 4) at distances d, and (F,) f."""
    f = np.exp(-density * np.maximum(d, 0.0))
    out = c.copy()
    out[:, :3] = f[:, None] * c[:, :3] + (1.0 - f[:, None]) * np.asarray(fog_color, np.float64)
    return out, f


def gbuffer_occlusion(g: GBuffer, height: int, camera: Camera, radius: float,
                      samples: int) -> np.ndarray:  # fmt: skip
    """(H, W) ``ssao``'s AO of G-buffer ``g``, rows y up (module docstring)."""
    depth = np.ones((height, g.width))
    normal = np.zeros((height, g.width, 3))
    n = g.normal @ np.asarray(camera.view_from_world, np.float64)[:3, :3].T
    depth[g.y, g.x] = g.depth
    normal[g.y, g.x] = n / np.linalg.norm(n, axis=1, keepdims=True)
    settings = SsaoSettings(samples=samples, radius=radius)
    return ssao(depth, normal, camera.clip_from_view, settings).occlusion


#: What the effect read and computed per fragment: the ``post`` table's rows (columns by
#: name, as a shadow lookup's record holds the ``shadow`` table's).
PostSamples = ShadowSamples


def post_run(post: MaterialPost, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, PostSamples]:
    """(F, 4) float64 the effect's colour at window pixels (x, y), and its record."""
    c8 = post.color.texture.levels[0][y, x]
    c = c8.astype(np.float64) / 255.0
    z = post.depth.texture.levels[0][y, x, 0].astype(np.float64)
    d = eye_distance(z, post.view_from_clip)
    if post.effect == "ssao":
        assert post.occlusion is not None
        f = 1.0 - post.occlusion.texture.levels[0][y, x, 0].astype(np.float64)
        out = c.copy()
        out[:, :3] *= f[:, None]
    else:
        out, f = fog(c, d, post.fog_color, post.density)
    cols = {f"in_{k}": c[:, i] for i, k in enumerate("rgba")}
    return out, PostSamples({**cols, "depth": z, "distance": d, "factor": f})
