//! The sweep's tables (equal error, same candidate count, equal time), CSV and plots.

use super::{averaged_family, Row, AVERAGED, CANDIDATES};
use anyhow::Result;
use restir_eval::plot::{Plot, Series};
use std::fmt::Write;
use std::path::Path;

/// One point per method: (median ms per frame, last frame's relMSE, its SSIM), by family.
fn curves(rows: &[Row]) -> Curves {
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
fn restir_runs(cs: &Curves) -> Vec<(&str, u32, f64, f64)> {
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
pub(super) fn interp(points: &[(f64, f64)], x: f64) -> Option<f64> {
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

type Curves = Vec<(String, Vec<(u32, f64, f64, f64)>)>;

/// A family's (ms, relMSE) points, in order of time; none for a family not in the grid.
fn pts(cs: &Curves, family: &str) -> Vec<(f64, f64)> {
    cs.iter()
        .find(|(n, _)| n == family)
        .map(|(_, v)| v.iter().map(|p| (p.1, p.2)).collect())
        .unwrap_or_default()
}

/// The slowest time a family reached in the grid (0 for none).
fn slowest(cs: &Curves, family: &str) -> f64 {
    pts(cs, family).iter().map(|p| p.0).fold(0.0, f64::max)
}

/// The equal-error, same-candidate-count and equal-time tables (Markdown).
pub fn tables(rows: &[Row], frames: u32) -> String {
    let cs = curves(rows);
    let mut s = String::new();
    equal_error(&mut s, &cs, frames);
    same_candidates(&mut s, &cs, frames);
    equal_time(&mut s, &cs, frames);
    s
}

/// ms per frame to reach each relMSE target within the grid's range, against MC and RIS.
fn equal_error(s: &mut String, cs: &Curves, frames: u32) {
    let (mut lo, mut hi) = (f64::MAX, 0.0f64);
    for (_, v) in cs {
        for p in v {
            lo = lo.min(p.2);
            hi = hi.max(p.2);
        }
    }
    let targets: Vec<f64> = [1.0, 0.5, 0.3, 0.2, 0.1, 0.05, 0.02, 0.01]
        .into_iter()
        .filter(|t| *t >= lo && *t <= hi)
        .collect();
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
    for (family, _) in cs {
        let _ = write!(s, "| {family} |");
        for &t in &targets {
            let me = time_to(&pts(cs, family), t);
            let cell = |v: Option<f64>| v.map(|v| format!("{v:.1}")).unwrap_or("-".into());
            // A baseline that never reaches the target took at least its slowest point's
            // time: the speedup is then a lower bound.
            let ratio = |f: &str| match (time_to(&pts(cs, f), t), me) {
                (Some(b), Some(m)) => format!("{:.1}x", b / m),
                (None, Some(m)) if slowest(cs, f) > 0.0 => format!(">{:.1}x", slowest(cs, f) / m),
                _ => "-".into(),
            };
            let _ = write!(s, " {} | {} | {} |", cell(me), ratio("MC"), ratio("RIS"));
        }
        let _ = writeln!(s);
    }
}

/// Each ReSTIR run against RIS with M = C averaged over K frames, at the run's relMSE.
fn same_candidates(s: &mut String, cs: &Curves, frames: u32) {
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
    for (family, c, ms, e) in restir_runs(cs) {
        let base = averaged_family(c);
        let (t, ratio) = match time_to(&pts(cs, &base), e) {
            Some(t) => (format!("{t:.1}"), format!("{:.1}x", t / ms)),
            None if slowest(cs, &base) > 0.0 => {
                ("-".into(), format!(">{:.1}x", slowest(cs, &base) / ms))
            }
            None => ("-".into(), "-".into()),
        };
        let _ = writeln!(s, "| {family} | {c} | {ms:.1} | {e:.4} | {t} | {ratio} |");
    }
}

/// Equal time at each ReSTIR run's own cost: ReSTIR's ms per frame hardly varies with C
/// (its fixed passes dominate), so fixed budgets would rarely fall inside its range.
fn equal_time(s: &mut String, cs: &Curves, frames: u32) {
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
    for (family, c, ms, e) in restir_runs(cs) {
        let at = |f: &str| interp(&pts(cs, f), ms);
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
}

/// sweep.csv, the tables (sweep.md) and the plots.
pub fn write(rows: &[Row], frames: u32, dir: &Path) -> Result<()> {
    write_rows(rows, dir)?;
    let md = dir.join("sweep.md");
    let t = tables(rows, frames);
    restir_eval::write_atomic(&md, |tmp| Ok(std::fs::write(tmp, &t)?))?;
    plots(rows, frames, dir)
}

/// Every frame of every run as OUT/sweep.csv.
pub fn write_rows(rows: &[Row], dir: &Path) -> Result<()> {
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
    restir_eval::write_atomic(&path, |tmp| Ok(std::fs::write(tmp, &csv)?))
}

fn plots(rows: &[Row], frames: u32, dir: &Path) -> Result<()> {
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
