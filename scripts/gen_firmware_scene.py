#!/usr/bin/env python3
"""Writes examples/firmware-m4/src/scene.rs: the scene the firmware embeds.

A phone-like camera (640x480, fx = fy = 520 px, mild Brown-Conrady distortion) looks at 60
points in a 1 m box 4 m away; pixels carry 0.5 px Gaussian noise and 18 of the 60 (30 %) are
replaced by uniform pixels (outliers). Python's own generator with a fixed seed: the file is
reproducible and needs no numpy.
"""
import math
import pathlib
import random
import struct

rng = random.Random(20261213)
W, H, F, CX, CY = 640, 480, 520.0, 320.0, 240.0
K1, K2, P1, P2 = -0.08, 0.02, 0.0005, -0.0003
N, N_OUT, NOISE = 60, 18, 0.5

# camera_from_world: rotation vector and translation.
RVEC = (0.25, -0.4, 0.1)
T = (0.12, -0.08, 4.0)


def rodrigues(r):
    th = math.sqrt(sum(x * x for x in r))
    k = [x / th for x in r]
    c, s = math.cos(th), math.sin(th)
    kx, ky, kz = k
    return [
        [c + kx * kx * (1 - c), kx * ky * (1 - c) - kz * s, kx * kz * (1 - c) + ky * s],
        [ky * kx * (1 - c) + kz * s, c + ky * ky * (1 - c), ky * kz * (1 - c) - kx * s],
        [kz * kx * (1 - c) - ky * s, kz * ky * (1 - c) + kx * s, c + kz * kz * (1 - c)],
    ]


R = rodrigues(RVEC)
world, pixels = [], []
while len(world) < N:
    p = [rng.uniform(-0.5, 0.5) for _ in range(3)]
    c = [sum(R[i][j] * p[j] for j in range(3)) + T[i] for i in range(3)]
    x, y = c[0] / c[2], c[1] / c[2]
    r2 = x * x + y * y
    radial = 1 + K1 * r2 + K2 * r2 * r2
    xd = x * radial + 2 * P1 * x * y + P2 * (r2 + 2 * x * x)
    yd = y * radial + P1 * (r2 + 2 * y * y) + 2 * P2 * x * y
    u, v = F * xd + CX + rng.gauss(0, NOISE), F * yd + CY + rng.gauss(0, NOISE)
    if 0 <= u < W and 0 <= v < H:
        world.append(p)
        pixels.append([u, v])
outliers = sorted(rng.sample(range(N), N_OUT))
for i in outliers:
    pixels[i] = [rng.uniform(0, W), rng.uniform(0, H)]


def f(x):
    """The shortest decimal that reads back as the same f32 (clippy: no excess precision)."""
    f32 = struct.unpack("f", struct.pack("f", x))[0]
    for digits in range(1, 10):
        s = f"{f32:.{digits}g}"
        if struct.unpack("f", struct.pack("f", float(s)))[0] == f32:
            return s if ("." in s or "e" in s) else s + ".0"
    return repr(f32)


out = pathlib.Path(__file__).resolve().parent.parent / "examples/firmware-m4/src/scene.rs"
lines = [
    "//! The embedded scene (written by scripts/gen_firmware_scene.py; do not edit).",
    "//!",
    f"//! {W}x{H} camera, fx = fy = {F} px, Brown-Conrady k1 {K1} k2 {K2} p1 {P1} p2 {P2};",
    f"//! {N} points in a 1 m box at 4 m, {NOISE} px noise, {N_OUT} outliers ({100 * N_OUT // N} %).",
    "",
    "/// Image size, pixels.",
    f"pub const SIZE: (u32, u32) = ({W}, {H});",
    "/// fx, fy, cx, cy in pixels.",
    f"pub const INTRINSICS: [f32; 4] = [{f(F)}, {f(F)}, {f(CX)}, {f(CY)}];",
    "/// Brown-Conrady k1, k2, p1, p2, k3.",
    f"pub const DISTORTION: [f32; 5] = [{f(K1)}, {f(K2)}, {f(P1)}, {f(P2)}, 0.0];",
    "/// The true `camera_from_world`: rotation vector (rad) and translation (m).",
    f"pub const TRUE_ROTATION_VECTOR: [f32; 3] = [{', '.join(f(x) for x in RVEC)}];",
    "/// See [`TRUE_ROTATION_VECTOR`].",
    f"pub const TRUE_TRANSLATION: [f32; 3] = [{', '.join(f(x) for x in T)}];",
    "/// Indices of the outliers (uniform pixels).",
    f"pub const OUTLIERS: [usize; {N_OUT}] = [{', '.join(str(i) for i in outliers)}];",
    "/// World points, metres.",
    f"pub const WORLD: [[f32; 3]; {N}] = [",
    *[f"    [{', '.join(f(x) for x in p)}]," for p in world],
    "];",
    "/// Observed pixels (noisy; the outliers replaced).",
    f"pub const PIXELS: [[f32; 2]; {N}] = [",
    *[f"    [{', '.join(f(x) for x in p)}]," for p in pixels],
    "];",
    "",
]
out.write_text("\n".join(lines))
print(f"wrote {out}")
