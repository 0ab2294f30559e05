#!/usr/bin/env bash
# Two or more builds, alternating: each renders the same frames in turn, ROUNDS times, and
# prints its median frame and each pass's fastest frame after the first (report.json's
# per_frame[].passes_ms). On this shared machine a 10% change shows in the fastest frames
# of alternating runs, not in one run's medians. Save a build first, e.g.
#   cp target/release/restir /tmp/before; (change, cargo build --release)
#   scripts/ab_passes.sh "--unbiased --scene scenes/bunny.toml" /tmp/before target/release/restir
# The last lines: each build's fastest frame per pass over every round, and their sum.
# Environment: ROUNDS (2), FRAMES (10).
set -euo pipefail
cd "$(dirname "$0")/.."
[ $# -ge 2 ] || { echo "usage: $0 \"RESTIR ARGS\" BUILD [BUILD...]" >&2; exit 2; }
args="$1"
shift
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
out="$(mktemp -d)"
trap 'rm -rf "$out"' EXIT
for _ in $(seq "${ROUNDS:-2}"); do
    for b in "$@"; do
        # shellcheck disable=SC2086
        "$b" --frames "${FRAMES:-10}" $args --out "$out/run" >"$out/log" 2>&1 \
            || { echo "$b failed:"; tail -3 "$out/log"; exit 1; }
        python3 - "$out/run/report.json" "$b" <<'PY' | tee -a "$out/rounds"
import json, sys
r = json.load(open(sys.argv[1]))
frames = r["per_frame"][1:] or r["per_frame"]
passes = sorted(frames[0]["passes_ms"])
fastest = " ".join(f"{p}={min(f['passes_ms'][p] for f in frames):.3f}" for p in passes)
print(f"{sys.argv[2]}: frame {r['median_frame_ms']:.0f} ms (median); fastest: {fastest}")
PY
    done
done
# Each build's fastest frame per pass over all rounds, and their sum: the line to compare
# on a busy machine (a round that ran while something else did only raises its own).
python3 - "$out/rounds" <<'PY'
import collections, re, statistics, sys
best = collections.defaultdict(dict)
for line in open(sys.argv[1]):
    m = re.match(r"(\S+): frame .*fastest: (.*)", line)
    for kv in m.group(2).split() if m else []:
        k, v = kv.split("=")
        best[m.group(1)][k] = min(best[m.group(1)].get(k, float("inf")), float(v))
for b, d in best.items():
    print(f"best of rounds, {b}: " + " ".join(f"{k}={v:.1f}" for k, v in sorted(d.items()))
          + f"; sum {sum(d.values()):.1f} ms")
# Each build's time over the first build's in the same round, the median over rounds:
# the machine's speed drifts by 1.5x within minutes, and a ratio of neighbouring runs
# cancels most of it where the best of rounds can catch one build in a fast stretch.
rounds = collections.defaultdict(list)
for line in open(sys.argv[1]):
    m = re.match(r"(\S+): frame .*fastest: (.*)", line)
    if m:
        rounds[m.group(1)].append(dict((k, float(v)) for k, v in (kv.split("=") for kv in m.group(2).split())))
first, *others = list(rounds)
for b in others:
    ratio = {}
    for k in rounds[first][0]:
        r = [y[k] / x[k] for x, y in zip(rounds[first], rounds[b]) if x[k] > 0.05 and k in y]
        if r:
            ratio[k] = statistics.median(r)
    print(f"median of rounds' ratios, {b} / {first}: " + " ".join(f"{k}={v:.3f}" for k, v in sorted(ratio.items())))
PY
