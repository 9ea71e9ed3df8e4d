"""The BRDFs of ``shading/brdf.py`` and the lights of ``shading/lights.py`` in GLSL: the
reference's twin of ``pipeline/lighting.py``, evaluated in float32 by llvmpipe.

``brdf_lit(N, X, rho)`` is the colour of pipeline/lighting.py's docstring without the
emission and ambient terms. A draw's BRDF travels as its parameter row (``brdf.P_*``
columns; ``brdf_rgb`` holds the RGB columns f0, η, κ and k_s per channel), the lights as
arrays; area lights' sample points (``shading.lights.sample_points``, float64 sent as
float32) share one array of at most MAX_GL_SAMPLES.
"""

from __future__ import annotations

import numpy as np

from rtgp_lab.scene.model import MAX_LIGHTS, Material, Scene
from rtgp_lab.shading.brdf import (
    P_ALBEDO,
    P_ALPHA_X,
    P_ALPHA_Y,
    P_D,
    P_ETA,
    P_EXPONENT,
    P_EXPONENT2,
    P_F,
    P_F0,
    P_G,
    P_KAPPA,
    P_METALLIC,
    P_MODEL,
    P_SPECULAR,
    P_VARIANT,
)
from rtgp_lab.shading.lights import sample_points, unit
from rtgp_lab.shading.material import material_brdf

#: Area light samples a frame may send.
MAX_GL_SAMPLES = 512
#: Light kind codes of the GLSL.
GL_LIGHT_CODES = {"directional": 0, "point": 1, "spot": 2, "rect": 3, "sphere": 4,
                  "hemisphere": 5}  # fmt: skip

BRDF_GLSL = (
    f"""
const int MAX_BLIGHTS = {MAX_LIGHTS};
const int MAX_GL_SAMPLES = {MAX_GL_SAMPLES};
const int P_MODEL = {P_MODEL}, P_ALBEDO = {P_ALBEDO}, P_SPECULAR = {P_SPECULAR},
    P_EXPONENT = {P_EXPONENT}, P_EXPONENT2 = {P_EXPONENT2}, P_VARIANT = {P_VARIANT},
    P_ALPHA_X = {P_ALPHA_X}, P_ALPHA_Y = {P_ALPHA_Y}, P_D = {P_D}, P_G = {P_G},
    P_F = {P_F}, P_F0 = {P_F0}, P_ETA = {P_ETA}, P_KAPPA = {P_KAPPA},
    P_METALLIC = {P_METALLIC};
"""
    + """
const float PI = 3.14159265358979;
#ifndef SHADOW_OF
#define SHADOW_OF(i) 1.0  // light i's shadow-map visibility (reference/gl_shadow.py)
#endif
uniform float brdf_row[15];
uniform vec4 brdf_rgb[3];   // per channel: f0, eta, kappa, specular
uniform vec3 emission;
uniform int n_blights;
uniform int bl_kind[MAX_BLIGHTS];
uniform vec3 bl_vector[MAX_BLIGHTS];
uniform vec3 bl_axis[MAX_BLIGHTS];
uniform vec3 bl_intensity[MAX_BLIGHTS];
uniform vec3 bl_att[MAX_BLIGHTS];
uniform vec2 bl_cone[MAX_BLIGHTS];      // cos outer, cos inner
uniform float bl_radius[MAX_BLIGHTS];
uniform vec3 bl_ground[MAX_BLIGHTS];
uniform int bl_first[MAX_BLIGHTS];
uniform int bl_count[MAX_BLIGHTS];
uniform vec3 bl_samples[MAX_GL_SAMPLES];

float erf_approx(float x) {  // Abramowitz-Stegun 7.1.26, |error| < 1.5e-7
    float s = sign(x);
    x = abs(x);
    float t = 1.0 / (1.0 + 0.3275911 * x);
    float y = 1.0 - (((((1.061405429 * t - 1.453152027) * t) + 1.421413741) * t
                      - 0.284496736) * t + 0.254829592) * t * exp(-x * x);
    return s * y;
}

float schlick(float f0, float c) {
    float m = 1.0 - clamp(c, 0.0, 1.0);
    float m2 = m * m;
    return f0 + (1.0 - f0) * m2 * m2 * m;
}

float fresnel(int code, float f0, float eta, float kappa, float c) {
    if (code == 0) return schlick(f0, c);
    c = clamp(c, 0.0, 1.0);
    float c2 = c * c;
    if (code == 1) {
        float g2 = eta * eta - 1.0 + c2;
        if (g2 < 0.0) return 1.0;
        float g = sqrt(g2);
        float a = (g - c) / (g + c);
        float bb = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
        return 0.5 * a * a * (1.0 + bb * bb);
    }
    float s2 = 1.0 - c2;
    float t = eta * eta - kappa * kappa - s2;
    float ab2 = sqrt(t * t + 4.0 * eta * eta * kappa * kappa);
    float a = sqrt(max(0.5 * (ab2 + t), 0.0));
    float rs = (ab2 - 2.0 * a * c + c2) / (ab2 + 2.0 * a * c + c2);
    float rp = rs * (c2 * ab2 - 2.0 * a * c * s2 + s2 * s2)
                  / (c2 * ab2 + 2.0 * a * c * s2 + s2 * s2);
    return 0.5 * (rs + rp);
}

float ndf(int d, float ax, float ay, vec3 h) {
    if (h.z <= 0.0) return 0.0;
    if (d == 0) {
        float s = h.x * h.x / (ax * ax) + h.y * h.y / (ay * ay) + h.z * h.z;
        return 1.0 / (PI * ax * ay * s * s);
    }
    float hz2 = h.z * h.z;
    return exp(-(h.x * h.x / (ax * ax) + h.y * h.y / (ay * ay)) / hz2) / (PI * ax * ay * hz2 * hz2);
}

float smith_lambda(int d, float ax, float ay, vec3 w) {
    float r = sqrt(ax * ax * w.x * w.x + ay * ay * w.y * w.y);
    if (r == 0.0) return 0.0;
    float a = w.z / r;
    if (d == 0) return 0.5 * (-1.0 + sqrt(1.0 + 1.0 / (a * a)));
    return 0.5 * (erf_approx(a) - 1.0) + exp(-a * a) / (2.0 * a * sqrt(PI));
}

float smith_g1(int d, float ax, float ay, vec3 w) {
    if (w.z <= 0.0) return 0.0;
    return 1.0 / (1.0 + smith_lambda(d, ax, ay, w));
}

float shadowing(int g, int d, float ax, float ay, vec3 l, vec3 v, float hz, float vh) {
    if (g == 0) return 1.0 / (1.0 + smith_lambda(d, ax, ay, l) + smith_lambda(d, ax, ay, v));
    if (g == 1) return smith_g1(d, ax, ay, l) * smith_g1(d, ax, ay, v);
    if (g == 2) return min(1.0, min(2.0 * hz * v.z / vh, 2.0 * hz * l.z / vh));
    float k = pow(sqrt(sqrt(ax * ay)) + 1.0, 2.0) / 8.0;
    return l.z / (l.z * (1.0 - k) + k) * (v.z / (v.z * (1.0 - k) + k));
}

// f(l, v) of one channel (terms_one of shading/brdf.py); rho the channel's albedo.
float brdf_f(int ch, vec3 l, vec3 v, float rho) {
    if (l.z <= 0.0 || v.z <= 0.0) return 0.0;
    int model = int(brdf_row[P_MODEL]);
    float ks = brdf_rgb[ch].w;
    float s = brdf_row[P_EXPONENT];
    bool normalized = brdf_row[P_VARIANT] != 0.0;
    if (model == 0) return rho / PI;
    if (model == 1) {
        float rv = max(2.0 * l.z * v.z - dot(l, v), 0.0);
        float lobe = pow(rv, s) * (normalized ? (s + 2.0) / (2.0 * PI) : 1.0);
        return rho / PI + ks * lobe;
    }
    vec3 h = normalize(l + v);
    float vh = dot(v, h);
    if (model == 2) {
        float lobe = pow(h.z, s) * (normalized ? (s + 8.0) / (8.0 * PI) : 1.0);
        return rho / PI + ks * lobe;
    }
    float ax = brdf_row[P_ALPHA_X];
    float ay = brdf_row[P_ALPHA_Y];
    if (model == 3) {
        float m = brdf_row[P_METALLIC];
        int d = int(brdf_row[P_D]);
        float dist = ndf(d, ax, ay, h);
        float g = shadowing(int(brdf_row[P_G]), d, ax, ay, l, v, h.z, vh);
        float f = (1.0 - m) * fresnel(int(brdf_row[P_F]), brdf_rgb[ch].x, brdf_rgb[ch].y,
                                      brdf_rgb[ch].z, vh) + m * schlick(rho, vh);
        return rho * (1.0 - m) / PI + dist * f * g / (4.0 * l.z * v.z);
    }
    if (model == 4) {
        float lobe = exp(-(h.x * h.x / (ax * ax) + h.y * h.y / (ay * ay)) / (h.z * h.z));
        int variant = int(brdf_row[P_VARIANT]);
        if (variant == 0) {
            lobe /= 4.0 * PI * ax * ay * sqrt(l.z * v.z);
        } else if (variant == 1) {
            lobe /= 4.0 * PI * ax * ay * l.z * v.z;
        } else {
            vec3 sv = l + v;
            lobe *= dot(sv, sv) / (PI * ax * ay * pow(sv.z, 4.0));
        }
        return rho / PI + ks * lobe;
    }
    if (model == 5) {
        float sigma2 = s * s;
        float a = 1.0 - 0.5 * sigma2 / (sigma2 + 0.33);
        float bb = 0.45 * sigma2 / (sigma2 + 0.09);
        return rho / PI * (a + bb * max(0.0, l.x * v.x + l.y * v.y) / max(l.z, v.z));
    }
    if (model == 6) return rho * (s + 1.0) / (2.0 * PI) * pow(l.z * v.z, s - 1.0);
    float nu = s;
    float nv = brdf_row[P_EXPONENT2];
    float sin2 = h.x * h.x + h.y * h.y;
    float e = sin2 > 0.0 ? (nu * h.x * h.x + nv * h.y * h.y) / sin2 : nu;
    float dist = sqrt((nu + 1.0) * (nv + 1.0)) / (2.0 * PI) * pow(h.z, e);
    float f0 = brdf_rgb[ch].x;
    float f = schlick(f0, vh);
    float g = l.z * v.z / (vh * max(l.z, v.z));
    float ql = 1.0 - 0.5 * l.z;
    float qv = 1.0 - 0.5 * v.z;
    float diffuse = 28.0 * rho / (23.0 * PI) * (1.0 - f0)
                    * (1.0 - ql * ql * ql * ql * ql) * (1.0 - qv * qv * qv * qv * qv);
    return diffuse + ks * dist * f * g / (4.0 * l.z * v.z);
}

vec3 brdf_rgb_f(vec3 l, vec3 v, vec3 rho) {
    return vec3(brdf_f(0, l, v, rho.r), brdf_f(1, l, v, rho.g), brdf_f(2, l, v, rho.b));
}

// Σ over lights and their samples of π·I·a·f(l, v)·max(n·l, 0), and the hemispheres' ρ·H(n).
vec3 brdf_lit(vec3 N, vec3 X, vec3 rho) {
    vec3 V = normalize(eye - X);
    vec3 a_axis = abs(N.y) > 0.999 ? vec3(1.0, 0.0, 0.0) : vec3(0.0, 1.0, 0.0);
    vec3 T = normalize(a_axis - dot(a_axis, N) * N);
    vec3 B = cross(N, T);
    vec3 v_local = vec3(dot(V, T), dot(V, B), dot(V, N));
    vec3 total = vec3(0.0);
    for (int i = 0; i < n_blights; ++i) {
        int kind = bl_kind[i];
        if (kind == 5) {
            float t = 0.5 * (1.0 + dot(N, normalize(bl_vector[i])));
            total += rho * bl_intensity[i].x * (bl_ground[i] + t * (bl_axis[i] - bl_ground[i]));
            continue;
        }
        int count = kind >= 3 ? bl_count[i] : 1;
        for (int k = 0; k < count; ++k) {
            vec3 L;
            float a;
            if (kind == 0) {
                L = normalize(-bl_vector[i]);
                a = 1.0;
            } else {
                vec3 P = kind >= 3 ? bl_samples[bl_first[i] + k] : bl_vector[i];
                vec3 d = P - X;
                float dist = length(d);
                L = d / dist;
                if (kind >= 3) {
                    vec3 emitter = kind == 4 ? (P - bl_vector[i]) / bl_radius[i] : bl_axis[i];
                    float gain = kind == 4 ? 4.0 : 1.0;
                    a = gain * max(-dot(L, emitter), 0.0) / (float(count) * dist * dist);
                } else {
                    vec3 c = bl_att[i];
                    a = 1.0 / (c.x + c.y * dist + c.z * dist * dist);
                    if (kind == 2) {
                        float e0 = bl_cone[i].x;
                        float e1 = bl_cone[i].y;
                        float x = -dot(L, bl_axis[i]);
                        a *= e1 > e0 ? smoothstep(e0, e1, x) : (x >= e0 ? 1.0 : 0.0);
                    }
                }
            }
            vec3 l_local = vec3(dot(L, T), dot(L, B), dot(L, N));
            total += PI * bl_intensity[i] * (a * SHADOW_OF(i) * max(dot(N, L), 0.0))
                     * brdf_rgb_f(l_local, v_local, rho);
        }
    }
    return total;
}
"""
)


def brdf_light_uniforms(scene: Scene) -> dict[str, np.ndarray | np.generic]:
    """The light uniforms of ``BRDF_GLSL``.

    Raises:
        ValueError: more area light samples than MAX_GL_SAMPLES.
    """
    n = MAX_LIGHTS
    kind = np.zeros(n, np.int32)
    vector, axis, intensity = (np.zeros((n, 3), np.float32) for _ in range(3))
    att, ground = np.zeros((n, 3), np.float32), np.zeros((n, 3), np.float32)
    cone, radius = np.zeros((n, 2), np.float32), np.zeros(n, np.float32)
    first, count = np.zeros(n, np.int32), np.zeros(n, np.int32)
    samples: list[np.ndarray] = []
    used = 0
    for i, light in enumerate(scene.lights):
        kind[i] = GL_LIGHT_CODES[light.shape if light.kind == "area" else light.kind]
        vector[i] = light.vector
        axis[i] = unit(light.direction)
        intensity[i] = np.asarray(light.color, dtype=np.float64) * light.intensity
        att[i] = light.attenuation
        cone[i] = np.cos(np.radians([light.outer, light.inner]))
        radius[i] = light.radius
        if light.kind == "hemisphere":
            axis[i] = light.color  # the sky colour; I = intensity
            intensity[i] = light.intensity
            ground[i] = light.ground
        if light.kind == "area":
            points = sample_points(light)
            first[i], count[i] = used, len(points)
            samples.append(points)
            used += len(points)
    if used > MAX_GL_SAMPLES:
        raise ValueError(f"render_gl: at most {MAX_GL_SAMPLES} area light samples in a frame, "
                         f"the scene has {used}")  # fmt: skip
    packed = np.zeros((MAX_GL_SAMPLES, 3), np.float32)
    if samples:
        packed[:used] = np.concatenate(samples)
    return {
        "n_blights": np.int32(len(scene.lights)),
        "bl_kind": kind,
        "bl_vector": vector,
        "bl_axis": axis,
        "bl_intensity": intensity,
        "bl_att": att,
        "bl_cone": cone,
        "bl_radius": radius,
        "bl_ground": ground,
        "bl_first": first,
        "bl_count": count,
        "bl_samples": packed,
    }


def brdf_uniforms(material: Material, mode: str) -> dict[str, np.ndarray | np.generic]:
    """The per-draw uniforms of ``BRDF_GLSL``: the BRDF's parameter row (channel 0's) and
    the per-channel f0, η, κ, k_s."""
    rows = material_brdf(material, mode).rows
    rows3 = np.repeat(rows, 3, axis=0) if len(rows) == 1 else rows
    rgb = rows3[:, [P_F0, P_ETA, P_KAPPA, P_SPECULAR]]
    return {
        "brdf_row": rows3[0].astype(np.float32),
        "brdf_rgb": rgb.astype(np.float32),
        "emission": np.asarray(material.emission, dtype=np.float32),
    }
