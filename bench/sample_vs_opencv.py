#!/usr/bin/env python3
"""Sampling speed of `textura bench sample` against cv2.remap, measured in one run.

Uses the shared baseline scripts (../shared/bench) for the texture (make_texture) and the
coordinate maps (make_coords), adds the analytic screen derivatives of each map to make
textura's six-float records, then times both on the same texture and coordinates.

  python3 bench/sample_vs_opencv.py [--shared ../shared/bench] [--textura target/release/textura]

Run it with OPENBLAS_CORETYPE and OPENBLAS_L2_SIZE unset (see shared/bench/README.md).
"""
import argparse
import math
import os
import re
import subprocess
import sys

import numpy as np

ap = argparse.ArgumentParser()
here = os.path.dirname(os.path.abspath(__file__))
ap.add_argument("--shared", default=os.path.join(here, "..", "..", "shared", "bench"))
ap.add_argument("--textura", default=os.path.join(here, "..", "target", "release", "textura"))
ap.add_argument("--size", type=int, default=1024)
ap.add_argument("--samples", type=int, default=4194304)
ap.add_argument("--out", default="/tmp/textura-bench")
ap.add_argument("--threads", type=int, default=1)
args = ap.parse_args()

sys.path.insert(0, os.path.abspath(args.shared))
import common  # noqa: E402
import sample_bench as sb  # noqa: E402
import cv2  # noqa: E402

cv2.setNumThreads(args.threads)
os.makedirs(args.out, exist_ok=True)
n, m = args.size, args.samples
tex_path, tex = common.texture_png(args.out, n, 1)


def records(mapping):
    s, t = sb.make_coords(mapping, n, m, 1)
    step = {"rotate_zoom_in": sb.ZOOM_IN_STEP, "rotate_zoom_out": sb.ZOOM_OUT_STEP}.get(mapping, 0.0)
    th = math.radians(sb.ROT_DEG)
    k = step / n
    rec = np.empty(s.shape + (6,), dtype="<f4")
    rec[..., 0], rec[..., 1] = s, t
    rec[..., 2], rec[..., 3] = k * math.cos(th), k * math.sin(th)
    rec[..., 4], rec[..., 5] = -k * math.sin(th), k * math.cos(th)
    path = os.path.join(args.out, f"rec6_{mapping}_N{n}_M{m}.f32")
    rec.tofile(path)
    return path, s, t


def cv_rate(s, t):
    mx, my = sb.cv_maps(s, t, n)
    mx1, my1 = cv2.convertMaps(mx, my, cv2.CV_16SC2) if False else (mx, my)
    fn = lambda: cv2.remap(tex, mx1, my1, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
    r = common.bench(fn, warmup=2, reps=9)
    return s.size / r["median_s"] / 1e6


def textura_rate(path, min_filter, *extra):
    cmd = [args.textura, "bench", "sample", "--texture", tex_path, "--coords", path, "--wrap-s", "repeat",
           "--wrap-t", "repeat", "--mag-filter", "linear", "--min-filter", min_filter, "--threads", str(args.threads),
           *extra]
    out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout.strip().splitlines()
    return float(re.match(r"([0-9.]+) Msamples/s", out[-1]).group(1))


zin, s_in, t_in = records("rotate_zoom_in")
zout, _, _ = records("rotate_zoom_out")
# Interleaved, median of three rounds each (the machine is shared).
rounds = {k: [] for k in ("cv", "mag", "tri", "mag_rec", "tri_rec")}
for _ in range(3):
    rounds["cv"].append(cv_rate(s_in, t_in))
    rounds["mag"].append(textura_rate(zin, "linear"))
    rounds["tri"].append(textura_rate(zout, "linear_mipmap_linear"))
    rounds["mag_rec"].append(textura_rate(zin, "linear", "--per-record", "--output", "f32"))
    rounds["tri_rec"].append(textura_rate(zout, "linear_mipmap_linear", "--per-record", "--output", "f32"))
med = {k: sorted(v)[1] for k, v in rounds.items()}
cv = med["cv"]
print(f"cv2.remap INTER_LINEAR BORDER_WRAP, magnifying rotation: {cv:.1f} Msamples/s ({args.threads} thread)")
print("textura, records grouped into runs of shared derivatives, RGBA8 out (the default):")
print(f"  LINEAR/REPEAT, magnifying rotation:           {med['mag']:.1f} Msamples/s  ratio {med['mag'] / cv:.2f} (target >= 1.0)")
print(f"  LINEAR_MIPMAP_LINEAR, 3x-minifying rotation:  {med['tri']:.1f} Msamples/s  ratio {med['tri'] / cv:.2f} (target >= 0.5)")
print("textura --per-record --output f32 (one footprint per record in, four floats per sample out):")
print(f"  LINEAR/REPEAT, magnifying rotation:           {med['mag_rec']:.1f} Msamples/s  ratio {med['mag_rec'] / cv:.2f}")
print(f"  LINEAR_MIPMAP_LINEAR, 3x-minifying rotation:  {med['tri_rec']:.1f} Msamples/s  ratio {med['tri_rec'] / cv:.2f}")
