#!/usr/bin/env bash
# The rays bench as tables (docs/results.md, "Rays against the machine's limit"): runs
# `cargo bench --bench rays -- --repeats R` (every scene of the bench, about 4 minutes on
# 2 cores; Embree's rows where libembree-dev is installed) and prints, per scene and ray
# set, each tracer's million rays a second and in brackets Embree single-ray's rate over
# it (2x: half Embree's speed), then the rays per pixel of each pass of a seed frame in
# the bench's five modes.
#   scripts/rays.sh [R]   (default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo bench --bench rays -- --repeats "${1:-3}" >&2
python3 - <<'PY'
import csv, collections
rows = list(csv.DictReader(open("target/bench/rays.csv")))
tracers = ["WGSL", "CPU twin", "obvhs CWBVH", "Embree single", "Embree packet8"]
rate = {(r["scene"], r["set"], r["tracer"]): float(r["mrays_per_s"]) for r in rows}
hits = {(r["scene"], r["set"], r["tracer"]): int(r["hits"]) for r in rows}
print("| scene | rays | " + " | ".join(tracers) + " | hits (WGSL, Embree - twin) |")
print("|---|---|" + "---:|" * len(tracers) + "---|")
for scene, s in dict.fromkeys((r["scene"], r["set"]) for r in rows):
    embree = rate.get((scene, s, "Embree single"))
    cells = []
    for t in tracers:
        v = rate.get((scene, s, t))
        if v is None:
            cells.append("-")
        elif embree and t != "Embree single":
            cells.append(f"{v:.2f} ({embree / v:.1f}x)")
        else:
            cells.append(f"{v:.2f}")
    twin = hits[(scene, s, "CPU twin")]
    diff = ", ".join(str(hits[(scene, s, t)] - twin) for t in ["WGSL", "Embree single"] if (scene, s, t) in hits)
    print(f"| {scene} | {s} | " + " | ".join(cells) + f" | {twin} ({diff}) |")
print()
per = list(csv.DictReader(open("target/bench/rays_per_pass.csv")))
modes = list(dict.fromkeys(r["mode"] for r in per))
passes = [p for p in dict.fromkeys(r["pass"] for r in per) if p != "frame"] + ["frame"]
got = {(r["mode"], r["pass"]): float(r["rays_per_pixel"]) for r in per}
print("| rays per pixel (seed, 800x600) | " + " | ".join(modes) + " |")
print("|---|" + "---:|" * len(modes))
for p in passes:
    cells = [f"{got[(m, p)]:.3f}" if (m, p) in got else "-" for m in modes]
    if any(c not in ("-", "0.000") for c in cells):
        print(f"| {p} | " + " | ".join(cells) + " |")
PY
