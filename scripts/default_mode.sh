#!/usr/bin/env bash
# The measurement behind the default mode (docs/results.md, "The default mode"): each
# scene's mean relMSE over frames 2-16 against its reference, ms per frame and the
# lowest energy of any frame, for the default (unbiased, pairwise MIS, temporal reuse
# alone), with spatial reuse (--spatial), and the biased 1/M mode with spatial reuse (the
# default before 2026-12-21). One run each on this machine's Vulkan (lavapipe here);
# compare rows of one run. About 3 minutes on 2 cores.
#   scripts/default_mode.sh [OUT]   (default target/default_mode)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
[ -n "${BIN:-}" ] || cargo build --release -q
bin=${BIN:-target/release/restir}
out="${1:-target/default_mode}"
mkdir -p "$out"
echo "| scene | size | mode | ms/frame | mean relMSE, frames 2-16 | lowest energy |"
echo "|---|---|---|---:|---:|---:|"
for spec in "seed_checker 200x150" "moving_camera 200x150" "cornell_box 128x128" \
    "moving_emitter 128x128" "many_emitters 160x90" "many_lights_moving 160x90"; do
    set -- $spec
    for mode in "(default)|" "--spatial|--spatial" "--biased --spatial|--biased --spatial"; do
        name="${mode%%|*}"
        # shellcheck disable=SC2086
        "$bin" --scene "scenes/$1.toml" --size "$2" --frames 16 --reference ${mode#*|} \
            --out "$out/run" >/dev/null 2>&1
        python3 - "$out/run/report.json" "$1" "$2" "$name" <<'PY'
import json, statistics, sys
r = json.load(open(sys.argv[1])); f = r["per_frame"]
print(f"| {sys.argv[2]} | {sys.argv[3]} | `{sys.argv[4]}` | {r['median_frame_ms']:.1f} | "
      f"{statistics.mean(x['rel_mse'] for x in f[1:]):.4f} | "
      f"{min(x['energy_ratio'] for x in f):.3f} |")
PY
    done
done
