#!/usr/bin/env bash
# The light tree (--light-sampler tree) against the power and uniform samplers (the
# default before the tree) at equal time, on
# many_emitters (4,096 emissive triangles) and many_lights (4,096 point lights): SEEDS
# runs of each, the error measured as the per-pixel variance over the runs (both are
# unbiased, `restir verify`, so that is their MSE), relative to the mean squared, averaged
# over pixels (relvar), beside the median frame time. relvar x ms is the work to a given
# error: the lower, the better at equal time. Lavapipe and the CPU twin, 320x180, RIS
# alone (1 frame) and the default mode (frame 8). Needs python3 with numpy and OpenEXR
# (`pip install numpy OpenEXR`). About 9 minutes on 2 cores.
#   scripts/light_tree.sh [SEEDS]   (default 8)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
bin=target/release/restir
out=target/light_tree
seeds="${1:-8}"
mkdir -p "$out"
for scene in many_emitters many_lights; do
    for backend in gpu cpu; do
        for mode in ris default; do
            flags="--frames 8"
            [ "$mode" = ris ] && flags="--frames 1 --ris-only"
            for s in $(seq 0 $((seeds - 1))); do
                for sampler in uniform power tree; do
                    "$bin" --scene "scenes/$scene.toml" --size 320x180 --backend "$backend" \
                        --light-sampler "$sampler" --seed "$s" $flags \
                        --out "$out/${scene}_${backend}_${mode}_${sampler}_$s" >/dev/null 2>&1
                done
            done
        done
    done
done
python3 - "$out" "$seeds" <<'PY'
import glob, json, sys
import numpy as np, OpenEXR, Imath
out, seeds = sys.argv[1], int(sys.argv[2])
def lum(path):
    f = OpenEXR.InputFile(path)
    dw = f.header()["dataWindow"]
    w, h = dw.max.x - dw.min.x + 1, dw.max.y - dw.min.y + 1
    ch = [np.frombuffer(f.channel(c, Imath.PixelType(Imath.PixelType.FLOAT)), np.float32) for c in "RGB"]
    return (0.2126 * ch[0] + 0.7152 * ch[1] + 0.0722 * ch[2]).astype(np.float64).reshape(h, w)
def stats(prefix):
    dirs = [f"{prefix}_{s}" for s in range(seeds)]
    imgs = np.stack([lum(d + "/final.exr") for d in dirs])
    mean, var = imgs.mean(0), imgs.var(0, ddof=1)
    lit = mean > 1e-3 * mean.max()
    ms = np.median([json.load(open(d + "/report.json"))["median_frame_ms"] for d in dirs])
    return (var[lit] / mean[lit] ** 2).mean(), imgs.mean(), ms
print(f"{seeds} seeds, 320x180; relvar = mean over lit pixels of variance / mean^2.\n")
print("| scene | backend | mode | uniform relvar, ms | power relvar, ms | tree relvar, ms | tree's work to equal error over power's (uniform's) |")
print("|---|---|---|---:|---:|---:|---:|")
for scene in ["many_emitters", "many_lights"]:
    for backend in ["gpu", "cpu"]:
        for mode in ["ris", "default"]:
            u, p, t = (stats(f"{out}/{scene}_{backend}_{mode}_{k}") for k in ["uniform", "power", "tree"])
            name = "RIS alone" if mode == "ris" else "default, frame 8"
            cell = lambda r: f"{r[0]:.3f}, {r[2]:.1f}"
            work = lambda r: t[0] * t[2] / (r[0] * r[2])
            print(f"| {scene} | {backend} | {name} | {cell(u)} | {cell(p)} | {cell(t)} | {work(p):.2f} ({work(u):.2f}) |")
PY
