//! `restir verify`: the statistical unbiasedness check.

use crate::cli::{prepare, VerifyArgs};
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::{adapter_of, write_json};
use anyhow::Result;
use restir::render::Renderer;
use std::process::ExitCode;

pub fn verify(args: VerifyArgs) -> Result<ExitCode> {
    let (scene, settings) = prepare(&args.scene, &args.mode)?;
    let staged = Staged::begin(&args.out)?;
    let (width, height) = args.size.unwrap_or((scene.film.width, scene.film.height));
    crate::limits::check(
        &scene,
        (width, height),
        crate::limits::VERIFY_IMAGE_BYTES,
        args.mode.max_memory,
    )?;
    let ctx = args.mode.gpu()?;
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let progress = Progress::new(args.runs as usize, "runs");
    let out = restir::verify::verify(
        &mut renderer,
        &scene,
        &settings,
        args.runs,
        args.frames,
        (width, height),
        |r| progress.set(r as usize),
    )?;
    progress.finish();
    let r = &out.report;
    println!(
        "{} {}x{}, {} runs x {} frames on {}",
        r.scene,
        width,
        height,
        r.runs,
        r.frames,
        adapter_of(&ctx)
    );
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
        "zero variance    {} pixels equal to the reference, {} not ({} unlit in every run, {:.3}% of the energy)",
        r.zero_variance_exact, r.zero_variance_mismatch, r.unlit_pixels, 100.0 * r.unlit_energy_share
    );
    println!(
        "block z-scores   max |z| {:.2} over 16 blocks x 4 channels",
        r.block_z_max_abs
    );
    println!(
        "tile z-scores    |z| > 4: {:.2}% of {} tiles, mean z {:.3}, max |z| {:.2}",
        100.0 * r.tile_z_above_4,
        r.tiles,
        r.tile_z_mean,
        r.tile_z_max_abs
    );
    println!("relMSE of mean   {:.6}", r.rel_mse_of_mean);
    println!(
        "power            detects with 99% probability a uniform bias of {:.3}% and one of {:.2}% in one block (1/16 of the image, median block)",
        100.0 * r.detectable_uniform_bias,
        100.0 * r.detectable_block_bias
    );
    println!("rule: {}", r.rule);
    for reason in &r.reasons {
        println!("  - {reason}");
    }
    println!("verdict: {}", r.verdict);
    write_json(&staged.path("verify.json"), &out.report)?;
    restir_eval::write_rgb8_png(
        &staged.path("verify_error.png"),
        width,
        height,
        &restir::verify::error_image(&out),
    )?;
    restir_eval::write_rgb8_png(
        &staged.path("verify_z.png"),
        width,
        height,
        &restir::verify::z_image(&out),
    )?;
    restir_eval::write_exr(&staged.path("verify_mean.exr"), width, height, &out.mean)?;
    staged.commit()?;
    Ok(if r.verdict == "PASS" {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(3)
    })
}
