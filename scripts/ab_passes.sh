#!/usr/bin/env bash
# Two or more builds, alternating: each renders the same frames in turn, ROUNDS times, and
# prints its median frame and each pass's fastest frame after the first (report.json's
# per_frame[].passes_ms). On this shared machine a 10% change shows in the fastest frames
# of alternating runs, not in one run's medians. Save a build first, e.g.
#   cp target/release/restir /tmp/before; (change, cargo build --release)
#   scripts/ab_passes.sh "--unbiased --scene scenes/bunny.toml" /tmp/before target/release/restir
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
        python3 - "$out/run/report.json" "$b" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
frames = r["per_frame"][1:] or r["per_frame"]
passes = sorted(frames[0]["passes_ms"])
fastest = " ".join(f"{p}={min(f['passes_ms'][p] for f in frames):.1f}" for p in passes)
print(f"{sys.argv[2]}: frame {r['median_frame_ms']:.0f} ms (median); fastest: {fastest}")
PY
    done
done
