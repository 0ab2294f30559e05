#!/usr/bin/env python3
"""Check the converter: restir's reference against Mitsuba on each scene given.

Usage:
    scripts/mitsuba/check.py SCENE.toml [SCENE.toml ...] [--size WxH] [--frame F]
                             [--spp 2048] [--batches 16] [--variant llvm_ad_rgb]

For each scene, renders restir's reference (`restir --reference --frames F+1`: the
reference of frame F; a still scene: F = 0) and a Mitsuba image of the converted scene
at that frame (scripts/mitsuba/convert.py, pixel-centre rays, --batches batches of
--spp/--batches spp for the standard errors), and prints one line: the energy ratio
restir / Mitsuba (mean luminance), mean |difference| / standard error (about 0.8 when
only Mitsuba's noise separates them; more when restir's reference is itself Monte Carlo,
as for emissive triangles), its median (0.67 for noise alone; the mean is fragile where Mitsuba's
estimate is heavy-tailed, e.g. scenes/many_emitters.toml's dim pixels, whose standard
errors its batches underestimate), the share of pixels beyond 4 standard errors, and the
largest difference where Mitsuba has no noise. Exit status 1 if any energy ratio is off
by more than 1% or more than 1% of the pixels are beyond 4 standard errors.
"""

import argparse
import os
import subprocess
import sys

import numpy as np

# No __pycache__ beside the scripts: tests/repository.rs reads every file under scripts/
# as text.
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402
import convert  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="+")
    ap.add_argument("--size", type=convert.parse_size, default=(160, 120))
    ap.add_argument("--frame", type=int)
    ap.add_argument("--spp", type=int, default=2048)
    ap.add_argument("--batches", type=int, default=16)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--restir", default="target/release/restir")
    ap.add_argument("--out", default=os.path.join("out", "mitsuba", "check"))
    a = ap.parse_args()
    mi, dr = compare.load_mitsuba(a.variant)
    bad = False
    for path in a.scenes:
        stem = os.path.splitext(os.path.basename(path))[0]
        try:
            sc = convert.read_scene(path, a.frame)
            d = convert.mitsuba_dict(path, a.size, scene=sc, mesh_dir=os.path.join(a.out, stem, "meshes"))
        except (convert.ConvertError, OSError, KeyError) as e:
            print(f"{path}: not converted: {e}")
            continue
        scene = mi.load_dict(convert.for_load_dict(d, mi))
        out = os.path.join(a.out, stem)
        cmd = [a.restir, "--scene", path, "--size", f"{a.size[0]}x{a.size[1]}", "--reference",
               "--frames", str(sc["frame"] + 1), "--out", out]
        p = subprocess.run(cmd, capture_output=True, text=True)
        if p.returncode != 0:
            compare.die(f"{' '.join(cmd)} failed:\n{p.stderr[-2000:]}")
        ref = compare.lum(compare.read_exr(os.path.join(out, "reference.exr")))
        per = max(1, a.spp // a.batches)
        batches = np.array([compare.lum(compare.render_centres(mi, dr, scene, per, seed=7 + 31 * b))
                            for b in range(a.batches)])
        m = batches.mean(0)
        se = batches.std(0, ddof=1) / np.sqrt(a.batches)
        noisy = se > 0
        z = (ref - m)[noisy] / se[noisy]
        exact = np.abs(ref - m)[~noisy]
        energy = ref.mean() / m.mean() if m.mean() > 0 else float("nan")
        far = float(np.mean(np.abs(z) > 4)) if z.size else 0.0
        print(f"{path} frame {sc['frame']} {a.size[0]}x{a.size[1]}: energy restir/Mitsuba {energy:.5f}, "
              f"|d|/se mean {np.mean(np.abs(z)) if z.size else 0:.3f} median {np.median(np.abs(z)) if z.size else 0:.3f}, "
              f"mean d/se {np.mean(z) if z.size else 0:+.3f}, "
              f"beyond 4 se {100 * far:.2f}% of {int(noisy.sum())}, noiseless pixels {int((~noisy).sum())} "
              f"max |d| {exact.max() if exact.size else 0:.3g}", flush=True)
        bad |= not (abs(energy - 1) <= 0.01 and far <= 0.01)
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
