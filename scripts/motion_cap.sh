#!/usr/bin/env bash
# The default mode's history cap under motion (`--motion-temporal-cap`, 5 by default; 20 in
# still frames): on every moving scene, the mean relMSE over frames 2-N against each frame's
# own reference (`restir --reference`: exact for point lights, Monte Carlo for emitters),
# each scene's animation (creeping_camera 40 frames, moving_emitter 8, the others 16), at
# caps of 20, 5 and 3, the mean of seeds 0 and 1 (many_emitters_moving: seed 0 alone, its
# Monte Carlo references take minutes a run). About 25 minutes on 2 cores.
#   scripts/motion_cap.sh
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
cargo build --release -q
out=target/motion_cap
mkdir -p "$out"
caps=(20 5 3)
runs=(
    "moving_camera|--scene scenes/moving_camera.toml --size 200x150 --frames 16|0 1"
    "creeping_camera|--scene scenes/creeping_camera.toml --size 200x150 --frames 40|0 1"
    "moving_lights|--scene scenes/moving_lights.toml --size 200x150 --frames 16|0 1"
    "moving_objects|--scene scenes/moving_objects.toml --size 200x150 --frames 16|0 1"
    "many_lights_moving|--scene scenes/many_lights_moving.toml --size 160x90 --frames 16|0 1"
    "moving_emitter|--scene scenes/moving_emitter.toml --size 200x200 --frames 8|0 1"
    "moving_cornell|--scene scenes/moving_cornell.toml --size 200x200 --frames 16|0 1"
    "many_emitters_moving|--scene scenes/many_emitters_moving.toml --size 320x180 --frames 16|0"
)
for r in "${runs[@]}"; do
    IFS='|' read -r name args seeds <<<"$r"
    for cap in "${caps[@]}"; do
        for seed in $seeds; do
            # shellcheck disable=SC2086
            target/release/restir $args --reference --seed "$seed" \
                --motion-temporal-cap "$cap" --out "$out/${name}_${cap}_$seed" >/dev/null 2>&1
        done
    done
done
python3 - "$out" "${caps[*]}" "${runs[@]}" <<'PY'
import json, statistics, sys
out, caps, runs = sys.argv[1], sys.argv[2].split(), sys.argv[3:]
def mean_error(d):
    frames = json.load(open(f"{out}/{d}/report.json"))["per_frame"][1:]
    return statistics.mean(f["rel_mse"] for f in frames), len(frames) + 1
print("| scene | " + " | ".join(f"cap {c}" for c in caps) + " | cap 5 / cap 20 |")
print("|---|" + "---:|" * (len(caps) + 1))
for r in runs:
    name, _, seeds = r.split("|")
    e = {c: statistics.mean(mean_error(f"{name}_{c}_{s}")[0] for s in seeds.split()) for c in caps}
    n = mean_error(f"{name}_{caps[0]}_{seeds.split()[0]}")[1]
    print(f"| {name} ({n} frames) | " + " | ".join(f"{e[c]:.4f}" for c in caps)
          + f" | {e['5'] / e['20']:.2f} |")
PY
