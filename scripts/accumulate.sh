#!/usr/bin/env bash
# The default mode against `--accumulate` (the running mean of its frames) on a still
# view: `restir --backend cpu --reference --size 64x48 --frames N [--accumulate]` on the
# seed scene, relMSE of the last frame against the exact reference, for N = 16, 64, 128.
# About a minute on 2 cores.
#   scripts/accumulate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/accumulate
mkdir -p "$out"
for n in 16 64 128; do
    target/release/restir --backend cpu --reference --size 64x48 --frames "$n" \
        --out "$out/default_$n" >/dev/null 2>&1
    target/release/restir --backend cpu --reference --size 64x48 --frames "$n" --accumulate \
        --out "$out/accumulate_$n" >"$out/accumulate_$n.txt" 2>&1
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
last = lambda d: json.load(open(f"{out}/{d}/report.json"))["per_frame"][-1]
print("| frames | default mode | `--accumulate` (frames in the mean) |")
print("|---:|---:|---:|")
for n in [16, 64, 128]:
    a = last(f"accumulate_{n}")
    k = a.get("accumulated", "?")
    print(f"| {n} | {last(f'default_{n}')['rel_mse']:.4f} | {a['rel_mse']:.4f} ({k}) |")
PY
