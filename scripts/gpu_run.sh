#!/usr/bin/env bash
# The real-GPU measurement (issue 12: the unbiased frame at 1920x1080 and its per-pass
# split, the benches, GPU = CPU per pass), prepared here and run in one call of the device
# tool, whose machines are bare, offline and lent for minutes:
#   scripts/gpu_run.sh prepare     here: builds, and copies into target/gpu/ the stripped
#                                  binaries (restir, benches passes and rays, test
#                                  gpu_vs_cpu; 33 MB) and the Vulkan loader's packages
#   device run: command "scripts/gpu_run.sh", carry ["target/gpu"], timeout_s 480
#                                  there: runs them (about 3-5 minutes), each step under its
#                                  own time limit, and leaves in $OUT summary.txt, the three
#                                  report.json files and all.tar.gz (every CSV, report and log)
# Without $OUT it writes to target/gpu_out/ (a run here, on lavapipe, tries the script).
set -uo pipefail
cd "$(dirname "$0")/.."
g=target/gpu

if [ "${1:-}" = prepare ]; then
    set -e
    cargo build --release -q
    cargo bench --no-run -q
    cargo test --test gpu_vs_cpu --no-run -q
    rm -rf "$g" && mkdir -p "$g/deb"
    exe() { # the newest executable cargo built for target $1 in profile folder $2
        ls -t target/$2/deps/$1-* | grep -v '\.d$' | head -n 1
    }
    cp target/release/restir "$g/restir"
    cp "$(exe passes release)" "$g/passes"
    cp "$(exe rays release)" "$g/rays"
    cp "$(exe gpu_vs_cpu debug)" "$g/gpu_vs_cpu"
    strip "$g"/restir "$g"/passes "$g"/rays "$g"/gpu_vs_cpu
    # Benches and tests find scenes/ through the path they were built in.
    pwd > "$g/built_in"
    git describe --always --dirty > "$g/commit"
    # The loaders the device tool's notes list (NVIDIA's Vulkan driver needs libglvnd's).
    o='-oAPT::Architecture=amd64 -oAPT::Architectures=amd64 -oDir::State::Lists=/tmp/amd64'
    mkdir -p /tmp/amd64/partial
    # shellcheck disable=SC2086
    apt-get $o update -qq >/dev/null
    # shellcheck disable=SC2086
    (cd "$g/deb" && apt-get $o download -q libvulkan1 libegl1 libglvnd0 libopengl0 libgl1 \
        libglx0 libgles2 >/dev/null 2>&1)
    ls "$g"/deb/libvulkan1_*.deb "$g"/deb/libglvnd0_*.deb
    du -sh "$g"
    echo "now: device run, command \"scripts/gpu_run.sh\", carry [\"$g\"], timeout_s 480"
    exit 0
fi

[ -x "$g/restir" ] || { echo "no $g/restir: run scripts/gpu_run.sh prepare here first" >&2; exit 2; }
out="${OUT:-target/gpu_out}"
size="${SIZE:-1920x1080}"
mkdir -p "$out"
res="$(mktemp -d)"
step() { # step NAME SECONDS COMMAND...: runs it, logs how it ended, goes on either way
    local name=$1 limit=$2
    shift 2
    echo "== $name: $*"
    timeout "$limit" "$@"
    echo "== $name: exit $?"
}
measure() {
    echo "gpu_run.sh: commit $(cat "$g/commit"), $(date -u +%FT%TZ)"
    command -v nvidia-smi >/dev/null && nvidia-smi -L
    if ! ldconfig -p | grep -q 'libvulkan\.so\.1'; then
        for f in "$g"/deb/*.deb; do dpkg -x "$f" /; done
        ldconfig
    fi
    local icd=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
    if ! ls /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json >/dev/null 2>&1 && [ -f "$icd" ]; then
        export VK_DRIVER_FILES="$icd"
    fi
    local built_in
    built_in="$(cat "$g/built_in")"
    if [ "$(pwd -P)" != "$built_in" ] && [ ! -e "$built_in" ]; then
        mkdir -p "$(dirname "$built_in")" && ln -s "$(pwd -P)" "$built_in"
    fi
    export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
    # The default (unbiased, pairwise MIS, temporal reuse), and with spatial reuse: 1/Z,
    # the biased 1/M and pairwise.
    for mode in default unbiased biased pairwise; do
        local flags=""
        [ $mode = unbiased ] && flags="--mis one-over-z --spatial"
        [ $mode = biased ] && flags="--biased --spatial"
        [ $mode = pairwise ] && flags="--spatial"
        # shellcheck disable=SC2086
        step "frames $mode" 90 "$g/restir" --frames 16 --size "$size" $flags --out "$res/$mode"
        cp "$res/$mode/report.json" "$out/$mode.json"
    done
    step "passes $size" 120 "$g/passes" --scene scenes/seed_checker.toml --size "$size"
    cp target/bench/passes.csv "$res/passes_seed_$size.csv"
    step "passes" 120 "$g/passes"
    cp target/bench/passes.csv "$res/passes.csv"
    step "rays" 180 "$g/rays" --repeats 3
    cp target/bench/rays.csv target/bench/rays_per_pass.csv "$res/"
    step "gpu_vs_cpu" 180 "$g/gpu_vs_cpu" --test-threads 4
    python3 - "$res" "$size" <<'PY' | tee "$out/summary.txt"
import json, os, sys
res, size = sys.argv[1:]
for mode in ("default", "unbiased", "biased", "pairwise"):
    try:
        r = json.load(open(os.path.join(res, mode, "report.json")))
    except OSError:
        print(f"{mode}: no report")
        continue
    frames = r["per_frame"][1:] or r["per_frame"]
    median = lambda v: sorted(v)[len(v) // 2]
    split = " ".join(f"{p}={median([f['passes_ms'][p] for f in frames]):.3f}"
                     for p in sorted(frames[0]["passes_ms"]))
    print(f"{mode} {size}: median frame {r['median_frame_ms']:.3f} ms; median passes (ms): {split}")
PY
}
measure 2>&1 | tee "$res/log.txt"
tar -czf "$out/all.tar.gz" -C "$res" --exclude='*.exr' --exclude='*.png' .
echo "-> $out"
