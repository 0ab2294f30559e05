#!/usr/bin/env bash
# `cargo bench --bench passes` as docs/results.md's tables: WHAT = passes (per-pass GPU
# times, median of 16 frames after 2 warm-up, of the seed scene at 800x600 and
# many_lights at 640x360 with power and presampled light sampling, biased and unbiased,
# with the CPU twin's frame beside them; about 4 minutes) or scaling (`-- --scaling`: the
# frame against lights, triangles and pixels; its plots copied to docs/images; about
# 6 minutes). Lavapipe on 2 cores: compare cells of one run.
#   scripts/bench_tables.sh passes|scaling
set -euo pipefail
cd "$(dirname "$0")/.."
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
what="${1:?usage: scripts/bench_tables.sh passes|scaling}"
case "$what" in
    passes) cargo bench -q --bench passes >&2 ;;
    scaling)
        cargo bench -q --bench passes -- --scaling >&2
        cp target/bench/scaling_lights.png target/bench/scaling_triangles.png docs/images/ ;;
    *) echo "bench_tables.sh: WHAT is passes or scaling, not '$what'" >&2; exit 2 ;;
esac
python3 - "$what" <<'PY'
import csv, sys
what = sys.argv[1]
rows = list(csv.DictReader(open(f"target/bench/{what}.csv")))
if what == "passes":
    cols = []
    for r in rows:
        c = (r["scene"], r["light_sampler"], r["mode"])
        if c not in cols:
            cols.append(c)
    names = []
    for r in rows:
        if r["row"] not in names and (r["row"] == "frame (cpu twin)" or "cpu twin" not in r["row"]):
            names.append(r["row"])
    # Passes in frame order (a pass only some cases run first appears in a later case).
    order = ["gbuffer", "presample_lights", "initial_ris", "visibility", "temporal_reuse",
             "spatial_reuse", "shade", "frame (gpu)", "frame (cpu twin)"]
    names.sort(key=lambda n: order.index(n) if n in order else len(order))
    cell = {(r["scene"], r["light_sampler"], r["mode"], r["row"]): r for r in rows}
    head = " | ".join(f"{s} {w} {m}" if s != "seed_checker" else f"seed {m}" for s, w, m in cols)
    print(f"| pass | {head} |")
    print("|---|" + "---:|" * len(cols))
    for n in names:
        v = [cell.get(c + (n,)) for c in cols]
        print(f"| {n} | " + " | ".join(f"{float(x['median_ms']):.1f}" if x else "-" for x in v) + " |")
    v = [cell.get(c + ("frame (gpu)",)) for c in cols]
    print("| Mpix/s (GPU) | " + " | ".join(x["mpix_per_s"] if x else "-" for x in v) + " |")
else:
    def ms(axis, count, sampler, key="frame_ms"):
        for r in rows:
            if r["axis"] == axis and int(r["count"]) == count and r["light_sampler"] == sampler:
                return float(r[key]) if r[key] else None
        return None
    f = lambda v: "-" if v is None else f"{v:.1f}"
    counts = sorted({int(r["count"]) for r in rows if r["axis"] == "lights"})
    print("| lights (640x360) | " + " | ".join(f"{c:,}" for c in counts) + " | 4k -> 1M |")
    print("|---|" + "---:|" * (len(counts) + 1))
    for s in ["power", "presampled"]:
        fr = [ms("lights", c, s) for c in counts]
        ratio = f"{ms('lights', 1 << 20, s) / ms('lights', 4096, s):.2f}x"
        print(f"| frame ms, {s} | " + " | ".join(f(v) for v in fr) + f" | {ratio} |")
        ris = [ms("lights", c, s, "initial_ris_ms") for c in counts]
        pre = [ms("lights", c, s, "presample_lights_ms") for c in counts]
        cells = [f(a) + (f" (+{b:.1f})" if b else "") for a, b in zip(ris, pre)]
        label = "initial_ris ms" + (" (+ presample_lights)" if s == "presampled" else "")
        print(f"| {label}, {s} | " + " | ".join(cells) + " | |")
    print()
    tris = sorted({int(r["count"]) for r in rows if r["axis"] == "triangles"})
    print("| triangles (640x360, presampled) | " + " | ".join(f"{c:,}" for c in tris) + " |")
    print("|---|" + "---:|" * len(tris))
    for key, label in [("frame_ms", "frame ms"), ("gbuffer_ms", "gbuffer ms"), ("visibility_ms", "visibility ms")]:
        print(f"| {label} | " + " | ".join(f(ms("triangles", c, "presampled", key)) for c in tris) + " |")
    print()
    px = sorted({(int(r["count"]), r["width"], r["height"]) for r in rows if r["axis"] == "pixels"})
    print("| pixels (seed scene, uniform) | " + " | ".join(f"{w}x{h}" for _, w, h in px) + " |")
    print("|---|" + "---:|" * len(px))
    print("| frame ms | " + " | ".join(f(ms("pixels", c, "uniform")) for c, _, _ in px) + " |")
PY
