#!/usr/bin/env bash
# One of docs/results.md's sweeps (`restir sweep`, lavapipe): its OUT/sweep.md tables on
# standard output (equal error, same candidate count, equal time, in that order) and its
# error-against-time plot copied to docs/images/sweep_NAME_relmse_vs_ms.png (the seed's
# candidate plots too). Compare cells of one run: times move 10-20% between runs here.
#   scripts/sweep.sh NAME
# NAME (minutes on 2 cores):
#   seed               the seed scene, 200x150, radius 7.5, 32 frames (2)
#   many_lights        4,096 point lights, 320x180, presampled, radius 15, 32 frames (3)
#   many_emitters      4,096 emissive triangles, 160x90, presampled, radius 7.5, 32 frames (5)
#   many_moving        many_lights_moving (a panning camera), --animated, 320x180 (4)
#   many_moving_boost  the same with --disocclusion-neighbors 20 (13)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
name="${1:?usage: scripts/sweep.sh NAME (see the script)}"
moving="--animated --scene scenes/many_lights_moving.toml --light-sampler presampled --size 320x180 --spatial-radius 15"
case "$name" in
    seed) args="--spatial-radius 7.5 --frames 32" ;;
    many_lights) args="--scene scenes/many_lights.toml --light-sampler presampled --size 320x180 --spatial-radius 15 --frames 32" ;;
    many_emitters) args="--scene scenes/many_emitters.toml --light-sampler presampled --size 160x90 --spatial-radius 7.5 --frames 32" ;;
    many_moving) args="$moving" ;;
    many_moving_boost) args="$moving --disocclusion-neighbors 20" ;;
    *) echo "sweep.sh: no sweep '$name' (see the script's header)" >&2; exit 2 ;;
esac
cargo build --release -q
out="target/sweep_$name"
echo "restir sweep $args --out $out" >&2
# shellcheck disable=SC2086
target/release/restir sweep $args --out "$out" >&2
cat "$out/sweep.md"
# An animated sweep draws error against frame, not against time.
if [ -f "$out/sweep_relmse_vs_ms.png" ]; then
    cp "$out/sweep_relmse_vs_ms.png" "docs/images/sweep_${name}_relmse_vs_ms.png"
fi
if [ "$name" = seed ]; then
    cp "$out/sweep_relmse_vs_candidates.png" docs/images/sweep_seed_relmse_vs_candidates.png
    cp "$out/sweep_ssim_vs_candidates.png" docs/images/sweep_seed_ssim_vs_candidates.png
fi
