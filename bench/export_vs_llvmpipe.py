#!/usr/bin/env python3
"""Every scene in scenes/ rendered by textura and by Mesa's llvmpipe, side by side.

Each scene is exported with `textura export-gl` (at its own size and at 1024 x 1024), compiled
against OSMesa and run with LP_NUM_THREADS=2 (no stencil buffer), interleaved over several
rounds with `textura bench render --threads 2` (clear + draw + finish, median of the frames;
each timing at least --frames frames, and as many as fill --min-ms milliseconds for small
scenes, the same count for both, found by a probe run of textura's); the printed ratio is
textura's median over llvmpipe's (below 1: textura is faster). PSNR
compares textura's PNG with the program's PPM at the scene's own size. Scenes fixed-function GL
cannot express are listed with the reason export-gl gives.

    sudo apt-get install libosmesa6-dev
    python3 bench/export_vs_llvmpipe.py [--rounds 3] [--frames 10] [--min-ms 60] [--only REGEX] [--markdown]

Needs numpy and Pillow (pip install numpy pillow) for the PSNR.
"""

import argparse
import glob
import math
import os
import re
import statistics
import subprocess
import sys
import tempfile

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
TEXTURA = os.environ.get("TEXTURA", os.path.join(ROOT, "target", "release", "textura"))


def run(cmd, env=None):
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    return p.returncode, p.stdout, p.stderr


def ms(out):
    last = out.strip().splitlines()[-1]
    return float(last.split()[0])


def psnr(a, b):
    x = np.asarray(Image.open(a).convert("RGB"), dtype=np.float64)
    y = np.asarray(Image.open(b).convert("RGB"), dtype=np.float64)
    if x.shape != y.shape:
        return float("nan")
    m = ((x - y) ** 2).mean()
    return float("inf") if m == 0 else 10 * math.log10(255.0**2 / m)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rounds", type=int, default=3)
    ap.add_argument("--frames", type=int, default=10, help="frames per timing, at least")
    ap.add_argument(
        "--min-ms",
        type=float,
        default=60.0,
        help="more frames per timing (the same for both) where --frames would take less than this",
    )
    ap.add_argument("--only", default="", help="a regular expression the scene's name must contain a match of")
    ap.add_argument("--markdown", action="store_true")
    args = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="textura_gl_")
    env = dict(os.environ, LP_NUM_THREADS="2", GALLIUM_DRIVER="llvmpipe")
    scenes = sorted(
        s
        for s in glob.glob(os.path.join(ROOT, "scenes", "*.toml"))
        if os.path.basename(s) != "gallery.toml" and re.search(args.only, os.path.basename(s)[:-5])
    )
    rows, skipped = [], []
    for scene in scenes:
        name = os.path.basename(scene)[:-5]
        for size in (None, 1024):
            sets = [] if size is None else ["--set", f"output.width={size}", "--set", f"output.height={size}"]
            c = os.path.join(tmp, f"{name}_{size}.c")
            exe = c[:-2]
            code, out, err = run([TEXTURA, "export-gl", scene, "-o", c] + sets)
            if code != 0:
                if size is None:
                    why = err.strip().splitlines()[-1] if err.strip() else "?"
                    skipped.append((name, why.split("cannot export to GL: ")[-1]))
                break
            code, _, err = run(["cc", "-O2", c, "-o", exe, "-lOSMesa", "-lGL"])
            if code != 0:
                skipped.append((name, "cc: " + err.strip().splitlines()[-1]))
                break
            t_ms, m_ms = [], []
            # A probe run sets the frame count: a median of ten frames of a fifth of a
            # millisecond is mostly noise, so small scenes time as many frames as fill
            # --min-ms (the same count for textura and llvmpipe).
            code, out, err = run(
                [TEXTURA, "bench", "render", scene, "--frames", str(args.frames), "--threads", "2"] + sets
            )
            frames = args.frames
            if code == 0:
                frames = max(frames, min(1000, math.ceil(args.min_ms / max(ms(out), 1e-3))))
            ok = code == 0
            for _ in range(args.rounds if ok else 0):
                code, out, err = run(
                    [TEXTURA, "bench", "render", scene, "--frames", str(frames), "--threads", "2"] + sets
                )
                if code != 0:
                    ok = False
                    break
                t_ms.append(ms(out))
                code, out, err = run([exe, str(frames)], env=env)
                if code != 0:
                    ok = False
                    break
                m_ms.append(ms(out))
            if not ok:
                skipped.append((name, "run failed: " + err.strip().splitlines()[-1] if err.strip() else "?"))
                break
            p = float("nan")
            if size is None:
                png, ppm = os.path.join(tmp, name + ".png"), os.path.join(tmp, name + ".ppm")
                run([TEXTURA, "render", scene, "-o", png])
                run([exe, "1", ppm], env=env)
                p = psnr(png, ppm)
            t, m = statistics.median(t_ms), statistics.median(m_ms)
            w = out_size = size or "scene"
            rows.append((name, w, t, m, t / m, p))
            print(f"{name:40s} {str(out_size):>6s} {t:9.3f} {m:9.3f} {t / m:6.2f} {p:6.1f}", file=sys.stderr)
    hdr = ("scene", "size", "textura ms", "llvmpipe ms", "ratio", "PSNR dB")
    if args.markdown:
        print("| " + " | ".join(hdr) + " |")
        print("|" + "---|" * len(hdr))
        for r in rows:
            q = "identical" if r[5] == math.inf else "-" if math.isnan(r[5]) else f"{r[5]:.1f}"
            print(f"| {r[0]} | {r[1]} | {r[2]:.3f} | {r[3]:.3f} | {r[4]:.2f} | {q} |")
    else:
        print("%-40s %6s %11s %11s %6s %7s" % hdr)
        for r in rows:
            print(f"{r[0]:40s} {str(r[1]):>6s} {r[2]:11.3f} {r[3]:11.3f} {r[4]:6.2f} {r[5]:7.1f}")
    for size in ("scene", 1024):
        rs = [r[4] for r in rows if r[1] == size]
        if rs:
            g = math.exp(sum(math.log(x) for x in rs) / len(rs))
            worst = max(rows, key=lambda r: r[4] if r[1] == size else 0)
            print(f"geometric mean of the ratios at {size}: {g:.2f} over {len(rs)} scenes; worst {worst[0]} {worst[4]:.2f}")
    print(f"{len(skipped)} scenes not expressible in fixed-function GL:")
    for name, why in skipped:
        print(f"  {name}: {why}")


if __name__ == "__main__":
    main()
