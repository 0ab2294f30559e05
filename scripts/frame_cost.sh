#!/usr/bin/env bash
# The cost of a moving frame against a still one of the same scene: each moving scene beside
# itself held still at its first frame (`--still`: its animation dropped), rendered in
# turn ROUNDS times (lavapipe, 200x150, 16 frames, --unbiased plus FLAGS) and compared by
# median frame time and per pass. BVH builds happen at load and are not in the frame time.
# About 2 minutes on 2 cores. Compare rows of one run only.
#   scripts/frame_cost.sh [ROUNDS] [FLAGS...]   (default 3 rounds)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
bin=target/release/restir
out=target/frame_cost
rounds="${1:-3}"
shift || true
mkdir -p "$out"
for r in $(seq "$rounds"); do
    for s in moving_objects moving_lights; do
        "$bin" --scene "scenes/$s.toml" --still --size 200x150 --frames 16 --unbiased "$@" \
            --out "$out/run_still_${s}_$r" >/dev/null 2>&1
        "$bin" --scene "scenes/$s.toml" --size 200x150 --frames 16 --unbiased "$@" \
            --out "$out/run_${s}_$r" >/dev/null 2>&1
    done
done
python3 - "$out" "$rounds" "--unbiased $*" <<'PY'
import json, statistics, sys
out, rounds, flags = sys.argv[1], int(sys.argv[2]), sys.argv[3].strip()
def med(name, key=None):
    rs = [json.load(open(f"{out}/run_{name}_{r}/report.json")) for r in range(1, rounds + 1)]
    return statistics.median(r["median_frame_ms"] if key is None else r["median_pass_ms"][key] for r in rs)
print("| scene | still ms | moving ms | ratio | temporal_reuse still / moving ms |")
print("|---|---:|---:|---:|---:|")
for s in ["moving_objects", "moving_lights"]:
    a, b = med(f"still_{s}"), med(s)
    ta, tb = med(f"still_{s}", "temporal_reuse"), med(s, "temporal_reuse")
    print(f"| {s}, `{flags}` | {a:.1f} | {b:.1f} | {b / a:.2f} | {ta:.1f} / {tb:.1f} |")
PY
