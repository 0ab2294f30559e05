#!/usr/bin/env python3
"""Equal time per frame under motion: restir's animation against Mitsuba 3 rendering each
frame afresh (as a user without temporal reuse would), on one animated scene.

Usage:
    scripts/mitsuba/motion.py --scene scenes/moving_camera.toml [--size WxH]
        [--from 2] [--spp 1,2,4,8,16,32,64] [--reps 2] [--gt mitsuba|restir]
        [--gt-spp 1024] [--gt-batches 8]
        [--variant llvm_ad_rgb] [--restir target/release/restir] [--restir-arg=...] [--out DIR]
        [--mitsuba-from DIR/results.json]

What it does (the same pixel-centre rays as scripts/mitsuba/compare.py, whose functions
it uses):
  1. for every frame F of the animation, converts the scene at F (convert.py) and renders
     a converged Mitsuba image of it, that frame's ground truth (cached in DIR/gt_F.npz);
     with `--gt restir`, restir's exact reference of each frame instead (`--reference
     --frames-exr`: frames/NNNN_reference.exr), for scenes of point lights only, where it
     is a sum over the lights with no noise: 1,024 Mitsuba spp of uniform light sampling
     over scenes/many_lights_moving.toml's 4,096 lights are themselves dominated by rare
     bright samples;
  2. runs restir over the whole animation (`--frames N --frames-exr`, seeds 0..reps-1) and
     measures each frame's relMSE against its ground truth, from frame --from on (1-based;
     frame 1 has no history); restir's time per frame is the mean of those frames' ms
     (report.json, GPU timestamps), the minimum over the runs;
  3. renders every frame with Mitsuba at each --spp (one frame's scene loaded at a time,
     its kernels compiled first), its time per frame the mean over the same frames, the
     minimum over --reps rounds (`--mitsuba-from`: the Mitsuba rows of an earlier run's
     results.json instead, of the same scene, size, frames, ground truth and variant, so
     that restir configurations are compared against one Mitsuba run in minutes; written
     to DIR/reused.json and DIR/reused.md, leaving that run's files whole; the table's
     first line says so);
  4. prints the match: the Mitsuba spp whose mean relMSE over those frames equals restir's
     (relMSE ~ 1/spp interpolated as compare.py does), the time per frame it takes, and
     the speed-up, Mitsuba's time per frame over restir's (above 1 restir is faster at
     equal error per frame).

relMSE is compare.py's (luminance, restir_eval::error_metrics's); each frame's ground
truth noise is subtracted before the mean. Writes DIR/results.json and DIR/table.md (DIR
defaults to out/mitsuba/motion_<scene>_<W>x<H>). A benchmark, not a test.
"""

import argparse
import gc
import json
import os
import sys
import time

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import compare  # noqa: E402
import convert  # noqa: E402


def frame_scene(mi, a, f):
    sc = convert.read_scene(a.scene, f)
    d = convert.for_load_dict(convert.mitsuba_dict(a.scene, a.size, frame=f, scene=sc,
                                                   mesh_dir=os.path.join(a.out, "meshes")), mi)
    return mi.load_dict(d)


def ground_truths(mi, dr, a, n):
    """Per frame (mean image, its relMSE noise): compare.py's ground truth of each frame's
    scene, cached per frame (DIR/gt_F.npz)."""
    out = []
    for f in range(n):
        key = "|".join([compare.file_hash(a.scene), f"frame{f}", f"{a.size}", f"{a.gt_spp}",
                        f"{a.gt_batches}", mi.__version__, a.variant])
        scene = frame_scene(mi, a, f)
        mean, se, _ = compare.ground_truth(mi, dr, scene, a, key, cache=os.path.join(a.out, f"gt_{f}.npz"),
                                           seed=1_000_003 + 104_729 * f)
        del scene
        gc.collect()
        eps = compare.REL_MSE_EPS * compare.lum(mean).mean() ** 2
        out.append((mean, float(np.mean(se ** 2 / (compare.lum(mean) ** 2 + eps)))))
    return out


def restir_truths(a, n):
    """Per frame (restir's exact reference, noise 0): point lights only."""
    sc = convert.read_scene(a.scene)
    if any(m["emission"] is not None for m in sc["materials"].values()):
        compare.die(f"{a.scene}: --gt restir needs a scene of point lights (its reference of "
                    "emissive triangles is Monte Carlo)")
    out = os.path.join(a.out, "restir_gt")
    compare.run_restir(a, out, n, ["--frames-exr"], reference=True)
    return [(compare.read_exr(os.path.join(out, "frames", f"{f + 1:04}_reference.exr")), 0.0)
            for f in range(n)]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--scene", required=True)
    ap.add_argument("--size", type=convert.parse_size)
    ap.add_argument("--from", dest="first", type=int, default=2, help="first frame measured (1-based)")
    ap.add_argument("--spp", type=compare.parse_list, default=compare.parse_list("1,2,4,8,16,32,64"))
    ap.add_argument("--reps", type=int, default=2)
    ap.add_argument("--gt", choices=["mitsuba", "restir"], default="mitsuba",
                    help="ground truth: converged Mitsuba images, or restir's exact references")
    ap.add_argument("--gt-spp", type=int, default=1024)
    ap.add_argument("--gt-batches", type=int, default=8)
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--restir", default="target/release/restir")
    ap.add_argument("--restir-arg", action="append", default=[], help="extra restir argument (repeatable)")
    ap.add_argument("--out")
    ap.add_argument("--mitsuba-from", help="an earlier run's results.json: its Mitsuba rows, not rendered again")
    a = ap.parse_args()
    try:
        sc = convert.read_scene(a.scene)
    except (convert.ConvertError, OSError, KeyError) as e:
        compare.die(f"{a.scene}: {e}")
    if not sc["animated"]:
        compare.die(f"{a.scene}: not animated; scripts/mitsuba/compare.py compares still scenes")
    import tomllib
    n = int(tomllib.load(open(a.scene, "rb"))["animation"]["frames"])
    if not 1 <= a.first <= n:
        compare.die(f"--from {a.first}: the animation has frames 1 to {n}")
    a.size = a.size or sc["size"]
    stem = os.path.splitext(os.path.basename(a.scene))[0]
    a.out = a.out or os.path.join("out", "mitsuba", f"motion_{stem}_{a.size[0]}x{a.size[1]}")
    os.makedirs(a.out, exist_ok=True)
    earlier = earlier_mitsuba(a, n) if a.mitsuba_from else None
    mi, dr = compare.load_mitsuba(a.variant)
    gts = ground_truths(mi, dr, a, n) if a.gt == "mitsuba" else restir_truths(a, n)
    measured = range(a.first - 1, n)

    # restir: the whole animation per run.
    r_err, r_ms = [], []
    for seed in range(a.reps):
        out = os.path.join(a.out, "runs", f"restir_{seed}")
        report, _, _ = compare.run_restir(a, out, n, ["--frames-exr"], seed=seed)
        errs = []
        for f in measured:
            img = compare.read_exr(os.path.join(out, "frames", f"{f + 1:04}.exr"))
            errs.append(compare.rel_mse(img, gts[f][0])[0] - gts[f][1])
        r_err.append(float(np.mean(errs)))
        r_ms.append(float(np.mean([report["per_frame"][f]["ms"] for f in measured])))
    adapter = report["adapter"]

    m_err, m_ms = earlier or mitsuba_rounds(mi, dr, a, gts, measured)
    write_tables(a, mi, n, adapter, r_err, r_ms, m_err, m_ms)


def earlier_mitsuba(a, n):
    """The Mitsuba rows of an earlier run of the same scene, size, frames, ground truth
    and variant (checked before anything is rendered)."""
    old = json.load(open(a.mitsuba_from))
    want = [os.path.normpath(a.scene), list(a.size), [a.first, n], [a.gt, a.gt_spp, a.gt_batches], a.variant]
    got = [os.path.normpath(old["scene"]), list(old["size"]), old["frames"],
           [old.get("gt"), old.get("gt_spp"), old.get("gt_batches")], old["env"]["variant"]]
    if got != want:
        compare.die(f"--mitsuba-from {a.mitsuba_from}: scene, size, frames, [gt, gt-spp, gt-batches], "
                    f"variant {got}, not {want}")
    a.spp = [m["spp"] for m in old["mitsuba"]]
    return ({m["spp"]: m["rel_mse_each_round"] for m in old["mitsuba"]},
            {m["spp"]: m["ms_each_round"] for m in old["mitsuba"]})


def mitsuba_rounds(mi, dr, a, gts, measured):
    """Mitsuba: every frame afresh at each spp. One frame's scene loaded at a time: every
    loaded scene's objects join the kernels' virtual-call dispatch (16 loaded frames made
    a 4-spp frame 12x slower), and each scene's kernels are compiled before its timing."""
    m_err = {s: [] for s in a.spp}
    m_ms = {s: [] for s in a.spp}
    for r in range(a.reps):
        errs = {s: [] for s in a.spp}
        times = {s: [] for s in a.spp}
        for f in measured:
            scene = frame_scene(mi, a, f)
            for s in a.spp:
                compare.render_centres(mi, dr, scene, s, seed=999)
            for s in a.spp:
                t = time.perf_counter()
                img = compare.render_centres(mi, dr, scene, s, seed=r * 100_003 + s * 31 + f)
                times[s].append((time.perf_counter() - t) * 1e3)
                errs[s].append(compare.rel_mse(img, gts[f][0])[0] - gts[f][1])
            del scene
            gc.collect()
        for s in a.spp:
            m_err[s].append(float(np.mean(errs[s])))
            m_ms[s].append(float(np.mean(times[s])))
        print(f"round {r + 1}/{a.reps} done, load {os.getloadavg()}", file=sys.stderr)
    return m_err, m_ms


def write_tables(a, mi, n, adapter, r_err, r_ms, m_err, m_ms):
    spp = list(a.spp)
    me = [float(np.mean(m_err[s])) for s in spp]
    mt = [min(m_ms[s]) for s in spp]
    err, ms = float(np.mean(r_err)), min(r_ms)
    s, t, extra = compare.mitsuba_time_for(err, spp, me, mt)
    mark = "~" if extra else ""
    reused = f" Mitsuba's rows from {a.mitsuba_from}." if a.mitsuba_from else ""
    lines = [f"{a.scene} at {a.size[0]}x{a.size[1]}, frames {a.first}-{n}: Mitsuba {mi.__version__} "
             f"`{a.variant}` renders each frame afresh; restir on {adapter}; ground truth: {a.gt}.{reused}", "",
             "| Mitsuba spp | ms a frame | mean relMSE |", "|---:|---:|---:|"]
    lines += [f"| {x} | {y:.1f} | {e:.4g} |" for x, y, e in zip(spp, mt, me)]
    lines += ["", "| restir | ms a frame | mean relMSE | Mitsuba spp to match | Mitsuba ms a frame | speed-up |",
              "|---|---:|---:|---:|---:|---:|",
              f"| {' '.join(a.restir_arg) or 'default'} | {ms:.1f} | {err:.4g} | {mark}{s:.1f} | {mark}{t:.1f} "
              f"| {mark}{t / ms:.2f}x |"]
    table = "\n".join(lines)
    print(table)
    json.dump({"scene": a.scene, "size": a.size, "command": " ".join(sys.argv), "frames": [a.first, n],
               "gt": a.gt, "gt_spp": a.gt_spp, "gt_batches": a.gt_batches,
               "restir": {"ms_per_frame_each_run": r_ms, "rel_mse_each_run": r_err, "args": a.restir_arg},
               "mitsuba": [{"spp": x, "ms_each_round": m_ms[x], "rel_mse_each_round": m_err[x]} for x in spp],
               "match": {"spp": s, "ms": t, "extrapolated": bool(extra), "speedup": t / ms},
               "mitsuba_from": a.mitsuba_from,
               "env": {"mitsuba": mi.__version__, "variant": a.variant, "restir_adapter": adapter,
                       "loadavg_end": os.getloadavg()}},
              open(os.path.join(a.out, "reused.json" if a.mitsuba_from else "results.json"), "w"), indent=1)
    with open(os.path.join(a.out, "reused.md" if a.mitsuba_from else "table.md"), "w") as fh:
        fh.write(table + "\n")


if __name__ == "__main__":
    main()
