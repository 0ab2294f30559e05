#!/usr/bin/env python3
"""How often `restir verify` fails an estimator that is correct: the check repeated on
SETS independent seed sets (set j starts at seed 1,000,000 + j * 65,536, so no two share a
run), on the CPU twin, two at a time. Prints one Markdown table row per case, with the
share that failed, its one-sided 95% upper bound (Clopper-Pearson), the runs the checks
took (verify adds runs to a failing check, up to --max-runs) and what the failures named.

  scripts/false_alarms.py SETS CASE...      a CASE is `NAME: verify flags`
  scripts/false_alarms.py SETS --tests      the unbiased cases the tests check (still)
  scripts/false_alarms.py SETS --motion     those of tests/motion.rs (every frame)
  scripts/false_alarms.py SETS --defects    the broken estimators: how often they fail

It builds the binary it runs (cargo build --release; for --defects the tests' build,
target/debug/restir, which has restir-frame's `defects` feature), unless BIN names one."""

import collections
import concurrent.futures
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

BIN = os.environ.get("BIN", "")
STRIDE = 65536

# The unbiased modes of tests/verify.rs (its `combinations`, radius 30 px per 800 px,
# at least 2) and of tests/motion.rs, at the tests' sizes, frames and runs.
MODES = [
    ("RIS only", "--ris-only", 1),
    ("temporal only", "--no-spatial", 4),
    ("spatial only, n = 1", "--spatial --no-temporal", 1),
    ("spatial only, n = 3", "--spatial --no-temporal --spatial-iterations 3", 1),
    ("temporal + spatial", "--spatial", 8),
    ("balance heuristic", "--spatial --mis balance", 4),
    ("pairwise MIS", "--spatial --mis pairwise", 4),
    ("1/Z, reuse visibility", "--spatial --reuse-visibility", 4),
]
STILL = [
    ("seed_checker", "64x48"),
    ("bunny", "64x48"),
    ("cornell_box", "48x48"),
    ("bias_edges", "96x72"),
]


# tests/verify.rs: many_emitters (RIS only, temporal only and pairwise MIS, each with
# the presampled and the tree sampler) and many_lights (RIS only and temporal + spatial,
# each with the power, presampled and tree samplers), 128 runs at 64x36.
MANY = [
    ("many_emitters", "RIS only", "--ris-only", 1, "2.4", ["presampled", "tree"]),
    ("many_emitters", "temporal only", "--no-spatial", 4, "2.4", ["presampled", "tree"]),
    ("many_emitters", "pairwise MIS", "--spatial --mis pairwise", 4, "2.4", ["presampled", "tree"]),
    ("many_lights", "RIS only", "--ris-only", 1, "3", ["power", "presampled", "tree"]),
    ("many_lights", "temporal + spatial", "--spatial", 4, "3", ["power", "presampled", "tree"]),
]
# Long tails at fewer runs than the tests take: the cases (at most STRESS_SETS
# seed sets: a failing set of the second renders 512 runs of 8 frames at 128x96).
STRESS_SETS = 30
STRESS = [
    (
        "many_lights 64x36, RIS only, power, 32 runs",
        "--scene scenes/many_lights.toml --size 64x36 --ris-only --light-sampler power --runs 32 --frames 1",
    ),
    (
        "moving_lights 128x96, 1/Z temporal + spatial, 32 runs x 8 frames",
        "--scene scenes/moving_lights.toml --size 128x96 --mis one-over-z --spatial "
        "--spatial-radius 5 --runs 32 --frames 8",
    ),
]
SEED96 = "--scene scenes/seed_checker.toml --size 96x72 --mis one-over-z --spatial --spatial-radius 4 --light-sampler uniform"
EDGES = "--scene scenes/bias_edges.toml --size 96x72 --mis one-over-z --spatial --spatial-radius 4 --light-sampler uniform"
MOVING = "--scene scenes/moving_lights.toml --size 32x24 --mis one-over-z --spatial --spatial-radius 5 --runs 128 --frames 16"
# tests/motion.rs: every frame of each moving scene at 32x24 (unbiased(): 1/Z, radius 5,
# temporal + spatial), each frame against its own reference; a set fails if any frame
# does. (The test of the light list in file order is left out: it renders a reordered copy.)
MOTION_BASE = "--size 32x24 --light-sampler uniform --spatial-radius 5"
MOTION = [
    ("moving_camera", "1/Z", "--mis one-over-z --spatial", 384),
    ("moving_camera", "pairwise, disocclusion boost 12", "--mis pairwise --spatial --disocclusion-neighbors 12", 384),
    ("moving_camera", "1/Z temporal only", "--mis one-over-z --no-spatial", 384),
    ("moving_lights", "1/Z", "--mis one-over-z --spatial", 384),
    ("moving_lights", "pairwise", "--mis pairwise --spatial", 384),
    ("moving_lights", "balance", "--mis balance --spatial", 384),
    ("moving_lights", "pairwise temporal only", "--mis pairwise --no-spatial", 384),
    ("moving_objects", "1/Z", "--mis one-over-z --spatial", 384),
    ("moving_objects", "pairwise, permutation sampling", "--mis pairwise --spatial --temporal-permutation", 384),
    ("moving_objects", "pairwise", "--mis pairwise --spatial", 384),
    ("moving_emitter", "1/Z", "--mis one-over-z --spatial", 1536),
    ("moving_emitter", "pairwise", "--mis pairwise --spatial", 384),
]


def motion_cases():
    return [
        (
            f"{scene} 32x24, {name}, {runs} runs",
            f"--scene scenes/{scene}.toml {MOTION_BASE} --runs {runs} {flags}",
        )
        for scene, name, flags, runs in MOTION
    ]


# The tests' defects (tests/verify.rs, tests/motion.rs), at their sizes and runs (the
# power test takes at most twice its 176, the others the default).
DEFECTS = [
    ("the image x 1.005 (scale-image)", f"{SEED96} --runs 176 --max-runs 352 --frames 2 --defect scale-image"),
    ("the top-left block x 1.05 (scale-region)", f"{SEED96} --runs 176 --max-runs 352 --frames 2 --defect scale-region"),
    ("three tiles x 1.2 (scale-tiles)", f"{SEED96} --runs 32 --frames 4 --defect scale-tiles"),
    (
        "one side of the emitter x 1.05 (emitter-side, Cornell box 48x48)",
        "--scene scenes/cornell_box.toml --size 48x48 --mis one-over-z --spatial --spatial-radius 2 "
        "--light-sampler uniform --runs 32 --frames 4 --defect emitter-side",
    ),
    ("reuse without the neighbour's W (no-neighbor-w)", f"{EDGES} --runs 32 --frames 4 --defect no-neighbor-w"),
    ("Z without visibility (z-without-visibility)", f"{EDGES} --runs 32 --frames 4 --defect z-without-visibility"),
    ("the biased 1/M mode (--biased)", f"{EDGES.replace('--mis one-over-z ', '')} --runs 32 --frames 4 --biased"),
    (
        "the previous target at the current surface (prev-target-at-current, moving_lights 32x24, 16 frames)",
        f"{MOVING} --defect prev-target-at-current",
    ),
]


def mis_of(flags):
    """The tests' 1/Z, unless the mode names its MIS."""
    return "" if "--mis" in flags else "--mis one-over-z "


def test_cases():
    cases = []
    for scene, size in STILL:
        w = int(size.split("x")[0])
        radius = max(2.0, 30.0 * w / 800.0)
        for name, flags, frames in MODES:
            cases.append(
                (
                    f"{scene} {size}, {name}",
                    f"--scene scenes/{scene}.toml --size {size} {mis_of(flags)}"
                    f"--light-sampler uniform --spatial-radius {radius:g} --runs 32 "
                    f"--frames {frames} {flags}",
                )
            )
    for scene, name, flags, frames, radius, samplers in MANY:
        for sampler in samplers:
            cases.append(
                (
                    f"{scene} 64x36, {name}, {sampler}",
                    f"--scene scenes/{scene}.toml --size 64x36 {mis_of(flags)}"
                    f"--light-sampler {sampler} --spatial-radius {radius} --runs 128 "
                    f"--frames {frames} {flags}",
                )
            )
    return cases + STRESS


def run_one(args, seed, work):
    out = os.path.join(work, str(seed))
    cmd = [BIN, "verify", *args.split(), "--backend", "cpu", "--seed", str(seed), "--out", out]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode not in (0, 3):
        sys.exit(f"false_alarms.py: {' '.join(cmd)} exited {p.returncode}:\n{p.stderr}")
    with open(os.path.join(out, "verify.json")) as f:
        v = json.load(f)
    shutil.rmtree(out)
    reports = v.get("per_frame", [v])
    reasons = [r for rep in reports for r in rep["reasons"]]
    return v["verdict"], max(rep["runs"] for rep in reports), reasons, seed


def kind(reason):
    for pattern, name in [
        ("energy ratio", "energy"),
        ("^block", "block"),
        ("tiles of", "tiles"),
        ("a tile|tile \\(", "one tile"),
        ("stay black|lack .*of the energy", "unlit"),
        ("one value", "constant"),
        ("NaN", "NaN"),
    ]:
        if re.search(pattern, reason):
            return name
    return "other"


def upper95(k, n):
    """One-sided 95% Clopper-Pearson upper bound on a rate seen k times in n."""
    lo, hi = k / n, 1.0
    for _ in range(60):
        mid = (lo + hi) / 2
        # P(X <= k) for X ~ Binomial(n, mid)
        p, term = 0.0, (1 - mid) ** n
        for i in range(k + 1):
            p += term
            term *= (n - i) / (i + 1) * mid / (1 - mid) if mid < 1 else 0
        lo, hi = (mid, hi) if p > 0.05 else (lo, mid)
    return hi


def measure(name, args, sets):
    work = tempfile.mkdtemp(prefix="restir-false-alarms-")
    seeds = [1_000_000 + j * STRIDE for j in range(sets)]
    with concurrent.futures.ThreadPoolExecutor(2) as pool:
        results = list(pool.map(lambda s: run_one(args, s, work), seeds))
    shutil.rmtree(work, ignore_errors=True)
    fails = [r for r in results if r[0] != "PASS"]
    kinds = collections.Counter(x for r in fails for x in set(map(kind, r[2])))
    runs = [r[1] for r in results]
    named = ", ".join(f"{k} {n}" for k, n in kinds.most_common()) or "-"
    for _, used, reasons, seed in fails:
        print(f"{name}: --seed {seed} failed at {used} runs: {reasons}", file=sys.stderr)
    print(
        f"| {name} | {len(fails)} of {sets} | {100 * len(fails) / sets:.1f}% "
        f"| {100 * upper95(len(fails), sets):.1f}% | {sum(runs) / sets:.0f} / {max(runs)} "
        f"| {named} |",
        flush=True,
    )
    return len(fails)


def main():
    if len(sys.argv) < 3 or not sys.argv[1].isdigit():
        sys.exit(__doc__)
    global BIN
    defects = sys.argv[2] == "--defects"
    if not BIN:
        build = ["cargo", "build", "--release", "-q"]
        if defects:
            build = ["cargo", "test", "--no-run", "-q", "--test", "cli"]
        subprocess.run(build, check=True)
        BIN = "target/debug/restir" if defects else "target/release/restir"
    sets = int(sys.argv[1])
    named = {"--tests": test_cases(), "--motion": motion_cases(), "--defects": DEFECTS}
    cases = named.get(sys.argv[2]) or [c.split(":", 1) for c in sys.argv[2:]]
    print(f"verify on {sets} independent seed sets per case (CPU twin; `{' '.join(sys.argv)}`):")
    print()
    print("| case (verify flags in the script) | failed | rate | 95% upper bound | runs mean / max | failures named |")
    print("|---|---|---|---|---|---|")
    for name, args in cases:
        stress = any(name == n for n, _ in STRESS)
        measure(name.strip(), args.strip(), min(sets, STRESS_SETS) if stress else sets)


if __name__ == "__main__":
    main()
