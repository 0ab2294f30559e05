#!/usr/bin/env bash
# Few point lights weighed by their drawn candidates or selected exactly (`--point-ris
# counted|exact`; docs/results.md, "Point lights selected exactly"): the default mode's
# relMSE against the exact reference at frames 1, 4 and 16 and its mean over frames 2-16,
# each the mean of seeds 0-2; then the times, from 4 alternating rounds of
# scripts/ab_passes.sh (one run's frame times are this machine's noise). About 8 minutes
# on 2 cores.
#   scripts/point_ris.sh [OUT]   (default target/point_ris)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
[ -n "${BIN:-}" ] || cargo build --release -q
bin=${BIN:-target/release/restir}
out="${1:-target/point_ris}"
mkdir -p "$out"
echo "| scene | size | --point-ris | relMSE frame 1 | frame 4 | frame 16 | mean, frames 2-16 |"
echo "|---|---|---|---:|---:|---:|---:|"
for spec in "seed_checker 320x240" "moving_camera 200x150"; do
    set -- $spec
    for seed in 0 1 2; do
        for how in counted exact; do
            "$bin" --scene "scenes/$1.toml" --size "$2" --frames 16 --reference --seed "$seed" \
                --point-ris "$how" --out "$out/$1_${how}_$seed" >/dev/null 2>&1
        done
    done
    python3 - "$out" "$1" "$2" <<'PY'
import json, statistics, sys
out, scene, size = sys.argv[1:4]
for how in ["counted", "exact"]:
    runs = [json.load(open(f"{out}/{scene}_{how}_{s}/report.json")) for s in range(3)]
    at = lambda i: statistics.mean(r["per_frame"][i]["rel_mse"] for r in runs)
    late = statistics.mean(statistics.mean(p["rel_mse"] for p in r["per_frame"][1:]) for r in runs)
    print(f"| {scene} | {size} | {how} | {at(0):.4f} | {at(3):.4f} | {at(15):.4f} | {late:.4f} |")
PY
done
# The counted draw as a build of its own, for the alternating rounds.
printf '#!/bin/sh\nexec %s --point-ris counted "$@"\n' "$(realpath "$bin")" >"$out/counted"
chmod +x "$out/counted"
echo
echo "| scene | size | frame (passes' fastest, summed), exact / counted | \`initial_ris\`, exact / counted |"
echo "|---|---|---:|---:|"
for spec in "seed_checker 320x240" "moving_camera 200x150"; do
    set -- $spec
    ROUNDS=4 FRAMES=16 scripts/ab_passes.sh "--scene scenes/$1.toml --size $2" "$out/counted" "$bin" \
        >"$out/ab_$1.txt"
    # The median over rounds of each round's ratio: the machine drifts between rounds.
    python3 - "$out/ab_$1.txt" "$1" "$2" <<'PY'
import re, statistics, sys
rounds = {}
for line in open(sys.argv[1]):
    m = re.match(r"(\S+): frame .*fastest: (.*)", line)
    if m:
        passes = dict((k, float(v)) for k, v in (kv.split("=") for kv in m.group(2).split()))
        rounds.setdefault(m.group(1), []).append(passes)
counted, exact = rounds.values()
ratio = lambda f: statistics.median(f(b) / f(a) for a, b in zip(counted, exact))
print(f"| {sys.argv[2]} | {sys.argv[3]} | {ratio(lambda p: sum(p.values())):.2f} | "
      f"{ratio(lambda p: p['initial_ris']):.2f} |")
PY
done
