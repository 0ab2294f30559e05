#!/usr/bin/env bash
# What each of the CPU twin's speed paths (crates/cpu/src/fast.rs) gains on this machine:
# the twin with every path against the twin with one path off (RESTIR_TWIN_PLAIN=<path>)
# and with all off, per pass (median of frames) and per frame, runs taking turns ROUNDS
# times (fastest round kept). Scenes: the seed (7 point lights: the lane paths), the bunny
# (a mesh: the traversal), the Cornell box (emissive triangles) and the
# 1M-triangle mesh (prefetching), --unbiased --spatial (every pass runs) at 400x300.
# About 5 minutes on 2 cores. Ratios over 1 are what a path saves.
#   scripts/fast_paths.sh [ROUNDS]   (default 3)
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release -q
bin=target/release/restir
out=target/fast_paths
rounds="${1:-3}"
mkdir -p "$out"
[ -f "$out/mesh.toml" ] || "$bin" gen-mesh --out "$out/mesh.toml" >/dev/null
paths="none point-lights light-counts ris-select spatial-offsets traversal-avx2 prefetch all"
scenes="scenes/seed_checker.toml scenes/bunny.toml scenes/cornell_box.toml $out/mesh.toml"
for r in $(seq "$rounds"); do
    for s in $scenes; do
        for p in $paths; do
            plain=$p
            [ "$p" = none ] && plain=""
            RESTIR_TWIN_PLAIN="$plain" "$bin" --scene "$s" --backend cpu --size 400x300 \
                --frames 6 --unbiased --spatial \
                --out "$out/run_$(basename "$s" .toml)_${p}_$r" >/dev/null 2>&1
        done
    done
done
python3 - "$out" "$rounds" "$paths" "$scenes" <<'PY'
import json, sys, os
out, rounds, paths, scenes = sys.argv[1], int(sys.argv[2]), sys.argv[3].split(), sys.argv[4].split()
def best(scene, p, key):
    rs = [json.load(open(f"{out}/run_{scene}_{p}_{r}/report.json")) for r in range(1, rounds + 1)]
    return min(r["median_frame_ms"] if key == "frame" else r["median_pass_ms"].get(key, 0.0) for r in rs)
passes = ["gbuffer", "initial_ris", "visibility", "temporal_reuse", "spatial_reuse", "shade", "frame"]
print(f"CPU twin, 400x300, --unbiased --spatial, fastest of {rounds} rounds: ms with every path")
print("on, and the time with the named path off over that (1.00: the path gains nothing).\n")
print("| scene | path off | " + " | ".join(passes) + " |")
print("|---|---" + "|---:" * len(passes) + "|")
for s in scenes:
    name = os.path.basename(s)[:-5]
    base = {k: best(name, "none", k) for k in passes}
    print(f"| {name} | (none: ms) | " + " | ".join(f"{base[k]:.1f}" for k in passes) + " |")
    for p in paths[1:]:
        row = [best(name, p, k) / base[k] if base[k] > 0 else float("nan") for k in passes]
        print(f"| {name} | {p} | " + " | ".join(f"{v:.2f}" for v in row) + " |")
PY
