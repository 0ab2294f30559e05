//! `restir sweep`: error against time over a grid of methods (issue 4; DESIGN.md
//! section 7): plain Monte Carlo light sampling, RIS alone, ReSTIR biased and unbiased
//! with spatial, temporal or both, each at several candidate counts; every frame's time
//! (GPU timestamps) and error against the exact reference.

use crate::render::Renderer;
use anyhow::Result;
use restir_eval::plot::{Plot, Series};
use restir_scene::{Mis, Scene, Settings};
use std::fmt::Write;
use std::path::Path;

#[derive(Clone, Debug)]
pub struct Method {
    pub name: String,
    /// The curve it belongs to; `param` is its position on it.
    pub family: String,
    pub param: u32,
    pub settings: Settings,
    /// Independent one-candidate samples averaged per frame (plain Monte Carlo), else 1.
    pub spp: u32,
    pub frames: u32,
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct Row {
    pub method: String,
    pub family: String,
    pub param: u32,
    pub candidates: u32,
    pub spp: u32,
    pub unbiased: bool,
    pub temporal: bool,
    pub spatial: bool,
    pub mis: String,
    pub frame: u32,
    pub ms: f64,
    pub cumulative_ms: f64,
    pub rel_mse: f64,
    pub mse: f64,
    pub ssim: f64,
}

pub const CANDIDATES: [u32; 4] = [1, 10, 50, 100];
/// How many independent RIS frames the same-candidate-count baseline averages.
pub const AVERAGED: [u32; 4] = [1, 4, 16, 64];

/// The family of RIS with M = `c`, several frames averaged.
pub fn averaged_family(c: u32) -> String {
    format!("RIS M={c} averaged")
}

/// The default grid; `base` supplies the seed, radius and light sampler.
pub fn methods(base: &Settings, frames: u32) -> Vec<Method> {
    let ris = Settings {
        temporal: false,
        spatial: false,
        unbiased: true,
        ..base.clone()
    };
    let mut out = Vec::new();
    for spp in [1, 4, 16, 64, 256] {
        let s = Settings {
            candidates: 1,
            ..ris.clone()
        };
        out.push(Method {
            name: format!("MC {spp} spp"),
            family: "MC".into(),
            param: spp,
            settings: s,
            spp,
            frames: 1,
        });
    }
    // Up to 8192 candidates, so that RIS's time to an error ReSTIR reaches is measured, not
    // extrapolated.
    for m in [
        1, 4, 10, 16, 32, 50, 64, 100, 128, 256, 512, 1024, 2048, 4096, 8192,
    ] {
        let s = Settings {
            candidates: m,
            ..ris.clone()
        };
        out.push(Method {
            name: format!("RIS M={m}"),
            family: "RIS".into(),
            param: m,
            settings: s,
            spp: 1,
            frames: 1,
        });
    }
    // RIS at each ReSTIR candidate count with K independent frames averaged (K times the
    // cost, 1/K the variance): the baseline at the same candidate count.
    for c in CANDIDATES {
        for k in AVERAGED {
            out.push(Method {
                name: format!("RIS M={c} x{k} averaged"),
                family: averaged_family(c),
                param: k,
                settings: Settings {
                    candidates: c,
                    ..ris.clone()
                },
                spp: k,
                frames: 1,
            });
        }
    }
    for unbiased in [false, true] {
        for (reuse, temporal, spatial) in [
            ("spatial", false, true),
            ("temporal", true, false),
            ("both", true, true),
        ] {
            for c in CANDIDATES {
                let mode = if unbiased { "unbiased" } else { "biased" };
                let s = Settings {
                    candidates: c,
                    temporal,
                    spatial,
                    unbiased,
                    ..base.clone()
                };
                out.push(Method {
                    name: format!("ReSTIR {mode} {reuse} C={c}"),
                    family: format!("ReSTIR {mode} {reuse}"),
                    param: c,
                    settings: s,
                    spp: 1,
                    frames,
                });
            }
        }
    }
    for c in CANDIDATES {
        let s = Settings {
            candidates: c,
            unbiased: true,
            mis: Mis::Pairwise,
            ..base.clone()
        };
        let (family, name) = (
            "ReSTIR pairwise both".to_string(),
            format!("ReSTIR pairwise both C={c}"),
        );
        out.push(Method {
            name,
            family,
            param: c,
            settings: s,
            spp: 1,
            frames,
        });
    }
    out
}

/// Runs every method from a fresh history; `progress` gets the number done.
pub fn run(
    renderer: &mut Renderer,
    scene: &Scene,
    methods: &[Method],
    (w, h): (u32, u32),
    mut progress: impl FnMut(usize),
) -> Result<Vec<Row>> {
    let u = methods[0].settings.frame_uniforms(scene, w, h, 0);
    let reference = restir_cpu::reference(scene, &u);
    let mut rows = Vec::new();
    for (k, m) in methods.iter().enumerate() {
        // One throwaway frame first: the first use of a mode builds its pipelines.
        renderer.reset()?;
        renderer.frame(scene, &m.settings, 0)?;
        renderer.reset()?;
        let mut cumulative = 0.0;
        for f in 0..m.frames {
            let (mut ms, mut acc) = (0.0, vec![[0.0f32; 4]; (w * h) as usize]);
            for s in 0..m.spp {
                let settings = Settings {
                    seed: m.settings.seed.wrapping_add(s * 7919),
                    ..m.settings.clone()
                };
                ms += renderer.frame(scene, &settings, f)?.ms;
                for (a, p) in acc.iter_mut().zip(renderer.image()?) {
                    for c in 0..4 {
                        a[c] += p[c] / m.spp as f32;
                    }
                }
            }
            cumulative += ms;
            let e = restir_eval::error_metrics(&acc, &reference);
            rows.push(Row {
                method: m.name.clone(),
                family: m.family.clone(),
                param: m.param,
                candidates: m.settings.candidates,
                spp: m.spp,
                unbiased: m.settings.unbiased,
                temporal: m.settings.temporal,
                spatial: m.settings.spatial,
                mis: format!("{:?}", m.settings.mis),
                frame: f + 1,
                ms,
                cumulative_ms: cumulative,
                rel_mse: e.rel_mse,
                mse: e.mse,
                ssim: restir_eval::ssim(&acc, &reference, w, h, scene.film.exposure),
            });
        }
        progress(k + 1);
    }
    Ok(rows)
}

/// One point per method: (median ms per frame, last frame's relMSE, its SSIM), by family.
fn curves(rows: &[Row]) -> Vec<(String, Vec<(u32, f64, f64, f64)>)> {
    let mut out: Vec<(String, Vec<(u32, f64, f64, f64)>)> = Vec::new();
    let mut names: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    names.dedup();
    for name in names {
        let of: Vec<&Row> = rows.iter().filter(|r| r.method == name).collect();
        let last = of.last().unwrap();
        let mut ms: Vec<f64> = of.iter().map(|r| r.ms).collect();
        let point = (
            last.param,
            restir_eval::median(&mut ms),
            last.rel_mse,
            last.ssim,
        );
        match out.iter_mut().find(|(f, _)| *f == last.family) {
            Some((_, v)) => v.push(point),
            None => out.push((last.family.clone(), vec![point])),
        }
    }
    for (_, v) in &mut out {
        v.sort_by(|a, b| a.1.total_cmp(&b.1));
    }
    out
}

/// Every ReSTIR run as (family, C, ms per frame, relMSE), by family, then C.
fn restir_runs(cs: &[(String, Vec<(u32, f64, f64, f64)>)]) -> Vec<(&str, u32, f64, f64)> {
    let mut out = Vec::new();
    for (family, v) in cs.iter().filter(|(f, _)| f.starts_with("ReSTIR")) {
        let mut v = v.clone();
        v.sort_by_key(|p| p.0);
        out.extend(
            v.into_iter()
                .map(|(c, ms, e, _)| (family.as_str(), c, ms, e)),
        );
    }
    out
}

/// Log-log interpolation of y at x along points sorted by x; None outside their range.
fn interp(points: &[(f64, f64)], x: f64) -> Option<f64> {
    points
        .windows(2)
        .find(|p| p[0].0 <= x && x <= p[1].0)
        .map(|p| {
            let t = (x.ln() - p[0].0.ln()) / (p[1].0.ln() - p[0].0.ln()).max(1e-300);
            (p[0].1.ln() + t * (p[1].1.ln() - p[0].1.ln())).exp()
        })
}

/// The first time along the curve at which the error reaches `target` (log-log).
fn time_to(points: &[(f64, f64)], target: f64) -> Option<f64> {
    if let Some(p) = points.first() {
        if p.1 <= target {
            return Some(p.0);
        }
    }
    points
        .windows(2)
        .find(|p| p[0].1 > target && p[1].1 <= target)
        .map(|p| {
            let t = (target.ln() - p[0].1.ln()) / (p[1].1.ln() - p[0].1.ln());
            (p[0].0.ln() + t * (p[1].0.ln() - p[0].0.ln())).exp()
        })
}

/// The equal-error and equal-time tables (Markdown).
pub fn tables(rows: &[Row], frames: u32) -> String {
    let cs = curves(rows);
    let pts = |f: &str| -> Vec<(f64, f64)> {
        cs.iter()
            .find(|(n, _)| n == f)
            .map(|(_, v)| v.iter().map(|p| (p.1, p.2)).collect())
            .unwrap_or_default()
    };
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    for (_, v) in &cs {
        for p in v {
            lo = lo.min(p.2);
            hi = hi.max(p.2);
        }
    }
    let targets: Vec<f64> = [1.0, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01]
        .into_iter()
        .filter(|t| *t >= lo && *t <= hi)
        .collect();
    let mut s = String::new();
    let _ = writeln!(
        s,
        "Equal error: ms per frame to reach a relMSE (ReSTIR: at frame {frames}; log-log interpolation between \
         grid points; - = not reached in the grid; >Nx = the baseline did not reach it, N is its slowest point's time over this one's)\n"
    );
    let _ = write!(s, "| method |");
    for t in &targets {
        let _ = write!(s, " relMSE {t} | vs MC | vs RIS |");
    }
    let _ = writeln!(s);
    let _ = writeln!(s, "|---|{}", "---:|---:|---:|".repeat(targets.len()));
    for (family, _) in &cs {
        let _ = write!(s, "| {family} |");
        for &t in &targets {
            let me = time_to(&pts(family), t);
            let mc = time_to(&pts("MC"), t);
            let ris = time_to(&pts("RIS"), t);
            let cell = |v: Option<f64>| v.map(|v| format!("{v:.1}")).unwrap_or("-".into());
            // A baseline that never reaches the target took at least its slowest point's
            // time: the speedup is then a lower bound.
            let slowest = |f: &str| pts(f).iter().map(|p| p.0).fold(0.0, f64::max);
            let ratio = |base: Option<f64>, f: &str| match (base, me) {
                (Some(b), Some(m)) => format!("{:.1}x", b / m),
                (None, Some(m)) if slowest(f) > 0.0 => format!(">{:.1}x", slowest(f) / m),
                _ => "-".into(),
            };
            let _ = write!(
                s,
                " {} | {} | {} |",
                cell(me),
                ratio(mc, "MC"),
                ratio(ris, "RIS")
            );
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(
        s,
        "\nSame candidate count: each ReSTIR run (C candidates, relMSE at frame {frames}) against RIS with M = C, \
         K = {AVERAGED:?} independent frames averaged, the time K frames take to reach that relMSE \
         (log-log interpolation; >Nx = 64 frames did not reach it)\n"
    );
    let _ = writeln!(
        s,
        "| method | C | ms per frame | relMSE | RIS M=C averaged, ms | ratio |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
    for (family, c, ms, e) in restir_runs(&cs) {
        let base = pts(&averaged_family(c));
        let slowest = base.iter().map(|p| p.0).fold(0.0, f64::max);
        let (t, ratio) = match time_to(&base, e) {
            Some(t) => (format!("{t:.1}"), format!("{:.1}x", t / ms)),
            None if slowest > 0.0 => ("-".into(), format!(">{:.1}x", slowest / ms)),
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(s, "| {family} | {c} | {ms:.1} | {e:.4} | {t} | {ratio} |");
    }
    // Equal time at each ReSTIR run's own cost: ReSTIR's ms per frame hardly varies with
    // C (its fixed passes dominate), so fixed budgets would rarely fall inside its range.
    let _ = writeln!(
        s,
        "\nEqual time: each ReSTIR run's relMSE at frame {frames} against what RIS and MC reach in the same ms per frame \
         (log-log interpolation; - = outside their range; ratio = baseline relMSE / ReSTIR relMSE)\n"
    );
    let _ = writeln!(
        s,
        "| method | C | ms per frame | relMSE | RIS relMSE | ratio | MC relMSE | ratio |"
    );
    let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|---:|---:|");
    for (family, c, ms, e) in restir_runs(&cs) {
        let at = |f: &str| interp(&pts(f), ms);
        let cell = |b: Option<f64>| match b {
            Some(b) => format!("{b:.4} | {:.1}x", b / e),
            None => "- | -".into(),
        };
        let _ = writeln!(
            s,
            "| {family} | {c} | {ms:.1} | {e:.4} | {} | {} |",
            cell(at("RIS")),
            cell(at("MC"))
        );
    }
    s
}

/// sweep.csv, the tables (sweep.md) and the plots.
pub fn write(rows: &[Row], frames: u32, dir: &Path) -> Result<()> {
    let mut csv = String::from("method,family,param,candidates,spp,unbiased,temporal,spatial,mis,frame,ms,cumulative_ms,rel_mse,mse,ssim\n");
    for r in rows {
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{:.6e},{:.6e},{:.6}",
            r.method,
            r.family,
            r.param,
            r.candidates,
            r.spp,
            r.unbiased,
            r.temporal,
            r.spatial,
            r.mis,
            r.frame,
            r.ms,
            r.cumulative_ms,
            r.rel_mse,
            r.mse,
            r.ssim
        );
    }
    let path = dir.join("sweep.csv");
    restir_eval::write_atomic(&path, |tmp| Ok(std::fs::write(tmp, &csv)?))?;
    let md = dir.join("sweep.md");
    let t = tables(rows, frames);
    restir_eval::write_atomic(&md, |tmp| Ok(std::fs::write(tmp, &t)?))?;
    let cs = curves(rows);
    Plot {
        title: format!(
            "relMSE against ms per frame (ReSTIR at frame {frames}; points: spp, M or C)"
        ),
        x_label: "ms per frame".into(),
        y_label: "relMSE".into(),
        log_x: true,
        log_y: true,
        series: cs
            .iter()
            .filter(|(f, _)| !f.ends_with("averaged"))
            .map(|(f, v)| {
                let mut v = v.clone();
                v.sort_by_key(|p| p.0);
                Series {
                    name: f.clone(),
                    points: v.iter().map(|p| (p.1, p.2)).collect(),
                }
            })
            .collect(),
    }
    .write_png(&dir.join("sweep_relmse_vs_ms.png"))?;
    for (what, idx, file, log_y) in [
        ("relMSE", 2usize, "sweep_relmse_vs_candidates.png", true),
        ("SSIM", 3, "sweep_ssim_vs_candidates.png", false),
    ] {
        let series = cs
            .iter()
            .filter(|(f, _)| f == "RIS" || f.ends_with("both") || f.ends_with("temporal"))
            .map(|(f, v)| {
                let mut pts: Vec<(f64, f64)> = v
                    .iter()
                    .filter(|p| CANDIDATES.contains(&p.0))
                    .map(|p| (p.0 as f64, if idx == 2 { p.2 } else { p.3 }))
                    .collect();
                pts.sort_by(|a, b| a.0.total_cmp(&b.0));
                Series {
                    name: f.clone(),
                    points: pts,
                }
            })
            .collect();
        Plot {
            title: format!("{what} against candidates C (ReSTIR at frame {frames})"),
            x_label: "candidates C".into(),
            y_label: what.into(),
            log_x: true,
            log_y,
            series,
        }
        .write_png(&dir.join(file))?;
    }
    let mut per_frame = Vec::new();
    for (f, _) in cs.iter().filter(|(f, _)| f.starts_with("ReSTIR")) {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| &r.family == f && r.param == 10)
            .map(|r| (r.frame as f64, r.rel_mse))
            .collect();
        per_frame.push(Series {
            name: f.clone(),
            points: pts,
        });
    }
    Plot {
        title: "relMSE over frames (C = 10)".into(),
        x_label: "frame".into(),
        y_label: "relMSE".into(),
        log_x: false,
        log_y: true,
        series: per_frame,
    }
    .write_png(&dir.join("sweep_relmse_vs_frame.png"))?;
    Ok(())
}
