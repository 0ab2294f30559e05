#!/usr/bin/env bash
# The biased 1/M mode's energy per reuse setting: `restir verify --biased --runs 32
# --max-runs 32 --frames 8 --seed 100 SETTING` (no runs added: it fails) on the seed scene at 200x150 (radius 7.5: the default 30
# scaled to a quarter of the film) and on scenes/bias_edges.toml (radius 4), lavapipe.
# Prints energy ratio +- standard error and the verdict. About 6 minutes on 2 cores.
#   scripts/bias_table.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/bias_table
mkdir -p "$out"
settings=("--ris-only" "" "--spatial --no-temporal" "--spatial --no-temporal --spatial-iterations 3"
    "--spatial")
names=("\`--ris-only\`" "(none: temporal reuse alone)" "\`--spatial --no-temporal\` (n = 1)"
    "\`--spatial --no-temporal --spatial-iterations 3\`" "\`--spatial\` (both)")
cell() {
    python3 - "$1/verify.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
print(f"{r['energy_ratio']:.4f} +- {r['energy_ratio_se']:.4f} ({r['verdict']})")
PY
}
echo "| SETTING (with \`--biased\`) | seed scene energy | bias_edges energy |"
echo "|---|---:|---:|"
for k in "${!settings[@]}"; do
    # shellcheck disable=SC2086
    target/release/restir verify --biased --runs 32 --max-runs 32 --frames 8 --seed 100 ${settings[$k]} \
        --scene scenes/seed_checker.toml --size 200x150 --spatial-radius 7.5 \
        --out "$out/seed_$k" >/dev/null 2>&1 || true
    # shellcheck disable=SC2086
    target/release/restir verify --biased --runs 32 --max-runs 32 --frames 8 --seed 100 ${settings[$k]} \
        --scene scenes/bias_edges.toml --spatial-radius 4 --out "$out/edges_$k" >/dev/null 2>&1 || true
    echo "| ${names[$k]} | $(cell "$out/seed_$k") | $(cell "$out/edges_$k") |"
done
