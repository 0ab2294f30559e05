#!/usr/bin/env bash
# Hashes of the final image of a short run in every mode, on both backends: run before and
# after a refactoring that must not change any image, and diff the two listings.
#   scripts/image_hashes.sh > before.txt; (change code); scripts/image_hashes.sh > after.txt
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
bin=target/release/restir
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
modes=(
    "default|"
    "unbiased|--unbiased"
    "balance|--unbiased --mis balance"
    "pairwise|--unbiased --mis pairwise"
    "reuse-vis-biased|--reuse-visibility"
    "reuse-vis-unbiased|--unbiased --reuse-visibility"
    "ris-only|--ris-only"
    "temporal-only-unbiased|--unbiased --no-spatial"
    "spatial-2-biased|--no-temporal --spatial-iterations 2"
    "spatial-2-pairwise|--unbiased --mis pairwise --spatial-iterations 2"
    "perspective-unbiased|--unbiased --scene scenes/seed_perspective.toml"
    "power|--unbiased --scene scenes/many_lights.toml --light-sampler power"
    "presampled|--unbiased --mis pairwise --scene scenes/many_lights.toml --light-sampler presampled"
    "presampled-biased|--scene scenes/many_lights.toml --light-sampler presampled"
)
for backend in cpu gpu; do
    for m in "${modes[@]}"; do
        name="${m%%|*}"
        args="${m#*|}"
        # shellcheck disable=SC2086
        "$bin" --frames 3 --size 64x48 --spatial-radius 6 --backend "$backend" --out "$out" $args >/dev/null 2>&1
        echo "$backend $name $(sha256sum "$out/final.exr" | cut -c1-16)"
    done
done
