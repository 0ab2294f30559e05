#!/usr/bin/env bash
# The test command: makes sure a Vulkan driver is present (Mesa's lavapipe, a CPU Vulkan,
# when the machine has none) and the glTF sample models (assimp-testmodels), then runs
# every test, the heavy statistical ones included.
# GPU tests fail, not skip, without one.
set -euo pipefail
cd "$(dirname "$0")/.."

have_vulkan() {
    # grep reads all of ldconfig's list (with -q it would stop early, ldconfig would die of
    # SIGPIPE and pipefail would call the driver missing); any one driver manifest will do
    # (`ls` of both folders' globs failed where one was empty).
    ldconfig -p 2>/dev/null | grep 'libvulkan\.so\.1' >/dev/null || return 1
    for icd in /usr/share/vulkan/icd.d/*.json /etc/vulkan/icd.d/*.json; do
        [ -e "$icd" ] && return 0
    done
    return 1
}

if ! have_vulkan; then
    echo "test.sh: no Vulkan driver found; installing Mesa's lavapipe (mesa-vulkan-drivers)"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq mesa-vulkan-drivers >/dev/null
fi

# The glTF sample models that scenes/engine.toml and tests/gltf_scene.rs read (Debian's
# assimp-testmodels: 2CylinderEngine among them).
if [ ! -d /usr/share/assimp/models ]; then
    echo "test.sh: no /usr/share/assimp/models; installing assimp-testmodels"
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq assimp-testmodels >/dev/null
fi

# Mesa's window-system code complains on stderr when this is unset; compute needs no window.
export XDG_RUNTIME_DIR="${XDG_RUNTIME_DIR:-$(mktemp -d)}"
log="$(mktemp)"
status=0
# The heavy statistical runs (`#[ignore = "heavy ..."]`: verify of every unbiased mode on
# each scene, and at every frame of each animation) run here too; a plain `cargo test`
# leaves them out to stay quick.
cargo test --workspace --no-fail-fast "$@" -- --include-ignored 2>&1 | tee "$log" || status=$?
# `cargo test` does not build the benches: check that they still compile (a changed
# shared struct broke `cargo bench` once without a failing test).
cargo test --workspace --benches --no-run -q 2>&1 | tail -n 20 || status=$?
# The product's build has no deliberately broken estimators (restir-frame's `defects`
# feature is the tests' only): a release binary refuses `--defect`.
if cargo build --release -q 2>&1 | tail -n 20; then
    refusal="$(target/release/restir --defect scale-image --backend cpu --size 8x8 \
        --out "$(mktemp -d)/out" 2>&1 >/dev/null)" && code=0 || code=$?
    if [ "$code" -ne 2 ] || ! grep -q "defects" <<<"$refusal"; then
        echo "test.sh: the release build took --defect (exit $code): $refusal"
        status=1
    else
        echo "test.sh: the release build refuses --defect: $refusal"
    fi
else
    status=1
fi
# One closing line over every test binary (cargo prints one result line per binary).
awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
     END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
rm -f "$log"
exit "$status"
