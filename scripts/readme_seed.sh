#!/usr/bin/env bash
# Re-runs every seed-scene number and figure of the README (the main table and its images,
# the seed column of the bias table, the verify power line) and prints the table rows.
# About 10 minutes on 2 cores. Timings are this machine's on this day: compare rows of one run.
#   scripts/readme_seed.sh [OUT]   (default target/readme_seed; images go to OUT/images)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
bin=target/release/restir
out="${1:-target/readme_seed}"
mkdir -p "$out/images"
row() { # name, out dir, flags...
    local name="$1" dir="$2"
    shift 2
    "$bin" --frames 8 --reference "$@" --out "$dir" >/dev/null
    python3 - "$dir/report.json" "$name" "$out/ris/report.json" <<'PY'
import json, sys
r = json.load(open(sys.argv[1])); f = r["per_frame"]
ris = json.load(open(sys.argv[3]))["per_frame"][-1]["rel_mse"]
energy = f[-1]["energy_ratio"]
shown = f"**{energy:.3f}**" if abs(energy - 1) > 0.05 else f"{energy:.3f}"
ratio = ris / f[-1]["rel_mse"]
print(f"| {sys.argv[2]} | {r['median_frame_ms']:.0f} | {f[0]['rel_mse']:.3f} | "
      f"{f[-1]['rel_mse']:.3f} | {shown} | {ratio:.3g}x |")
PY
}
echo "| MODE | ms/frame (median) | relMSE frame 1 | relMSE frame 8 | energy frame 8 | vs RIS |"
echo "|---|---:|---:|---:|---:|---:|"
row '`--ris-only`' "$out/ris" --ris-only
row '(none: the default, pairwise, temporal only)' "$out/pairwise_t"
row '`--biased` (1/M, temporal only)' "$out/temporal" --biased
row '`--spatial` (pairwise)' "$out/pairwise" --spatial
row '`--mis one-over-z --spatial` (1/Z)' "$out/unbiased" --mis one-over-z --spatial
row '`--mis balance --spatial`' "$out/balance" --mis balance --spatial
row '`--mis one-over-z --spatial --reuse-visibility`' "$out/reusevis" --mis one-over-z --spatial --reuse-visibility
row '`--biased --spatial` (1/M)' "$out/biased" --biased --spatial
cp "$out/unbiased/reference.png" "$out/images/seed_reference.png"
cp "$out/pairwise_t/final.png" "$out/images/seed_default.png"
cp "$out/pairwise/final.png" "$out/images/seed_pairwise_spatial.png"
cp "$out/biased/final.png" "$out/images/seed_biased.png"

echo
echo "bias table, seed column (200x150, radius 7.5, 32 runs x 8 frames, seed 100):"
for s in "--ris-only" "" "--spatial --no-temporal" "--spatial --no-temporal --spatial-iterations 3" "--spatial"; do
    # shellcheck disable=SC2086
    "$bin" verify --biased --runs 32 --max-runs 32 --frames 8 --seed 100 $s --scene scenes/seed_checker.toml \
        --size 200x150 --spatial-radius 7.5 --out "$out/bias" >"$out/bias.txt" || true
    echo "${s:-(temporal only, the default)}: $(grep -m1 '^energy ratio' "$out/bias.txt") $(grep '^verdict' "$out/bias.txt")"
done

echo
echo "verify power (96x72, radius 4, 128 runs x 2 frames, unbiased, CPU twin):"
"$bin" verify --backend cpu --size 96x72 --spatial-radius 4 --runs 128 --frames 2 --mis one-over-z --spatial \
    --out "$out/power" | grep "^energy ratio\|^power\|^block z\|^verdict"
