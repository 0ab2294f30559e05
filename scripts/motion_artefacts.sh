#!/usr/bin/env bash
# Temporal artefacts of each mode on the moving scenes: `restir --scene S --frames 16
# --reference MODE --backend cpu` (the CPU twin: the same images as lavapipe's, faster
# here), one run each, read from report.json (`per_frame[].rel_mse`, `.artefacts`,
# `lag`; definitions in src/artefacts.rs). Same 32 candidates per frame for every mode,
# not equal time. About 2 minutes on 2 cores.
#   scripts/motion_artefacts.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/motion_artefacts
mkdir -p "$out"
modes=("--ris-only" "--biased" "--unbiased --mis one-over-z" "--unbiased --mis pairwise"
    "--unbiased --mis pairwise --spatial")
for s in moving_camera moving_objects moving_lights; do
    for k in "${!modes[@]}"; do
        # shellcheck disable=SC2086
        target/release/restir --scene "scenes/$s.toml" --frames 16 --reference ${modes[$k]} \
            --backend cpu --out "$out/${s}_$k" >/dev/null 2>&1
    done
done
python3 - "$out" "${modes[@]}" <<'PY'
import json, sys
out, modes = sys.argv[1], sys.argv[2:]
mean = lambda v: sum(v) / len(v) if v else None
f = lambda v: "-" if v is None else f"{v:.3f}"
print("| scene | MODE | mean relMSE | flicker | relMSE disoccluded / rest | autocorrelation at 4 px | energy at frame 16 | frames to within 5% after each light change |")
print("|---|---|---:|---:|---:|---:|---:|---|")
for s in ["moving_camera", "moving_objects", "moving_lights"]:
    for k, m in enumerate(modes):
        r = json.load(open(f"{out}/{s}_{k}/report.json"))
        fr, a = r["per_frame"], [p["artefacts"] for p in r["per_frame"] if p.get("artefacts")]
        dis = mean([x["disocclusion_rel_mse"] for x in a if x["disocclusion_rel_mse"] is not None])
        lag = ", ".join("never" if e["frames_to_within_5pct"] is None else str(e["frames_to_within_5pct"]) for e in r["lag"]) or "-"
        print(f"| {s} | `{m}` | {f(mean([p['rel_mse'] for p in fr]))} | {f(mean([x['flicker'] for x in a if x['flicker'] is not None]))} "
              f"| {f(dis)} / {f(mean([x['rest_rel_mse'] for x in a]))} | {f(mean([x['error_autocorrelation'][2] for x in a]))} "
              f"| {fr[-1]['energy_ratio']:.3f} | {lag} |")
PY
