//! `restir` (no subcommand): render frames, write the image, the reference and the report.

use super::prepare;
use crate::cli::RenderArgs;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::*;
use anyhow::Result;
use restir::artefacts::{FrameArtefacts, Tracker};
use restir::render::{Backend, Renderer};
use restir_frame::{Pass, Settings};
use restir_scene::Scene;
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::time::Instant;

type Image = Vec<[f32; 4]>;

/// What every step reads and none changes: kept together so that the steps take one
/// argument for the run instead of six.
struct Job<'a> {
    cli: &'a RenderArgs,
    scene: &'a Scene,
    settings: &'a Settings,
    width: u32,
    height: u32,
    animated: bool,
    out: &'a Staged,
    load_ms: f64,
}

/// The last frame's exact reference and the milliseconds it took.
struct Reference {
    image: Image,
    ms: f64,
}

/// What the frame loop leaves for the images and the report.
struct Sequence {
    per_frame: Vec<FrameReport>,
    /// The last image read back (every frame's where something needs it).
    image: Image,
    /// The sequence as one animated PNG, beside its reference with --reference.
    preview: Vec<Vec<u8>>,
    tracker: Option<Tracker>,
    /// With --accumulate, the mean since the last change.
    mean: Option<super::accumulate::Accumulator>,
}

pub fn render(cli: RenderArgs) -> Result<()> {
    let loading = std::time::Instant::now();
    let (scene, mut settings) = prepare(&cli.scene, &cli.mode)?;
    let load_ms = loading.elapsed().as_secs_f64() * 1e3;
    let scene = if cli.still {
        super::held_still(scene)
    } else {
        scene
    };
    let out = Staged::begin(&cli.out)?;
    let (width, height) = cli.size.unwrap_or((scene.film.width, scene.film.height));
    crate::limits::check(&scene, (width, height), crate::limits::Work::Render(&cli))?;
    let ctx = cli.mode.gpu(&mut settings)?;
    let adapter = adapter_of(&ctx);
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let job = Job {
        cli: &cli,
        scene: &scene,
        settings: &settings,
        width,
        height,
        animated: scene.animation.is_some(),
        out: &out,
        load_ms,
    };
    let mut outputs = Vec::new();
    let reference = job.reference(&mut outputs)?;
    let seq = job.frames(&mut renderer, reference.as_ref())?;
    job.write_images(&seq, &mut outputs)?;
    let timing_source = match &ctx {
        Some(c) if c.timestamps => "GPU timestamp queries",
        _ => "wall clock",
    };
    let report = job.report(&renderer, adapter, timing_source, reference, seq, outputs);
    write_json(&out.path("report.json"), &report)?;
    out.commit()?;
    println!(
        "{} {}x{}, {} frames, median {:.2} ms/frame on {} -> {}",
        scene.path.display(),
        width,
        height,
        cli.frames,
        report.median_frame_ms,
        report.adapter,
        cli.out.display()
    );
    Ok(())
}

impl Job<'_> {
    fn reference_at(&self, f: u32) -> Image {
        let at = self.scene.at(f);
        let u = at.frame_uniforms(self.settings, self.width, self.height, f);
        restir_cpu::reference(&at, &u)
    }

    /// With --reference, the last frame's, written before any frame renders.
    fn reference(&self, outputs: &mut Vec<String>) -> Result<Option<Reference>> {
        if !self.cli.reference {
            return Ok(None);
        }
        let (width, height, out) = (self.width, self.height, self.out);
        let t = Instant::now();
        let r = self.reference_at(self.cli.frames - 1);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        restir_eval::write_exr(&out.path("reference.exr"), width, height, &r)?;
        let exposure = self.scene.film.exposure;
        restir_eval::write_png(&out.path("reference.png"), width, height, &r, exposure)?;
        let path = out.final_path("reference.exr");
        outputs.push(path.display().to_string());
        outputs.push(out.final_path("reference.png").display().to_string());
        eprintln!(
            "reference{}: {} lights x {} pixels in {:.0} ms -> {}",
            if self.animated {
                " (last frame; every frame's is computed for its error)"
            } else {
                ""
            },
            self.scene.lights.len(),
            width * height,
            ms,
            path.display()
        );
        Ok(Some(Reference { image: r, ms }))
    }

    /// Renders every frame, printing a line for each, then the artefacts' summary.
    fn frames(&self, renderer: &mut Renderer, reference: Option<&Reference>) -> Result<Sequence> {
        let progress = Progress::new(self.cli.frames as usize, "frames").without_log_lines();
        if self.animated {
            // Not `create_dir_all`: after a signal removed the staging folder, that would
            // make it again, and leave it behind.
            std::fs::create_dir(self.out.path("frames"))?;
        }
        let mut seq = Sequence {
            per_frame: Vec::new(),
            image: Vec::new(),
            preview: Vec::new(),
            tracker: (self.animated && self.cli.reference)
                .then(|| Tracker::new(self.width, self.height, self.settings)),
            mean: self.cli.accumulate.then(Default::default),
        };
        if let Some(a) = self.scene.animation.as_ref().filter(|a| a.moving_objects) {
            let mut ms: Vec<f64> = a.geometry.iter().map(|g| g.build_ms).collect();
            eprintln!(
                "moving objects: their trees built once at load in {:.2} ms, refitted and joined for {} frames in {:.2} ms each (median)",
                a.object_trees_ms,
                ms.len(),
                restir_eval::median(&mut ms)
            );
        }
        for frame in 0..self.cli.frames {
            let report = self.frame(renderer, reference, frame, &mut seq)?;
            progress.println(&frame_line(&report));
            progress.set(frame as usize + 1);
            seq.per_frame.push(report);
        }
        progress.finish();
        if let Some(t) = &seq.tracker {
            print_artefacts(t, &seq.per_frame);
        }
        if !restir_eval::all_finite(&seq.image) {
            eprintln!("warning: the image holds NaN or Inf values");
        }
        Ok(seq)
    }

    /// Frame `frame` (0-based): renders it, reads it back where needed, writes it for an
    /// animation and measures it against its reference.
    fn frame(
        &self,
        renderer: &mut Renderer,
        reference: Option<&Reference>,
        frame: u32,
        seq: &mut Sequence,
    ) -> Result<FrameReport> {
        let last = frame + 1 == self.cli.frames;
        let ft = renderer.frame(self.scene, self.settings, frame)?;
        let mut accumulated = None;
        if last || reference.is_some() || self.animated || seq.mean.is_some() {
            seq.image = renderer.image()?;
        }
        if let Some(mean) = &mut seq.mean {
            let (image, n) = mean.add(&self.scene.at(frame), &seq.image);
            (seq.image, accumulated) = (image, Some(n));
        }
        if self.animated {
            self.write_frame(frame, &seq.image)?;
        }
        // A still scene's one reference, or this frame's of an animation (the last one's
        // computed once, at the start).
        let frame_reference: Option<Cow<[[f32; 4]]>> =
            reference.map(|r| match self.animated && !last {
                true => self.reference_at(frame).into(),
                false => r.image.as_slice().into(),
            });
        if let (Some(r), true) = (&frame_reference, self.animated && self.cli.frames_exr) {
            let name = format!("frames/{:04}_reference.exr", frame + 1);
            restir_eval::write_exr(&self.out.path(&name), self.width, self.height, r)?;
        }
        let error = frame_reference
            .as_ref()
            .map(|r| restir_eval::error_metrics(&seq.image, r));
        if self.animated {
            let preview = self.preview_frame(&seq.image, frame_reference.as_deref());
            seq.preview.push(preview);
        }
        let artefacts: Option<FrameArtefacts> = match (&mut seq.tracker, &frame_reference) {
            (Some(t), Some(r)) => Some(t.frame(self.scene, frame, &seq.image, r)),
            _ => None,
        };
        let pixels = (self.width * self.height) as f64;
        let rays_per_pixel: BTreeMap<&'static str, f64> = ft
            .rays
            .iter()
            .map(|(&p, &n)| (p, n as f64 / pixels))
            .collect();
        Ok(FrameReport {
            frame: frame + 1,
            ms: ft.ms,
            passes_ms: ft.passes_ms,
            frame_rays_per_pixel: rays_per_pixel.values().sum(),
            rays_per_pixel,
            error,
            accumulated,
            artefacts,
        })
    }

    /// An animation's frame as frames/NNNN.png, and .exr with --frames-exr.
    fn write_frame(&self, frame: u32, image: &[[f32; 4]]) -> Result<()> {
        let (width, height) = (self.width, self.height);
        let name = format!("frames/{:04}", frame + 1);
        let png = self.out.path(&format!("{name}.png"));
        restir_eval::write_png(&png, width, height, image, self.scene.film.exposure)?;
        if self.cli.frames_exr {
            restir_eval::write_exr(&self.out.path(&format!("{name}.exr")), width, height, image)?;
        }
        Ok(())
    }

    /// One frame of preview.png: the image, beside its reference where there is one.
    fn preview_frame(&self, image: &[[f32; 4]], reference: Option<&[[f32; 4]]>) -> Vec<u8> {
        let frame_rgb = restir_eval::tonemap(image, self.scene.film.exposure);
        match reference {
            Some(r) => {
                let r = restir_eval::tonemap(r, self.scene.film.exposure);
                restir_eval::side_by_side(self.width, self.height, &frame_rgb, &r)
            }
            None => frame_rgb,
        }
    }

    /// The last image as final.png and final.exr, and an animation's preview.png.
    fn write_images(&self, seq: &Sequence, outputs: &mut Vec<String>) -> Result<()> {
        let (width, height, out) = (self.width, self.height, self.out);
        let exposure = self.scene.film.exposure;
        restir_eval::write_png(&out.path("final.png"), width, height, &seq.image, exposure)?;
        restir_eval::write_exr(&out.path("final.exr"), width, height, &seq.image)?;
        if self.animated {
            let pw = if self.cli.reference { 2 * width } else { width };
            restir_eval::write_apng(&out.path("preview.png"), pw, height, &seq.preview, 125)?;
            outputs.push(out.final_path("preview.png").display().to_string());
        }
        outputs.push(out.final_path("final.png").display().to_string());
        outputs.push(out.final_path("final.exr").display().to_string());
        Ok(())
    }

    fn report(
        &self,
        renderer: &Renderer,
        adapter: String,
        timing_source: &'static str,
        reference: Option<Reference>,
        seq: Sequence,
        outputs: Vec<String>,
    ) -> Report {
        let (median_frame_ms, median_pass_ms) = medians(&seq.per_frame);
        let scene = self.scene;
        let moving = scene.animation.as_ref().filter(|a| a.moving_objects);
        let per_frame = seq.per_frame;
        Report {
            command: std::env::args().collect::<Vec<_>>().join(" "),
            scene: scene.path.display().to_string(),
            width: self.width,
            height: self.height,
            frames: self.cli.frames,
            settings: self.settings.clone(),
            backend: renderer.backend(),
            adapter,
            timing_source,
            twin_speed_paths: match renderer.backend() {
                Backend::Cpu => restir_cpu::fast::enabled(),
                Backend::Gpu => Vec::new(),
            },
            median_frame_ms,
            median_pass_ms,
            load_ms: self.load_ms,
            object_trees_ms: moving.map(|a| a.object_trees_ms),
            bvh_build_ms: moving.map(|a| a.geometry.iter().map(|g| g.build_ms).collect()),
            lag: seq.tracker.as_ref().map(|t| t.lag()),
            reference: reference.map(|r| ReferenceReport {
                file: self.out.final_path("reference.exr").display().to_string(),
                ms: r.ms,
                clipped_fraction: restir_eval::clipped_fraction(&r.image, scene.film.exposure),
                first_frame: per_frame.first().and_then(|f| f.error),
                last_frame: per_frame.last().and_then(|f| f.error),
            }),
            per_frame,
            memory: Memory::of(self.width, self.height),
            exposure: scene.film.exposure,
            outputs,
        }
    }
}

fn frame_line(f: &FrameReport) -> String {
    match &f.error {
        Some(e) => format!(
            "frame {:>4}  {:>9.2} ms  relMSE {:.5}  energy {:.4}",
            f.frame, f.ms, e.rel_mse, e.energy_ratio
        ),
        None => format!("frame {:>4}  {:>9.2} ms", f.frame, f.ms),
    }
}

/// The artefacts' means over frames and each light change's lag, on stderr.
fn print_artefacts(t: &Tracker, per_frame: &[FrameReport]) {
    let a: Vec<&FrameArtefacts> = per_frame
        .iter()
        .filter_map(|f| f.artefacts.as_ref())
        .collect();
    let mean = |v: Vec<f64>| match v.len() {
        0 => "-".to_string(),
        n => format!("{:.4}", v.iter().sum::<f64>() / n as f64),
    };
    eprintln!(
        "artefacts (means over frames): flicker {}, relMSE disoccluded {} vs rest {}, error autocorrelation {} at 1 px, {} at 4 px",
        mean(a.iter().filter_map(|a| a.flicker).collect()),
        mean(a.iter().filter_map(|a| a.disocclusion_rel_mse).collect()),
        mean(a.iter().map(|a| a.rest_rel_mse).collect()),
        mean(a.iter().map(|a| a.error_autocorrelation[0]).collect()),
        mean(a.iter().map(|a| a.error_autocorrelation[2]).collect()),
    );
    for e in t.lag() {
        eprintln!(
            "lag: a light {} at frame {} ({} pixels where it gives over 10%): within 5% after {}",
            e.change,
            e.frame,
            e.region_pixels,
            e.frames_to_within_5pct
                .map_or("never".to_string(), |k| format!("{k} frames"))
        );
    }
}

/// Medians of the frame time and of each pass's, over the frames after the first (which
/// pays for pipeline warm-up).
fn medians(per_frame: &[FrameReport]) -> (f64, BTreeMap<&'static str, f64>) {
    let steady: Vec<&FrameReport> = per_frame
        .iter()
        .skip(if per_frame.len() > 1 { 1 } else { 0 })
        .collect();
    let median_frame_ms = restir_eval::median(&mut steady.iter().map(|f| f.ms).collect::<Vec<_>>());
    let mut median_pass_ms = BTreeMap::new();
    for p in Pass::ALL {
        let mut v: Vec<f64> = steady
            .iter()
            .filter_map(|f| f.passes_ms.get(p.name()).copied())
            .collect();
        if !v.is_empty() {
            median_pass_ms.insert(p.name(), restir_eval::median(&mut v));
        }
    }
    (median_frame_ms, median_pass_ms)
}
