//! `restir verify`: the statistical unbiasedness check.

use super::prepare;
use crate::cli::VerifyArgs;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::UsageError;
use crate::report::{adapter_of, write_json};
use anyhow::Result;
use restir::render::Renderer;
use restir::shard::Manifest;
use restir::verify::shard::VerifyMeta;
use restir::verify::{
    Checked, FrameCheck, Runs, Sums, VerifyOutput, VerifyReport, Work, BLOCK_RUNS,
};
use std::process::ExitCode;

pub fn verify(args: VerifyArgs) -> Result<ExitCode> {
    check_max_runs(&args)?;
    let (scene, mut settings) = prepare(&args.scene, &args.mode)?;
    let staged = Staged::begin(&args.out)?;
    let (width, height) = args.size.unwrap_or((scene.film.width, scene.film.height));
    crate::limits::check(&scene, (width, height), crate::limits::Work::Verify(&args))?;
    let blocks = restir::verify::block_count(args.runs);
    if let Some(s) = args.shard.filter(|s| s.count > blocks) {
        return Err(UsageError(format!(
            "--shard {}/{}: {} runs make {blocks} blocks of {BLOCK_RUNS}, at most one a shard",
            s.index, s.count, args.runs
        ))
        .into());
    }
    let ctx = args.mode.gpu(&mut settings)?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    // An animation is checked at every frame, each against its own reference: all of its
    // frames unless told otherwise.
    let animated = scene.animation.is_some();
    let frames = args.frames.unwrap_or_else(|| scene.frames().unwrap_or(4));
    let check: Vec<u32> = match animated {
        true => (0..frames).collect(),
        false => vec![frames - 1],
    };
    let meta = VerifyMeta {
        checked: Checked {
            scene: scene.path.display().to_string(),
            settings: settings.clone(),
            backend: renderer.backend(),
            check,
        },
        width,
        height,
        runs: args.runs,
        frames,
        animated,
    };
    let adapter = adapter_of(&ctx);
    let part = args.shard.map_or(0..blocks, |s| s.part(blocks));
    let check = meta.checked.check.clone();
    let work = Work {
        settings: &settings,
        runs: part.start * BLOCK_RUNS..(part.end * BLOCK_RUNS).min(args.runs),
        frames,
        check: &check,
    };
    let checks = restir::verify::frame_checks(&scene, &settings, (width, height), work.check);
    let Some(shard) = args.shard else {
        let most = args.max_runs.unwrap_or(Runs::from(args.runs).most);
        let outs = check_all(&mut renderer, &scene, (&work, most), (&meta, &checks))?;
        return conclude(staged, &meta, &adapter, &outs);
    };
    let progress = Progress::new(work.runs.len(), "runs");
    let mut kept: Vec<Vec<Sums>> = Vec::new();
    let first = work.runs.start;
    restir::verify::render_blocks(
        &mut renderer,
        &scene,
        &work,
        &checks,
        |r| progress.set((r - first) as usize),
        |k, b| match k {
            0 => kept.push(vec![b]),
            _ => kept.last_mut().expect("a block").push(b),
        },
    )?;
    progress.finish();
    let m = Manifest {
        command: "verify".into(),
        shard,
        version: restir::shard::VERSION.into(),
        adapter,
        meta,
    };
    write_shard(staged, &m, (&checks, &kept), work.runs.clone(), &args.out)
}

/// The whole check in this process, runs added while it fails (up to `most`), with a bar
/// per count and a line at each count that failed.
fn check_all(
    renderer: &mut Renderer,
    scene: &restir_scene::Scene,
    (work, most): (&Work, u32),
    (meta, checks): (&VerifyMeta, &[FrameCheck]),
) -> Result<Vec<VerifyOutput>> {
    // The runs of the count being checked: from..at.
    let (mut from, mut at) = (0, work.runs.end);
    let mut progress = Progress::new(at as usize, "runs");
    let outs = restir::verify::check_runs(
        renderer,
        scene,
        (work, most),
        (&meta.checked, checks),
        |done, target| {
            if target != at {
                progress.finish();
                println!("FAIL at {at} runs: checking again at {target} (the {at} kept)");
                (from, at) = (at, target);
                progress = Progress::new((at - from) as usize, "runs");
            }
            progress.set((done - from) as usize);
        },
    )?;
    progress.finish();
    Ok(outs)
}

/// `--max-runs`: at least `--runs`, and with `--shard` only `--runs` itself.
fn check_max_runs(args: &VerifyArgs) -> Result<()> {
    if let (Some(_), Some(m)) = (args.shard, args.max_runs.filter(|&m| m != args.runs)) {
        return Err(UsageError(format!(
            "--max-runs {m} with --shard: a sharded check takes exactly --runs (merge the \
             shards, and shard again with more runs if it fails)"
        ))
        .into());
    }
    if let Some(m) = args.max_runs.filter(|&m| m < args.runs) {
        return Err(UsageError(format!(
            "--max-runs {m} is below --runs {}: a check adds runs, never drops them",
            args.runs
        ))
        .into());
    }
    Ok(())
}

/// A shard's folder: its runs' sums and references, for `restir merge`.
fn write_shard(
    staged: Staged,
    m: &Manifest<VerifyMeta>,
    (checks, kept): (&[FrameCheck], &[Vec<Sums>]),
    runs: std::ops::Range<u32>,
    out: &std::path::Path,
) -> Result<ExitCode> {
    restir::verify::shard::write(staged.dir(), m, checks, kept)?;
    staged.commit()?;
    println!(
        "shard {}/{}: runs {}..{} of {} written to {}; combine the shards with `restir merge`",
        m.shard.index,
        m.shard.count,
        runs.start,
        runs.end,
        m.meta.runs,
        out.display()
    );
    Ok(ExitCode::SUCCESS)
}

/// Prints and writes the check of every frame (a run's, or merged shards'); exits 0 on
/// PASS, 3 on FAIL.
pub fn conclude(
    staged: Staged,
    meta: &VerifyMeta,
    adapter: &str,
    outs: &[VerifyOutput],
) -> Result<ExitCode> {
    let animated = meta.animated;
    println!(
        "{} {}x{}, {} runs x {} frames on {}",
        meta.checked.scene, meta.width, meta.height, outs[0].report.runs, meta.frames, adapter
    );
    let failed_at = &outs[0].report.failed_at_runs;
    if !failed_at.is_empty() {
        println!("(it failed at {failed_at:?} runs, and runs were added)");
    }
    let failing: Vec<u32> = outs
        .iter()
        .filter(|o| o.report.verdict != "PASS")
        .map(|o| o.report.frames)
        .collect();
    if animated {
        print_frames(outs);
    }
    // The details of the first failing frame, or of the last.
    let out = outs
        .iter()
        .find(|o| o.report.verdict != "PASS")
        .unwrap_or(outs.last().expect("one frame is checked"));
    if animated {
        println!("frame {} in detail:", out.report.frames);
    }
    print_detail(&out.report);
    let verdict = if failing.is_empty() { "PASS" } else { "FAIL" };
    write_verdict(&staged, verdict, &failing, outs, out, animated)?;
    write_images(&staged, (meta.width, meta.height), out)?;
    staged.commit()?;
    Ok(if verdict == "PASS" {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}

/// An animation's one line per checked frame.
fn print_frames(outs: &[VerifyOutput]) {
    for o in outs {
        let r = &o.report;
        println!(
            "frame {:>4}  energy {:.5} +- {:.5}  block max |z| {:5.2}  tiles |z| > 4: {:5.2}%  {}",
            r.frames,
            r.energy_ratio,
            r.energy_ratio_se,
            r.block_z_max_abs,
            100.0 * r.tile_z_above_4,
            r.verdict
        );
    }
}

/// Every number the rule used for one frame, the rule, and its reasons to fail.
fn print_detail(r: &VerifyReport) {
    println!(
        "energy ratio     {:.5} +- {:.5} (99.9%: {:.5} .. {:.5})",
        r.energy_ratio, r.energy_ratio_se, r.energy_ratio_ci999[0], r.energy_ratio_ci999[1]
    );
    println!(
        "pixel z-scores   |z| > 3: {:.4}% (normal: {:.4}%), |z| > 4: {:.4}% (normal: {:.4}%) over {} pixels",
        100.0 * r.z_above_3, 100.0 * r.normal_above_3, 100.0 * r.z_above_4, 100.0 * r.normal_above_4, r.z_pixels
    );
    println!(
        "energy R, G, B   {:.5} +- {:.5}, {:.5} +- {:.5}, {:.5} +- {:.5}",
        r.energy_ratio_rgb[0],
        r.energy_ratio_se_rgb[0],
        r.energy_ratio_rgb[1],
        r.energy_ratio_se_rgb[1],
        r.energy_ratio_rgb[2],
        r.energy_ratio_se_rgb[2]
    );
    println!(
        "one value        {} pixels equal to the reference in every run, {} not ({} unlit; those below it lack {:.3}% of the energy)",
        r.zero_variance_exact, r.zero_variance_mismatch, r.unlit_pixels, 100.0 * r.unlit_energy_share
    );
    println!(
        "block z-scores   max |z| {:.2} over 16 blocks x 4 channels",
        r.block_z_max_abs
    );
    println!(
        "tile z-scores    |z| > 4: {:.2}% of {} tiles, mean z {:.3}, max |z| {:.2} (luminance; no tile may pass {:.2})",
        100.0 * r.tile_z_above_4,
        r.tiles,
        r.tile_z_mean,
        r.tile_z_max_abs,
        r.tile_z_limit
    );
    println!("relMSE of mean   {:.6}", r.rel_mse_of_mean);
    println!(
        "power            detects with 99% probability a uniform bias of {:.3}%, one of {:.2}% in one block (1/16 of the image, median block) and one of {:.1}% in one 4x4 tile (median tile)",
        100.0 * r.detectable_uniform_bias,
        100.0 * r.detectable_block_bias,
        100.0 * r.detectable_tile_bias
    );
    println!("rule: {}", r.rule);
    for reason in &r.reasons {
        println!("  - {reason}");
    }
}

/// The verdict line and verify.json: an animation's holds every frame's report, a still
/// scene's its one report as it is.
fn write_verdict(
    staged: &Staged,
    verdict: &str,
    failing: &[u32],
    outs: &[VerifyOutput],
    out: &VerifyOutput,
    animated: bool,
) -> Result<()> {
    if animated {
        println!(
            "verdict: {verdict} ({} of {} frames fail{})",
            failing.len(),
            outs.len(),
            if failing.is_empty() {
                String::new()
            } else {
                format!(": {failing:?}")
            }
        );
        let reports: Vec<&VerifyReport> = outs.iter().map(|o| &o.report).collect();
        write_json(
            &staged.path("verify.json"),
            &serde_json::json!({ "verdict": verdict, "failing_frames": failing, "per_frame": reports }),
        )
    } else {
        println!("verdict: {verdict}");
        write_json(&staged.path("verify.json"), &out.report)
    }
}

/// The detailed frame's error and z-score images and its mean image.
fn write_images(staged: &Staged, (width, height): (u32, u32), out: &VerifyOutput) -> Result<()> {
    restir_eval::write_rgb8_png(
        &staged.path("verify_error.png"),
        width,
        height,
        &restir::verify::error_image(out),
    )?;
    restir_eval::write_rgb8_png(
        &staged.path("verify_z.png"),
        width,
        height,
        &restir::verify::z_image(out),
    )?;
    restir_eval::write_exr(&staged.path("verify_mean.exr"), width, height, &out.mean)
}
