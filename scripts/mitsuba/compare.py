#!/usr/bin/env python3
"""Equal-time benchmark of restir against Mitsuba 3 on one scene.

Usage:
    scripts/mitsuba/compare.py --scene scenes/cornell_box.toml --size 128x128
        [--frames 1,2,4,8,16,32,64] [--spp 1,2,4,...,1024] [--reps 3]
        [--gt-spp 8192] [--gt-batches 16] [--gt-only] [--variant llvm_ad_rgb] [--out DIR]
        [--restir target/release/restir] [--restir-arg=--backend=cpu ...]

Needs `pip install mitsuba numpy OpenEXR`; the llvm_ad_rgb variant needs LLVM >= 16
(Debian: `apt-get install libllvm19`; DRJIT_LIBLLVM_PATH is set to
/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1 when that file exists and it is unset).
`--variant scalar_rgb` needs nothing but is slow.

What it does (every image through one ray per pixel centre, as restir shoots them):
  1. converts the scene (scripts/mitsuba/convert.py) and renders a converged Mitsuba
     image, the ground truth: --gt-batches independent batches of --gt-spp/batches spp,
     whose spread gives each pixel's standard error (cached in DIR/ground_truth.npz);
  2. checks restir's reference (`restir --reference --frames 1`, seeds 0 and 1, their
     mean; DIR/restir_reference_S/reference.exr, linear radiance: --exposure scales the
     PNGs only) against it: the energy ratio (mean luminance), mean |difference| in the
     ground truth's standard errors (0.8 if its noise alone separated them; more where
     restir's reference is Monte Carlo too), and sum d^2 / sum(se_gt^2 + se_ref^2)
     (about 1 for noise alone; se_ref from the two seeds' difference);
  3. times restir (`--frames N` for each N; the default mode, --spatial, --biased
     --spatial, --accumulate (the default mode, the mean of its frames), --temporal-cap 20 (the
     default with its still view's history held at 20 times the candidates); time = the sum
     of report.json's per-frame ms, GPU timestamp queries)
     and Mitsuba (`direct` integrator at each spp; time = the render call, kernels
     compiled before) in --reps interleaved rounds with seeds 0, 1, 2 ...; times are
     the minimum over rounds, relMSE the mean;
  4. prints the table: each restir run's relMSE against the Mitsuba ground truth, the
     time Mitsuba needs to reach it (relMSE ~ 1/spp interpolated in log-log between its
     measured points, time linear in spp between them; '~' marks an extrapolation beyond
     the measured spp, relMSE ~ 1/spp and time linear in spp) and the speed-up, Mitsuba
     time / restir time (above 1: restir is faster at equal error).

relMSE is restir_eval::error_metrics's: on luminance (0.2126, 0.7152, 0.0722), mean over
pixels of (x - r)^2 / (r^2 + 1e-2 mean(r)^2). Both renderers are measured against the
same noisy ground truth; its own noise (the mean of se^2 / (r^2 + eps), printed as
`gt_noise`) adds to both equally and is subtracted before matching.

Pick a --size at which no pixel centre falls exactly on an edge (checker lines, sphere
silhouettes seen along an axis): there the two renderers' f32 rounding picks different
sides and the agreement check warns (the seed scene at 200x150 and 400x300; 320x240 is
clean). Writes DIR/results.json, DIR/table.md and the restir runs under DIR/runs (DIR
defaults to out/mitsuba/<scene name>_<W>x<H>). A benchmark, not a test: cargo test
never runs it.
"""

import argparse
import hashlib
import json
import os
import platform
import subprocess
import sys
import time

import numpy as np

# No __pycache__ beside the scripts: tests/repository.rs reads every file under scripts/
# as text.
sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import convert  # noqa: E402

LUMINANCE = np.array([0.2126, 0.7152, 0.0722])
REL_MSE_EPS = 1e-2
CONFIGS = [("default", []), ("--spatial", ["--spatial"]), ("--biased --spatial", ["--biased", "--spatial"]),
           ("--accumulate", ["--accumulate"]), ("--temporal-cap 20", ["--temporal-cap", "20"])]
DEFAULT_LLVM = "/usr/lib/x86_64-linux-gnu/libLLVM.so.19.1"
# Part of the ground truth cache's key: raise it when render_centres or ground_truth change.
GT_VERSION = 1


def die(msg):
    sys.exit(f"compare.py: {msg}")


def lum(img):
    return np.asarray(img, np.float64)[..., :3] @ LUMINANCE


def rel_mse(img, ref):
    """restir_eval::error_metrics's relMSE and energy ratio, on luminance."""
    x, r = lum(img), lum(ref)
    eps = REL_MSE_EPS * r.mean() ** 2
    return float(np.mean((x - r) ** 2 / (r * r + eps))), float(x.mean() / r.mean())


def read_exr(path):
    import OpenEXR
    with OpenEXR.File(str(path)) as f:
        ch = f.channels()
        if "RGB" in ch:
            return np.asarray(ch["RGB"].pixels, np.float64)
        if "RGBA" in ch:
            return np.asarray(ch["RGBA"].pixels, np.float64)[..., :3]
        return np.stack([np.asarray(ch[c].pixels, np.float64) for c in "RGB"], axis=-1)


def write_exr(path, img):
    import OpenEXR
    header = {"compression": OpenEXR.ZIP_COMPRESSION, "type": OpenEXR.scanlineimage}
    OpenEXR.File(header, {"RGB": np.ascontiguousarray(img, np.float32)}).write(str(path))


# ---------------------------------------------------------------------------------------
# Mitsuba


def load_mitsuba(variant):
    if variant.startswith("llvm") and "DRJIT_LIBLLVM_PATH" not in os.environ and os.path.exists(DEFAULT_LLVM):
        os.environ["DRJIT_LIBLLVM_PATH"] = DEFAULT_LLVM
    try:
        import drjit as dr
        import mitsuba as mi
    except ImportError as e:
        die(f"cannot import mitsuba ({e}): pip install mitsuba numpy OpenEXR")
    try:
        mi.set_variant(variant)
    except Exception as e:  # noqa: BLE001 (drjit raises plain exceptions)
        die(f"Mitsuba variant {variant!r} unavailable ({e}). llvm_ad_rgb needs LLVM >= 16: "
            f"apt-get install libllvm19 and DRJIT_LIBLLVM_PATH={DEFAULT_LLVM}; or --variant scalar_rgb")
    import gltf_bsdf
    gltf_bsdf.register(mi, dr)
    return mi, dr


def render_centres(mi, dr, scene, spp, seed):
    """The `direct` integrator through one ray per pixel centre, spp samples each (as
    mi.render does it, one wavefront of pixels x spp, but with no jitter in the pixel)."""
    sensor = scene.sensors()[0]
    w, h = sensor.film().crop_size()
    n = w * h
    sampler = sensor.sampler().clone()
    sampler.set_sample_count(spp)
    sampler.set_samples_per_wavefront(spp)
    sampler.seed(seed, n * spp)
    idx = dr.arange(mi.UInt32, n * spp)
    pix = idx // spp if spp > 1 else idx
    pos = mi.Point2f((mi.Float(pix % w) + 0.5) / w, (mi.Float(pix // w) + 0.5) / h)
    ray, weight = sensor.sample_ray_differential(0.0, 0.5, pos, mi.Point2f(0.5))
    L, _, _ = scene.integrator().sample(scene, sampler, ray)
    img = dr.zeros(mi.Float, 3 * n)
    for c in range(3):
        dr.scatter_reduce(dr.ReduceOp.Add, img, L[c] * weight[c], pix * 3 + c)
    img = img / spp
    dr.eval(img)
    return np.array(img, np.float64).reshape(h, w, 3)


def ground_truth(mi, dr, scene, a, key, cache=None, seed=1_000_003):
    """(mean image, per-pixel luminance standard error, seconds), cached under `key` in
    `cache` (default DIR/ground_truth.npz); batch b is seeded seed + 7919 b."""
    cache = cache or os.path.join(a.out, "ground_truth.npz")
    if os.path.exists(cache) and not getattr(a, "fresh_gt", False):
        z = np.load(cache)
        if str(z["key"]) == key:
            print(f"ground truth: reusing {cache}", file=sys.stderr)
            return z["mean"], z["se"], float(z["seconds"])
    per = max(1, a.gt_spp // a.gt_batches)
    t = time.perf_counter()
    s = sl = sll = 0
    for b in range(a.gt_batches):
        img = render_centres(mi, dr, scene, per, seed=seed + 7919 * b)
        s, l = s + img, lum(img)
        sl, sll = sl + l, sll + l * l
        print(f"ground truth: batch {b + 1}/{a.gt_batches} ({per} spp)", file=sys.stderr)
    k = a.gt_batches
    mean = s / k
    var = np.maximum(sll / k - (sl / k) ** 2, 0) * k / max(k - 1, 1)
    se = np.sqrt(var / k)
    seconds = time.perf_counter() - t
    np.savez(cache, key=key, mean=mean, se=se, seconds=seconds)
    write_exr(cache[:-len(".npz")] + ".exr", mean)
    return mean, se, seconds


# ---------------------------------------------------------------------------------------
# restir


def run_restir(a, out, frames, flags, seed=0, reference=False):
    cmd = [a.restir, "--scene", a.scene, "--size", f"{a.size[0]}x{a.size[1]}", "--frames", str(frames),
           "--seed", str(seed), "--out", out] + flags + a.restir_arg
    if reference:
        cmd.append("--reference")
    t = time.perf_counter()
    p = subprocess.run(cmd, capture_output=True, text=True)
    wall = time.perf_counter() - t
    if p.returncode != 0:
        die(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr[-2000:]}")
    report = json.load(open(os.path.join(out, "report.json")))
    return report, wall, cmd


def agreement(a, gt, se):
    """restir's reference (the mean of seeds 0 and 1: their difference gives its own noise
    where it is Monte Carlo, emissive triangles) against the ground truth."""
    refs, reps = [], []
    for seed in (0, 1):
        rep, _, cmd = run_restir(a, os.path.join(a.out, f"restir_reference_{seed}"), 1, [], seed=seed,
                                 reference=True)
        refs.append(read_exr(os.path.join(a.out, f"restir_reference_{seed}", "reference.exr")))
        reps.append(rep)
        if refs[-1].shape != gt.shape:
            die(f"restir's reference is {refs[-1].shape}, Mitsuba's {gt.shape}")
    ref = 0.5 * (refs[0] + refs[1])
    se_ref2 = (lum(refs[0]) - lum(refs[1])) ** 2 / 4
    diff = lum(ref) - lum(gt)
    noisy = se > 0
    z = diff[noisy] / se[noisy]
    exact = ~noisy
    nan = float("nan")
    return {
        "energy_ratio": float(lum(ref).mean() / lum(gt).mean()),
        "mean_abs_z": float(np.mean(np.abs(z))) if z.size else nan,
        "median_abs_z": float(np.median(np.abs(z))) if z.size else nan,
        "mean_z": float(np.mean(z)) if z.size else nan,
        "frac_abs_z_over_4": float(np.mean(np.abs(z) > 4)) if z.size else nan,
        "variance_ratio": float(np.sum(diff ** 2) / max(np.sum(se ** 2 + se_ref2), 1e-300)),
        "restir_reference_noise_share": float(np.sum(se_ref2) / max(np.sum(se ** 2 + se_ref2), 1e-300)),
        "noisy_pixels": int(noisy.sum()),
        "noiseless_pixels": int(exact.sum()),
        "noiseless_max_abs_diff": float(np.max(np.abs(diff[exact]))) if exact.any() else 0.0,
        "rel_mse_restir_reference_vs_gt": rel_mse(ref, gt)[0],
        "restir_reference_ms": reps[0]["reference"]["ms"],
    }, ref, cmd


# ---------------------------------------------------------------------------------------
# Matching


def mitsuba_time_for(target, spp, err, ms):
    """(spp, ms, extrapolated) at which Mitsuba's relMSE (~1/spp, log-log interpolated
    between measured points) reaches `target`."""
    spp, err, ms = (np.asarray(v, float) for v in (spp, err, ms))
    ok = err > 0
    spp, err, ms = spp[ok], err[ok], ms[ok]
    if target <= 0 or len(spp) < 2:
        return float("nan"), float("nan"), True
    ls, le = np.log(spp), np.log(err)
    lt = np.log(target)
    if lt >= le[0]:  # worse than one sample: below the measured range
        s = spp[0] * np.exp((le[0] - lt))  # slope -1
        return float(s), float(np.interp(s, spp, ms, left=ms[0] * s / spp[0])), s < spp[0]
    for i in range(len(spp) - 1):
        if le[i] >= lt >= le[i + 1]:
            f = (le[i] - lt) / (le[i] - le[i + 1]) if le[i] != le[i + 1] else 0.0
            s = float(np.exp(ls[i] + f * (ls[i + 1] - ls[i])))
            return s, float(np.interp(s, spp, ms)), False
    # Past the largest spp: relMSE ~ 1/spp from the last point; time from the last two.
    s = float(spp[-1] * err[-1] / target)
    slope = (ms[-1] - ms[-2]) / (spp[-1] - spp[-2])
    return s, float(ms[-1] + slope * (s - spp[-1])), True


def parse_list(s):
    try:
        v = [int(x) for x in s.split(",") if x]
        assert v and all(x > 0 for x in v)
        return sorted(set(v))
    except (ValueError, AssertionError):
        raise argparse.ArgumentTypeError(f"{s!r}: expected positive integers, e.g. 1,2,4")


def file_hash(*paths):
    h = hashlib.sha256()
    for p in paths:
        h.update(open(p, "rb").read())
    return h.hexdigest()[:16]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--scene", required=True)
    ap.add_argument("--size", type=convert.parse_size)
    ap.add_argument("--frames", type=parse_list, default=parse_list("1,2,4,8,16,32,64"))
    ap.add_argument("--spp", type=parse_list, default=parse_list("1,2,4,8,16,32,64,128,256,512,1024"))
    ap.add_argument("--reps", type=int, default=3)
    ap.add_argument("--gt-spp", type=int, default=8192)
    ap.add_argument("--gt-batches", type=int, default=16)
    ap.add_argument("--fresh-gt", action="store_true", help="render the ground truth even if cached")
    ap.add_argument("--gt-only", action="store_true",
                    help="stop after the ground truth and the agreement check (no timing)")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    ap.add_argument("--restir", default="target/release/restir")
    ap.add_argument("--restir-arg", action="append", default=[], help="extra restir argument (repeatable)")
    ap.add_argument("--configs", default="all", help="comma-separated subset of: default,spatial,biased,accumulate,cap20 (all: every one)")
    ap.add_argument("--out")
    a = ap.parse_args()
    if a.gt_batches < 2:
        die("--gt-batches must be at least 2 (their spread gives the standard errors)")
    if not os.path.exists(a.restir):
        die(f"{a.restir}: not found (cargo build --release)")
    try:
        sc = convert.read_scene(a.scene)
    except (convert.ConvertError, OSError, KeyError) as e:
        die(f"{a.scene}: {e}")
    if sc["animated"]:
        die(f"{a.scene}: an animated scene: restir's --frames N would end at a different frame "
            "for each N; compare still scenes (convert.py --frame F converts one frame)")
    a.size = a.size or sc["size"]
    stem = os.path.splitext(os.path.basename(a.scene))[0]
    a.out = a.out or os.path.join("out", "mitsuba", f"{stem}_{a.size[0]}x{a.size[1]}")
    os.makedirs(a.out, exist_ok=True)
    pick = {"default": 0, "spatial": 1, "biased": 2, "accumulate": 3, "cap20": 4}
    configs = CONFIGS if a.configs == "all" else [CONFIGS[pick[c]] for c in a.configs.split(",")]

    mi, dr = load_mitsuba(a.variant)
    d = convert.for_load_dict(convert.mitsuba_dict(a.scene, a.size, scene=sc,
                                                   mesh_dir=os.path.join(a.out, "meshes")), mi)
    scene = mi.load_dict(d)
    here = os.path.dirname(os.path.abspath(__file__))
    key = "|".join([file_hash(a.scene, os.path.join(here, "convert.py")), f"gt{GT_VERSION}",
                    f"{a.size}", f"{a.gt_spp}", f"{a.gt_batches}", mi.__version__, a.variant])
    gt, se, gt_s = ground_truth(mi, dr, scene, a, key)
    eps = REL_MSE_EPS * lum(gt).mean() ** 2
    gt_noise = float(np.mean(se ** 2 / (lum(gt) ** 2 + eps)))

    # 2. restir's reference against the ground truth.
    agree, ref, ref_cmd = agreement(a, gt, se)
    agree.update(gt_noise=gt_noise, gt_seconds=gt_s)
    print(f"agreement: restir reference / Mitsuba ground truth energy {agree['energy_ratio']:.5f}; "
          f"|d|/se_gt mean {agree['mean_abs_z']:.3f} median {agree['median_abs_z']:.3f} (0.80, 0.67 if "
          f"Mitsuba's noise alone separated them), mean d/se_gt {agree['mean_z']:+.3f}, beyond 4 se_gt on "
          f"{100 * agree['frac_abs_z_over_4']:.2f}% of {agree['noisy_pixels']} pixels; sum d^2 / sum(se_gt^2 + "
          f"se_ref^2) = {agree['variance_ratio']:.3f} (1 for noise alone); gt_noise (relMSE) {gt_noise:.2e}",
          file=sys.stderr)
    if not (abs(agree["energy_ratio"] - 1) < 0.01 and agree["variance_ratio"] < 1.5):
        print("compare.py: WARNING: restir's reference and Mitsuba's ground truth differ beyond noise; "
              "check the conversion (scripts/mitsuba/check.py), or whether pixel centres fall exactly "
              "on edges (e.g. checker lines: try another --size)", file=sys.stderr)

    if a.gt_only:
        json.dump({"scene": a.scene, "size": a.size, "agreement": agree},
                  open(os.path.join(a.out, "agreement.json"), "w"), indent=1)
        return

    # 3. Interleaved timing rounds.
    for spp in a.spp:  # compile every kernel before timing
        render_centres(mi, dr, scene, spp, seed=999)
    run_restir(a, os.path.join(a.out, "runs", "warmup"), 1, [])
    rs = {(c, n): {"ms": [], "wall": [], "err_gt": [], "err_ref": [], "energy": []} for c, _ in configs for n in a.frames}
    ms_ = {s: {"ms": [], "err": [], "energy": []} for s in a.spp}
    load = []
    for r in range(a.reps):
        load.append(os.getloadavg())
        for name, flags in configs:
            for n in a.frames:
                out = os.path.join(a.out, "runs", f"{name.strip('-').replace(' --', '_')}_{n}")
                report, wall, _ = run_restir(a, out, n, flags, seed=r)
                img = read_exr(os.path.join(out, "final.exr"))
                e = rs[(name, n)]
                e["ms"].append(sum(f["ms"] for f in report["per_frame"]))
                e["wall"].append(wall)
                err, en = rel_mse(img, gt)
                e["err_gt"].append(err)
                e["energy"].append(en)
                e["err_ref"].append(rel_mse(img, ref)[0])
        for s in a.spp:
            t = time.perf_counter()
            img = render_centres(mi, dr, scene, s, seed=r * 100_003 + s)
            ms_[s]["ms"].append((time.perf_counter() - t) * 1e3)
            err, en = rel_mse(img, gt)
            ms_[s]["err"].append(err)
            ms_[s]["energy"].append(en)
        print(f"round {r + 1}/{a.reps} done, load {os.getloadavg()}", file=sys.stderr)
        adapter = report["adapter"]

    # 4. Tables.
    spp = list(a.spp)
    m_ms = [min(ms_[s]["ms"]) for s in spp]
    m_err = [float(np.mean(ms_[s]["err"])) - gt_noise for s in spp]
    lines = [f"Mitsuba {mi.__version__} `{a.variant}`, `direct` integrator, pixel-centre rays; "
             f"ground truth {a.gt_spp} spp ({a.gt_batches} batches), its noise {gt_noise:.1e} "
             "subtracted from every relMSE below.", "",
             "| Mitsuba spp | ms | relMSE | energy |", "|---:|---:|---:|---:|"]
    for s, t, e in zip(spp, m_ms, m_err):
        lines.append(f"| {s} | {t:.1f} | {e:.4g} | {np.mean(ms_[s]['energy']):.4f} |")
    lines += ["", f"restir on {adapter}, time = sum of its frames' GPU-timestamp ms.", "",
              "| restir mode | frames | restir ms | relMSE vs Mitsuba GT | relMSE vs restir ref | energy "
              "| Mitsuba spp to match | Mitsuba ms | speed-up |",
              "|---|---:|---:|---:|---:|---:|---:|---:|---:|"]
    rows = []
    for name, _ in configs:
        for n in a.frames:
            e = rs[(name, n)]
            t = min(e["ms"])
            err = float(np.mean(e["err_gt"])) - gt_noise
            s, mt, extra = mitsuba_time_for(err, spp, m_err, m_ms)
            mark = "~" if extra else ""
            rows.append({"mode": name, "frames": n, "restir_ms": t, "restir_wall_s": min(e["wall"]),
                         "rel_mse_vs_gt": err, "rel_mse_vs_restir_reference": float(np.mean(e["err_ref"])),
                         "energy": float(np.mean(e["energy"])), "mitsuba_spp": s, "mitsuba_ms": mt,
                         "extrapolated": bool(extra), "speedup": mt / t, "restir_ms_each_round": e["ms"],
                         "rel_mse_vs_gt_each_round": e["err_gt"]})
            lines.append(f"| {name} | {n} | {t:.1f} | {err:.4g} | {np.mean(e['err_ref']):.4g} | "
                         f"{np.mean(e['energy']):.4f} | {mark}{s:.1f} | {mark}{mt:.1f} | {mark}{mt / t:.2f}x |")
    lines += ["", "Load average (1, 5, 15 min) at each round's start: "
              + "; ".join(", ".join(f"{x:.2f}" for x in l) for l in load)
              + f" on {os.cpu_count()} CPUs."]
    table = "\n".join(lines)
    print(table)
    env = {"mitsuba": mi.__version__, "drjit": dr.__version__, "variant": a.variant,
           "llvm": os.environ.get("DRJIT_LIBLLVM_PATH"), "restir_adapter": adapter,
           "machine": platform.platform(), "cpus": os.cpu_count(), "loadavg_per_round": load,
           "loadavg_end": os.getloadavg()}
    json.dump({"scene": a.scene, "size": a.size, "command": " ".join(sys.argv), "restir_reference_command": " ".join(ref_cmd),
               "agreement": agree, "mitsuba": [{"spp": s, "ms": t, "rel_mse": e, "ms_each_round": ms_[s]["ms"]}
                           for s, t, e in zip(spp, m_ms, m_err)],
               "restir": rows, "env": env}, open(os.path.join(a.out, "results.json"), "w"), indent=1)
    with open(os.path.join(a.out, "table.md"), "w") as fh:
        fh.write(table + "\n")
    print(f"\nwrote {a.out}/results.json and table.md; load average {os.getloadavg()}", file=sys.stderr)


if __name__ == "__main__":
    main()
