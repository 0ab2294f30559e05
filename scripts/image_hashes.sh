#!/usr/bin/env bash
# Hashes of the final image of a short run in every mode, on both backends: run before and
# after a refactoring that must not change any image, and diff the two listings.
#   scripts/image_hashes.sh > before.txt; (change code); scripts/image_hashes.sh > after.txt
# BIN=path hashes a binary built elsewhere (a copy of the build before) without building.
# Builds before fd922f9 weigh few point lights as `--point-ris counted` does: compare one
# with a wrapper (`exec target/release/restir --point-ris counted "$@"`) as BIN.
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
[ -n "${BIN:-}" ] || cargo build --release -q
bin=${BIN:-target/release/restir}
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
modes=(
    "biased|--biased --spatial"
    "unbiased|--unbiased --mis one-over-z --spatial"
    "balance|--unbiased --mis balance --spatial"
    "pairwise|--unbiased --mis pairwise --spatial"
    "reuse-vis-biased|--biased --spatial --reuse-visibility"
    "reuse-vis-unbiased|--unbiased --mis one-over-z --spatial --reuse-visibility"
    "ris-only|--biased --ris-only"
    "temporal-only-unbiased|--unbiased --mis one-over-z"
    "spatial-2-biased|--biased --spatial --no-temporal --spatial-iterations 2"
    "spatial-2-pairwise|--unbiased --mis pairwise --spatial --spatial-iterations 2"
    "perspective-unbiased|--unbiased --mis one-over-z --spatial --scene scenes/seed_perspective.toml"
    "power|--unbiased --mis one-over-z --spatial --scene scenes/many_lights.toml --light-sampler power"
    "presampled|--unbiased --mis pairwise --spatial --scene scenes/many_lights.toml --light-sampler presampled"
    "presampled-biased|--biased --spatial --scene scenes/many_lights.toml --light-sampler presampled"
    "emitters|--unbiased --mis one-over-z --spatial --scene scenes/many_emitters.toml --light-sampler uniform"
    "emitters-power|--unbiased --mis one-over-z --spatial --scene scenes/many_emitters.toml --light-sampler power"
    "emitters-pairwise|--unbiased --mis pairwise --spatial --scene scenes/many_emitters.toml --light-sampler uniform"
    "cornell|--unbiased --mis one-over-z --spatial --scene scenes/cornell_box.toml"
    "bunny|--unbiased --mis one-over-z --spatial --scene scenes/bunny.toml"
    "moving-camera|--unbiased --mis one-over-z --spatial --scene scenes/moving_camera.toml"
    "moving-lights|--unbiased --mis one-over-z --spatial --scene scenes/moving_lights.toml"
    "moving-objects|--unbiased --mis one-over-z --spatial --scene scenes/moving_objects.toml"
    "moving-emitter|--unbiased --mis pairwise --spatial --scene scenes/moving_emitter.toml"
    "many-moving|--unbiased --mis one-over-z --spatial --scene scenes/many_lights_moving.toml --light-sampler uniform"
    "c8|--unbiased --mis one-over-z --spatial --candidates 8"
    "c100|--unbiased --mis one-over-z --spatial --candidates 100"
    "c1|--biased --spatial --candidates 1"
    "disocc|--unbiased --mis one-over-z --spatial --disocclusion-neighbors 10 --scene scenes/moving_camera.toml"
    "tree|--unbiased --mis pairwise --scene scenes/many_emitters.toml --light-sampler tree"
    "tree-biased|--biased --spatial --scene scenes/many_lights.toml --light-sampler tree"
    "tree-moving|--unbiased --mis pairwise --scene scenes/moving_emitter.toml --light-sampler tree"
    "default|"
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
