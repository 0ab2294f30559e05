#!/usr/bin/env bash
# What pixels that see no geometry (sky) cost the passes on lavapipe: the bunny scene
# (at 800x600, 36.5% of its pixels see geometry: the hits of `cargo bench --bench rays`)
# and the same scene with its camera turned to the sky (no pixel does), FRAMES frames
# each, each pass's fastest frame after the first two (report.json). Lavapipe (Mesa 22.3)
# runs the masked body of every branch, so a pixel that returns at once still pays for
# much of what the others do: with a the cost of a pixel that sees geometry and s that of
# one that does not, bunny = 0.365 a + 0.635 s and sky = s, which gives s / a.
#   scripts/sky_cost.sh [FRAMES]   (default 8)
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/sky_cost
mkdir -p "$out"
sed 's/^look_at = .*/look_at = [0.0, -750.0, 2000.0]/; s/^up = .*/up = [0.0, 1.0, 0.0]/' \
    scenes/bunny.toml > "$out/bunny_sky.toml"
# The sky scene reads the bunny's mesh relative to its own folder.
sed -i "s|file = \"assets/|file = \"$PWD/scenes/assets/|" "$out/bunny_sky.toml"
for s in scenes/bunny.toml "$out/bunny_sky.toml"; do
    target/release/restir --scene "$s" --frames "${1:-8}" --size 800x600 \
        --out "$out/$(basename "$s" .toml)" >/dev/null 2>&1
done
python3 - "$out" <<'PY'
import json, sys
out = sys.argv[1]
def load(name):
    r = json.load(open(f"{out}/{name}/report.json"))
    frames = r["per_frame"][2:] or r["per_frame"]
    return {p: min(f["passes_ms"][p] for f in frames) for p in frames[0]["passes_ms"]}, frames[-1]
bunny, _ = load("bunny")
sky, _ = load("bunny_sky")
f = 0.365
print("| pass | bunny ms | sky ms | sky / bunny | s / a |")
print("|---|---:|---:|---:|---:|")
for p in sorted(bunny):
    b, s = bunny[p], sky[p]
    a = (b - (1 - f) * s) / f
    print(f"| {p} | {b:.1f} | {s:.1f} | {s / b:.2f} | {s / a:.2f} |")
PY
