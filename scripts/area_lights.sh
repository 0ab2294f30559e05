#!/usr/bin/env bash
# Frame costs with area lights (lavapipe, one run each, medians over the frames after
# the first): the Cornell box at 512x512 in the default mode and biased, 8 frames; and
# 4,096 to 1,048,576 emitters (`restir gen-many-emitters --count N`) at 640x360,
# 6 frames, with the light tree (the default) and presampled tiles, the passes grouped
# by what they do. The 1M file is 127 MB of TOML: loading it and building its BVH take
# about 20 s and 4 GB. About 5 minutes on 2 cores.
#   scripts/area_lights.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
bin=target/release/restir
out=target/area_lights
mkdir -p "$out"
for mode in unbiased biased; do
    "$bin" --scene scenes/cornell_box.toml --size 512x512 --frames 8 "--$mode" \
        --out "$out/cornell_$mode" >/dev/null 2>&1
done
for n in 4096 65536 1048576; do
    [ -f "$out/emitters_$n.toml" ] || "$bin" gen-many-emitters --count "$n" --out "$out/emitters_$n.toml"
    for sampler in tree presampled; do
        "$bin" --scene "$out/emitters_$n.toml" --light-sampler "$sampler" --frames 6 \
            --out "$out/run_${n}_$sampler" >/dev/null 2>&1
    done
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
rep = lambda d: json.load(open(f"{out}/{d}/report.json"))
passes = ["gbuffer", "presample_lights", "initial_ris", "visibility", "temporal_reuse", "spatial_reuse", "shade"]
print("| Cornell box 512x512 | frame ms | " + " | ".join(passes) + " |")
print("|---|---:|" + "---:|" * len(passes))
for mode in ["unbiased", "biased"]:
    r = rep(f"cornell_{mode}")
    cells = [f"{r['median_pass_ms'][p]:.1f}" if p in r["median_pass_ms"] else "-" for p in passes]
    name = "default (unbiased)" if mode == "unbiased" else "`--biased`"
    print(f"| {name} | {r['median_frame_ms']:.1f} | " + " | ".join(cells) + " |")
print()
groups = [("light sampling (presample_lights + initial_ris)", ["presample_lights", "initial_ris"]),
          ("reuse (temporal + spatial)", ["temporal_reuse", "spatial_reuse"]),
          ("rays (gbuffer + visibility + shade)", ["gbuffer", "visibility", "shade"])]
counts = [4096, 65536, 1048576]
print("| emitters (640x360) | " + " | ".join(f"{n:,}" for n in counts) + " | 4k -> 1M |")
print("|---|" + "---:|" * (len(counts) + 1))
for sampler in ["tree", "presampled"]:
    rs = [rep(f"run_{n}_{sampler}") for n in counts]
    rows = [("frame ms", [r["median_frame_ms"] for r in rs])]
    rows += [(g, [sum(r["median_pass_ms"].get(p, 0.0) for p in ps) for r in rs]) for g, ps in groups]
    for label, v in rows:
        print(f"| {sampler}: {label} | " + " | ".join(f"{x:.1f}" for x in v) + f" | {v[-1] / v[0]:.2f}x |")
PY
