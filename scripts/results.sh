#!/usr/bin/env bash
# Regenerates the measured tables of docs/results.md and the README: every block between
# `<!-- results.sh NAME -->` and `<!-- /results.sh NAME -->` becomes the table lines (and
# only those) of its command's output, run now, under a line naming the command, the
# date and the commit, in every file that has the block. Each command is one of the
# measurement scripts. Everything takes about 5 hours on 2 cores; name blocks to rerun
# only those.
#   scripts/results.sh [NAME...]   (default: every block)
set -euo pipefail
cd "$(dirname "$0")/.."
declare -A cmd=(
    [readme_seed]="scripts/readme_seed.sh"
    [default_mode]="scripts/default_mode.sh"
    [point_ris]="scripts/point_ris.sh"
    [motion_cap]="scripts/motion_cap.sh"
    [light_tree]="scripts/light_tree.sh"
    [fast_paths]="scripts/fast_paths.sh"
    [frame_cost]="scripts/frame_cost.sh 3"
    [frame_cost_spatial]="scripts/frame_cost.sh 3 --spatial"
    [rays]="scripts/rays.sh 3"
    [sky_cost]="scripts/sky_cost.sh 8"
    [bench_passes]="scripts/bench_tables.sh passes"
    [bench_scaling]="scripts/bench_tables.sh scaling"
    [accumulate]="scripts/accumulate.sh"
    [bias_table]="scripts/bias_table.sh"
    [motion_artefacts]="scripts/motion_artefacts.sh"
    [area_lights]="scripts/area_lights.sh"
    [verify_false_alarms]="python3 scripts/false_alarms.py 100 --tests"
    [verify_false_alarms_motion]="python3 scripts/false_alarms.py 100 --motion"
    [verify_power]="python3 scripts/false_alarms.py 10 --defects"
    [sweep_seed]="scripts/sweep.sh seed"
    [sweep_many_lights]="scripts/sweep.sh many_lights"
    [sweep_many_emitters]="scripts/sweep.sh many_emitters"
    [sweep_many_moving]="scripts/sweep.sh many_moving"
    [sweep_many_moving_boost]="scripts/sweep.sh many_moving_boost"
    [mitsuba_cornell]="python3 scripts/mitsuba/compare.py --scene scenes/cornell_box.toml --size 128x128 --gt-spp 16384 --frames 1,2,4,8,16,32,64,128,256 --spp 1,2,4,8,16,32,64,128,256,512,1024,2048 --configs default,cap20,accumulate"
    [mitsuba_seed]="python3 scripts/mitsuba/compare.py --scene scenes/seed_checker.toml --size 320x240 --gt-spp 8192 --frames 1,2,4,8,16,32,64,128 --configs default,cap20,accumulate"
    [mitsuba_many_emitters]="python3 scripts/mitsuba/compare.py --scene scenes/many_emitters.toml --size 320x180 --gt-spp 4096 --frames 1,2,4,8,16,32,64 --spp 1,2,4,8,16,32,64,128,256,512 --configs default,cap20,accumulate"
    [mitsuba_motion_camera]="python3 scripts/mitsuba/motion.py --scene scenes/moving_camera.toml --size 200x150"
    [mitsuba_motion_emitter]="python3 scripts/mitsuba/motion.py --scene scenes/moving_emitter.toml --size 200x200"
    [mitsuba_motion_cornell]="python3 scripts/mitsuba/motion.py --scene scenes/moving_cornell.toml --size 200x200"
    [mitsuba_motion_many_emitters]="python3 scripts/mitsuba/motion.py --scene scenes/many_emitters_moving.toml --size 320x180 --spp 1,2,4,8,16,32,64,128"
    [mitsuba_motion_many_lights]="python3 scripts/mitsuba/motion.py --scene scenes/many_lights_moving.toml --size 320x180 --gt restir --spp 1,4,16,64,256"
)
# The Mitsuba blocks need `pip install mitsuba numpy OpenEXR` and Debian's libllvm19.
order=(readme_seed default_mode point_ris motion_cap light_tree fast_paths frame_cost frame_cost_spatial rays sky_cost
    accumulate bias_table bench_passes bench_scaling motion_artefacts area_lights
    verify_false_alarms verify_false_alarms_motion verify_power sweep_seed
    sweep_many_lights sweep_many_emitters sweep_many_moving sweep_many_moving_boost
    mitsuba_cornell mitsuba_seed mitsuba_many_emitters mitsuba_motion_camera
    mitsuba_motion_emitter mitsuba_motion_cornell mitsuba_motion_many_emitters
    mitsuba_motion_many_lights)
names=("$@")
[ ${#names[@]} -gt 0 ] || names=("${order[@]}")
commit="$(git rev-parse --short HEAD 2>/dev/null || echo unknown)"
for name in "${names[@]}"; do
    [ -n "${cmd[$name]:-}" ] || { echo "results.sh: no block '$name' (${order[*]})" >&2; exit 2; }
    echo "results.sh: $name: ${cmd[$name]}"
    output="$(mktemp)"
    eval "${cmd[$name]}" | tee "$output"
    python3 - "$name" "${cmd[$name]}" "$commit" "$output" <<'PY'
import datetime, sys
name, command, commit, output = sys.argv[1:5]
# The table lines; tables apart in the output stay apart (a blank line between them).
table, gap = [], False
for l in open(output).read().splitlines():
    if l.startswith("|"):
        if gap and table:
            table.append("")
        table.append(l)
        gap = False
    else:
        gap = True
begin, end = f"<!-- results.sh {name} -->", f"<!-- /results.sh {name} -->"
stamp = f"<!-- {command}, {datetime.date.today()}, commit {commit} -->"
if not table:
    sys.exit(f"results.sh: {name}: its command printed no table")
found = False
for path in ["README.md", "docs/results.md"]:
    text = open(path).read()
    if begin not in text:
        continue
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    open(path, "w").write(head + begin + "\n" + stamp + "\n" + "\n".join(table) + "\n" + end + tail)
    print(f"results.sh: {name}: {len(table)} table lines into {path}")
    found = True
if not found:
    sys.exit(f"results.sh: no {begin} in README.md or docs/results.md")
PY
    rm -f "$output"
done
