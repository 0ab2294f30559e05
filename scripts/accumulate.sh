#!/usr/bin/env bash
# A still view's history: the default mode (its still cap, 10000 times the candidates)
# against the cap of 20 (alone and with `--accumulate`, the running mean of its frames)
# and spatial reuse at both caps: `restir --backend cpu --reference --size 64x48 --frames
# N` on the seed scene, relMSE of the last frame against the exact reference, for N = 16,
# 64, 128, 512. About ten seconds on 2 cores.
#   scripts/accumulate.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/accumulate
mkdir -p "$out"
configs=(
    "default|"
    "cap20|--temporal-cap 20"
    "cap20acc|--temporal-cap 20 --accumulate"
    "spatial|--spatial"
    "spatial10000|--spatial --temporal-cap 10000"
)
for n in 16 64 128 512; do
    for c in "${configs[@]}"; do
        # shellcheck disable=SC2086 # the flags are words
        target/release/restir --backend cpu --reference --size 64x48 --frames "$n" ${c#*|} \
            --out "$out/${c%%|*}_$n" >/dev/null 2>&1
    done
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
last = lambda d: json.load(open(f"{out}/{d}/report.json"))["per_frame"][-1]
print("| frames | default mode | `--temporal-cap 20` | with `--accumulate` (frames in the mean) | `--spatial` (cap 20) | `--spatial --temporal-cap 10000` |")
print("|---:|---:|---:|---:|---:|---:|")
for n in [16, 64, 128, 512]:
    a = last(f"cap20acc_{n}")
    cells = [f"{last(f'{c}_{n}')['rel_mse']:.5f}" for c in ["default", "cap20"]]
    cells.append(f"{a['rel_mse']:.5f} ({a.get('accumulated', '?')})")
    cells += [f"{last(f'{c}_{n}')['rel_mse']:.4f}" for c in ["spatial", "spatial10000"]]
    print(f"| {n} | " + " | ".join(cells) + " |")
PY
