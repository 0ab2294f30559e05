//! `restir` (no subcommand): render frames, write the image, the reference and the report.

use super::prepare;
use crate::cli::RenderArgs;
use crate::output::Staged;
use crate::progress::Progress;
use crate::report::*;
use anyhow::Result;
use restir::render::Renderer;
use restir_frame::Pass;
use std::collections::BTreeMap;
use std::time::Instant;

pub fn render(cli: RenderArgs) -> Result<()> {
    let (scene, settings) = prepare(&cli.scene, &cli.mode)?;
    let out = Staged::begin(&cli.out)?;
    let scene_path = scene.path.clone();
    let (width, height) = cli.size.unwrap_or((scene.film.width, scene.film.height));
    crate::limits::check(
        &scene,
        (width, height),
        crate::limits::RENDER_IMAGE_BYTES,
        cli.mode.max_memory,
    )?;
    let ctx = cli.mode.gpu()?;
    let adapter = adapter_of(&ctx);
    let mut renderer = Renderer::new(ctx.as_ref(), &scene, width, height)?;
    let backend = renderer.backend();
    let mut outputs = Vec::new();

    let animated = scene.animation.is_some();
    let reference_at = |f: u32| {
        let at = scene.at(f);
        restir_cpu::reference(&at, &at.frame_uniforms(&settings, width, height, f))
    };
    let reference = if cli.reference {
        let t = Instant::now();
        let r = reference_at(cli.frames - 1);
        let ms = t.elapsed().as_secs_f64() * 1e3;
        restir_eval::write_exr(&out.path("reference.exr"), width, height, &r)?;
        restir_eval::write_png(
            &out.path("reference.png"),
            width,
            height,
            &r,
            scene.film.exposure,
        )?;
        let path = out.final_path("reference.exr");
        outputs.push(path.display().to_string());
        outputs.push(out.final_path("reference.png").display().to_string());
        eprintln!(
            "reference{}: {} lights x {} pixels in {:.0} ms -> {}",
            if animated {
                " (last frame; every frame's is computed for its error)"
            } else {
                ""
            },
            scene.lights.len(),
            width * height,
            ms,
            path.display()
        );
        Some((r, ms))
    } else {
        None
    };

    let progress = Progress::new(cli.frames as usize, "frames").without_log_lines();
    let mut per_frame = Vec::new();
    let mut image = Vec::new();
    if animated {
        std::fs::create_dir_all(out.path("frames"))?;
    }
    // The sequence as one animated PNG, beside its reference with --reference.
    let mut preview: Vec<Vec<u8>> = Vec::new();
    let mut tracker = (animated && cli.reference)
        .then(|| restir::artefacts::Tracker::new(width, height, &settings));
    if let Some(a) = scene.animation.as_ref().filter(|a| a.moving_objects) {
        let mut ms: Vec<f64> = a.geometry.iter().map(|g| g.build_ms).collect();
        eprintln!(
            "moving objects: {} BVHs built at load, {:.2} ms each (median)",
            ms.len(),
            restir_eval::median(&mut ms)
        );
    }
    for frame in 0..cli.frames {
        let last = frame + 1 == cli.frames;
        let ft = renderer.frame(&scene, &settings, frame)?;
        let (ms, passes_ms) = (ft.ms, ft.passes_ms);
        if last || reference.is_some() || animated {
            image = renderer.image()?;
        }
        if animated {
            let name = format!("frames/{:04}", frame + 1);
            let png = out.path(&format!("{name}.png"));
            restir_eval::write_png(&png, width, height, &image, scene.film.exposure)?;
            if cli.frames_exr {
                restir_eval::write_exr(&out.path(&format!("{name}.exr")), width, height, &image)?;
            }
        }
        // A still scene's one reference, or this frame's of an animation (the last one's
        // computed once, at the start).
        let frame_reference: Option<std::borrow::Cow<[[f32; 4]]>> =
            reference.as_ref().map(|(r, _)| match animated && !last {
                true => reference_at(frame).into(),
                false => r.as_slice().into(),
            });
        let error = frame_reference
            .as_ref()
            .map(|r| restir_eval::error_metrics(&image, r));
        if animated {
            let frame_rgb = restir_eval::tonemap(&image, scene.film.exposure);
            preview.push(match &frame_reference {
                Some(r) => {
                    let r = restir_eval::tonemap(r, scene.film.exposure);
                    restir_eval::side_by_side(width, height, &frame_rgb, &r)
                }
                None => frame_rgb,
            });
        }
        let artefacts = match (&mut tracker, &frame_reference) {
            (Some(t), Some(r)) => Some(t.frame(&scene, frame, &image, r)),
            _ => None,
        };
        progress.println(&match &error {
            Some(e) => format!(
                "frame {:>4}  {:>9.2} ms  relMSE {:.5}  energy {:.4}",
                frame + 1,
                ms,
                e.rel_mse,
                e.energy_ratio
            ),
            None => format!("frame {:>4}  {:>9.2} ms", frame + 1, ms),
        });
        progress.set(frame as usize + 1);
        per_frame.push(FrameReport {
            frame: frame + 1,
            ms,
            passes_ms,
            error,
            artefacts,
        });
    }
    progress.finish();
    if let Some(t) = &tracker {
        let a: Vec<&restir::artefacts::FrameArtefacts> = per_frame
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
                e.frames_to_within_5pct.map_or("never".to_string(), |k| format!("{k} frames"))
            );
        }
    }
    if !restir_eval::all_finite(&image) {
        eprintln!("warning: the image holds NaN or Inf values");
    }

    restir_eval::write_png(
        &out.path("final.png"),
        width,
        height,
        &image,
        scene.film.exposure,
    )?;
    restir_eval::write_exr(&out.path("final.exr"), width, height, &image)?;
    if animated {
        let pw = if cli.reference { 2 * width } else { width };
        restir_eval::write_apng(&out.path("preview.png"), pw, height, &preview, 125)?;
        outputs.push(out.final_path("preview.png").display().to_string());
    }
    outputs.push(out.final_path("final.png").display().to_string());
    outputs.push(out.final_path("final.exr").display().to_string());

    // Medians over frames after the first (which pays for pipeline warm-up).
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
    let report = Report {
        command: std::env::args().collect::<Vec<_>>().join(" "),
        scene: scene_path.display().to_string(),
        width,
        height,
        frames: cli.frames,
        settings,
        backend,
        adapter,
        timing_source: match &ctx {
            Some(c) if c.timestamps => "GPU timestamp queries",
            _ => "wall clock",
        },
        median_frame_ms,
        median_pass_ms,
        bvh_build_ms: scene
            .animation
            .as_ref()
            .filter(|a| a.moving_objects)
            .map(|a| a.geometry.iter().map(|g| g.build_ms).collect()),
        lag: tracker.as_ref().map(|t| t.lag()),
        reference: reference.as_ref().map(|(r, ms)| ReferenceReport {
            file: out.final_path("reference.exr").display().to_string(),
            ms: *ms,
            clipped_fraction: restir_eval::clipped_fraction(r, scene.film.exposure),
            first_frame: per_frame.first().and_then(|f| f.error),
            last_frame: per_frame.last().and_then(|f| f.error),
        }),
        per_frame,
        memory: Memory::of(width, height),
        exposure: scene.film.exposure,
        outputs,
    };
    write_json(&out.path("report.json"), &report)?;
    out.commit()?;
    println!(
        "{} {}x{}, {} frames, median {:.2} ms/frame on {} -> {}",
        scene_path.display(),
        width,
        height,
        cli.frames,
        median_frame_ms,
        report.adapter,
        cli.out.display()
    );
    Ok(())
}
