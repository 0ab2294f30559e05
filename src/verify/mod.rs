//! `restir verify`: a statistical unbiasedness check (docs/design.md section 6).
//!
//! K independent sequences (seeds seed, seed + 1, ...) of F frames each; the per-pixel
//! mean of the last frame's luminance is compared with the exact reference. The verdict
//! applies the rule in [`RULE`]; every number it uses is in the report.

use crate::render::Renderer;
use anyhow::{bail, Result};
use restir_cpu::reference::REFERENCE_SAMPLES;
use restir_frame::Settings;
use restir_scene::Scene;

pub mod cache;
mod frame;
mod images;
pub use frame::FrameCheck;
mod regions;
pub mod rule;
pub mod shard;
mod sums;
pub use images::{error_image, z_image, ERROR_SCALE};
pub use rule::RULE;
pub use sums::{Sums, BLOCK_RUNS};

/// Side of the square tiles whose means give the tile z-scores.
pub const TILE: u32 = 4;
/// The image is also cut into BLOCKS x BLOCKS blocks, for biases over larger regions.
pub const BLOCKS: u32 = 4;
/// Two-sided normal tail probabilities P(|z| > 3) and P(|z| > 4).
pub const NORMAL_ABOVE_3: f64 = 2.6998e-3;
pub const NORMAL_ABOVE_4: f64 = 6.3342e-5;

#[derive(Clone, Debug, serde::Serialize)]
pub struct VerifyReport {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub runs: u32,
    pub frames: u32,
    pub settings: Settings,
    pub backend: crate::render::Backend,
    /// Mean over runs of the image energy (luminance), over the reference's.
    pub energy_ratio: f64,
    pub energy_ratio_se: f64,
    /// The same per channel R, G, B.
    pub energy_ratio_rgb: [f64; 3],
    pub energy_ratio_se_rgb: [f64; 3],
    /// Largest |z| of the 4x4 grid of blocks, over every channel.
    pub block_z_max_abs: f64,
    /// The smallest bias of the whole image, and of one block (the median block), that
    /// the rule detects with 99% probability at this run's standard errors (relative).
    pub detectable_uniform_bias: f64,
    pub detectable_block_bias: f64,
    /// The same for one 4x4 tile (the median tile, luminance), at the tile limit.
    pub detectable_tile_bias: f64,
    /// Pixels every run left black while the reference is not, and the share of the
    /// reference energy that the pixels of one value below the reference lack (theirs,
    /// and the others': rule 5).
    pub unlit_pixels: usize,
    pub unlit_energy_share: f64,
    /// energy_ratio +- 3.29 standard errors (99.9%).
    pub energy_ratio_ci999: [f64; 2],
    pub pixels: usize,
    /// Pixels whose K samples are all equal in every channel: equal to the reference (sky,
    /// full shadow)...
    pub zero_variance_exact: usize,
    /// ... or not: within what values no run drew could explain (rule 5), unlit (counted
    /// in `unlit_pixels`), or a deterministic error.
    pub zero_variance_mismatch: usize,
    /// Pixels with a z-score (their samples not all equal; a luminance without variance
    /// gets one from the rounding floor).
    pub z_pixels: usize,
    pub z_above_3: f64,
    pub z_above_4: f64,
    pub normal_above_3: f64,
    pub normal_above_4: f64,
    pub tiles: usize,
    /// The largest share over channels of tiles with |z| > 4.
    pub tile_z_above_4: f64,
    pub tile_z_mean: f64,
    pub tile_z_max_abs: f64,
    /// The |z| no tile may pass in luminance (rule 4).
    pub tile_z_limit: f64,
    pub rel_mse_of_mean: f64,
    pub non_finite_pixels: usize,
    pub verdict: String,
    pub rule: &'static str,
    pub reasons: Vec<String>,
    /// The run counts at which the check failed before runs were added, in order.
    pub failed_at_runs: Vec<u32>,
}

pub struct VerifyOutput {
    pub report: VerifyReport,
    /// Per-pixel reference luminance.
    pub reference: Vec<f64>,
    /// Per-pixel luminance z = (mean - reference) / standard error (0 where undefined).
    pub z: Vec<f32>,
    pub zero_variance_mismatch: Vec<bool>,
    pub mean: Vec<[f32; 4]>,
}

/// How many runs a check takes: `first`, and after a FAIL twice as many (the runs so far
/// kept), up to `most` ([`rule::MAX_RUNS_FACTOR`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Runs {
    pub first: u32,
    pub most: u32,
}

impl Runs {
    /// `first` runs, and on a FAIL up to `MAX_RUNS_FACTOR` times as many (the default).
    pub fn from(first: u32) -> Runs {
        Runs {
            first,
            most: first.saturating_mul(rule::MAX_RUNS_FACTOR),
        }
    }
    /// Exactly `n` runs, whatever the verdict.
    pub fn exactly(n: u32) -> Runs {
        Runs { first: n, most: n }
    }
    /// The run count after a FAIL at `runs`, if more are allowed.
    pub fn after(&self, runs: u32) -> Option<u32> {
        (runs < self.most).then(|| runs.saturating_mul(2).min(self.most))
    }
}

/// Runs the check on the last frame; `progress` is called after every run with the runs
/// done and the count the check is at.
pub fn verify(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &Settings,
    runs: Runs,
    frames: u32,
    size: (u32, u32),
    progress: impl FnMut(u32, u32),
) -> Result<VerifyOutput> {
    let last = frames.saturating_sub(1);
    let mut v = verify_frames(
        renderer,
        scene,
        settings,
        runs,
        frames,
        size,
        &[last],
        progress,
    )?;
    Ok(v.remove(0))
}

/// Runs the check on each of `check` (frame indices below `frames`), every one against the
/// exact reference of its own frame.
#[allow(clippy::too_many_arguments)]
pub fn verify_frames(
    renderer: &mut Renderer,
    scene: &Scene,
    settings: &Settings,
    runs: Runs,
    frames: u32,
    size: (u32, u32),
    check: &[u32],
    progress: impl FnMut(u32, u32),
) -> Result<Vec<VerifyOutput>> {
    let checks = frame_checks(scene, settings, size, check);
    let meta = Checked {
        scene: scene.path.display().to_string(),
        settings: settings.clone(),
        backend: renderer.backend(),
        check: check.to_vec(),
    };
    let work = Work {
        settings,
        runs: 0..runs.first,
        frames,
        check,
    };
    check_runs(
        renderer,
        scene,
        (&work, runs.most),
        (&meta, &checks),
        progress,
    )
}

/// Renders `work`'s runs, and while a frame fails and runs may be added (up to `most`),
/// doubles them; every checked frame's result at the last count, with the counts that
/// failed before it.
pub fn check_runs(
    renderer: &mut Renderer,
    scene: &Scene,
    (work, most): (&Work, u32),
    (meta, checks): (&Checked, &[FrameCheck]),
    mut progress: impl FnMut(u32, u32),
) -> Result<Vec<VerifyOutput>> {
    if work.runs.end < 2 {
        bail!("--runs must be at least 2 to estimate a variance");
    }
    let runs = Runs {
        first: work.runs.end,
        most: most.max(work.runs.end),
    };
    let mut totals: Vec<Sums> = checks.iter().map(FrameCheck::sums).collect();
    let mut failed_at_runs = Vec::new();
    let mut stage = Work {
        runs: work.runs.clone(),
        ..*work
    };
    loop {
        let target = stage.runs.end;
        render_blocks(
            renderer,
            scene,
            &stage,
            checks,
            |r| progress(r, target),
            |k, b| totals[k].combine(&b),
        )?;
        let mut outs = outputs(meta, checks, &totals, runs.most);
        let failed = outs.iter().any(|o| o.report.verdict != "PASS");
        match runs.after(target).filter(|_| failed) {
            Some(next) => {
                failed_at_runs.push(target);
                stage.runs = target..next;
            }
            None => {
                outs.iter_mut()
                    .for_each(|o| o.report.failed_at_runs = failed_at_runs.clone());
                return Ok(outs);
            }
        }
    }
}

/// What a checked frame's report names besides its numbers.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Checked {
    pub scene: String,
    pub settings: Settings,
    pub backend: crate::render::Backend,
    /// The checked frames (indices).
    pub check: Vec<u32>,
}

/// The check of every frame from its runs' sums, of a verify that may take up to `most`
/// runs (0: the runs it has).
pub fn outputs(
    meta: &Checked,
    checks: &[FrameCheck],
    totals: &[Sums],
    most: u32,
) -> Vec<VerifyOutput> {
    checks
        .iter()
        .zip(totals)
        .zip(&meta.check)
        .map(|((c, t), &f)| {
            let mut out = c.finish(t, most);
            let rep = &mut out.report;
            (rep.scene, rep.runs, rep.frames) = (meta.scene.clone(), t.runs, f + 1);
            (rep.settings, rep.backend) = (meta.settings.clone(), meta.backend);
            out
        })
        .collect()
}

/// Each checked frame's reference, as the runs will be checked against it.
pub fn frame_checks(
    scene: &Scene,
    settings: &Settings,
    (w, h): (u32, u32),
    check: &[u32],
) -> Vec<FrameCheck> {
    check
        .iter()
        .map(|&f| {
            let at = scene.at(f);
            let u = at.frame_uniforms(settings, w, h, f);
            let r = cache::reference_cached(&at, &u, REFERENCE_SAMPLES);
            FrameCheck::new(r, w, h)
        })
        .collect()
}

/// The runs one process renders (run r has seed `settings.seed + r`), in blocks of
/// `BLOCK_RUNS` runs that start at multiples of it.
pub struct Work<'a> {
    pub settings: &'a Settings,
    pub runs: std::ops::Range<u32>,
    pub frames: u32,
    pub check: &'a [u32],
}

/// The number of blocks `runs` runs make (the last may be short).
pub fn block_count(runs: u32) -> u32 {
    runs.div_ceil(BLOCK_RUNS)
}

/// Renders the runs of `work`, handing every block's sums of checked frame k to
/// `keep(k, sums)`, in block order; `progress` gets the runs done.
pub fn render_blocks(
    renderer: &mut Renderer,
    scene: &Scene,
    work: &Work,
    checks: &[FrameCheck],
    mut progress: impl FnMut(u32),
    mut keep: impl FnMut(usize, Sums),
) -> Result<()> {
    let mut start = work.runs.start;
    while start < work.runs.end {
        let end = ((start / BLOCK_RUNS + 1) * BLOCK_RUNS).min(work.runs.end);
        let mut sums: Vec<Sums> = checks.iter().map(FrameCheck::sums).collect();
        for r in start..end {
            let s = Settings {
                seed: work.settings.seed.wrapping_add(r),
                ..work.settings.clone()
            };
            renderer.reset()?;
            for f in 0..work.frames {
                renderer.frame(scene, &s, f)?;
                if let Some(k) = work.check.iter().position(|&c| c == f) {
                    checks[k].add_run(&mut sums[k], &renderer.image()?);
                }
            }
            progress(r + 1);
        }
        sums.into_iter().enumerate().for_each(|(k, s)| keep(k, s));
        start = end;
    }
    Ok(())
}
