//! `restir sweep --animated`: every method over the whole animation, each frame against
//! its own reference. Plain Monte Carlo and RIS render each frame afresh (neither can
//! accumulate while things move); ReSTIR carries its history. Compared at equal time per
//! frame: the mean over frames of relMSE at the mean ms per frame.

use super::{Method, Row};
use restir_eval::plot::{Plot, Series};
use restir_frame::{Mis, Settings};
use std::fmt::Write;

/// The animated grid: MC at 1 to 64 spp, RIS at M = 1 to 4096, ReSTIR biased, 1/Z and
/// pairwise (both reuses) and pairwise temporal-only at C = 1, 10, 100.
pub fn methods(base: &Settings, frames: u32) -> Vec<Method> {
    let base = &super::counted(base);
    let ris = super::ris_only(base);
    let mut out = Vec::new();
    let mut push = |name: String, family: &str, param: u32, settings: Settings, spp: u32| {
        out.push(Method {
            name,
            family: family.into(),
            param,
            settings,
            spp,
            frames,
        })
    };
    for spp in [1, 4, 16, 64] {
        let s = Settings {
            candidates: 1,
            ..ris.clone()
        };
        push(format!("MC {spp} spp"), "MC", spp, s, spp);
    }
    for m in [1, 4, 16, 64, 256, 1024, 4096] {
        let s = Settings {
            candidates: m,
            ..ris.clone()
        };
        push(format!("RIS M={m}"), "RIS", m, s, 1);
    }
    for (family, unbiased, mis, temporal, spatial) in [
        ("ReSTIR biased both", false, Mis::OneOverZ, true, true),
        ("ReSTIR unbiased both", true, Mis::OneOverZ, true, true),
        ("ReSTIR pairwise both", true, Mis::Pairwise, true, true),
        ("ReSTIR pairwise temporal", true, Mis::Pairwise, true, false),
    ] {
        for c in [1, 10, 100] {
            let s = Settings {
                candidates: c,
                unbiased,
                mis,
                temporal,
                spatial,
                ..base.clone()
            };
            push(format!("{family} C={c}"), family, c, s, 1);
        }
    }
    out
}

/// (method, family, param, mean ms per frame, mean relMSE over frames), in run order.
fn means(rows: &[Row]) -> Vec<(String, String, u32, f64, f64)> {
    let mut names: Vec<&str> = rows.iter().map(|r| r.method.as_str()).collect();
    names.dedup();
    names
        .into_iter()
        .map(|name| {
            let of: Vec<&Row> = rows.iter().filter(|r| r.method == name).collect();
            let n = of.len() as f64;
            let ms = of.iter().map(|r| r.ms).sum::<f64>() / n;
            let e = of.iter().map(|r| r.rel_mse).sum::<f64>() / n;
            (name.to_string(), of[0].family.clone(), of[0].param, ms, e)
        })
        .collect()
}

/// The equal-time table (Markdown).
pub fn table(rows: &[Row]) -> String {
    let m = means(rows);
    let curve = |family: &str| {
        let mut v: Vec<(f64, f64)> = m
            .iter()
            .filter(|r| r.1 == family)
            .map(|r| (r.3, r.4))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    };
    let (ris, mc) = (curve("RIS"), curve("MC"));
    let at = |c: &[(f64, f64)], ms: f64| super::tables::interp(c, ms);
    let mut t = String::from(
        "Animated, equal time: each method's mean relMSE over the frames of the animation (each frame against its own reference) at its mean ms per frame, against what RIS and MC reach in the same ms per frame (log-log interpolation over their grids, rendered afresh every frame; - = outside their range; ratio = baseline / method)\n\n| method | ms per frame | mean relMSE | RIS relMSE | ratio | MC relMSE | ratio |\n|---|---:|---:|---:|---:|---:|---:|\n",
    );
    let cell = |b: Option<f64>, e: f64| match b {
        Some(b) => (format!("{b:.4}"), format!("{:.1}x", b / e)),
        None => ("-".into(), "-".into()),
    };
    for (name, family, _, ms, e) in &m {
        if !family.starts_with("ReSTIR") {
            continue;
        }
        let (r, rr) = cell(at(&ris, *ms), *e);
        let (c, cr) = cell(at(&mc, *ms), *e);
        let _ = writeln!(t, "| {name} | {ms:.1} | {e:.4} | {r} | {rr} | {c} | {cr} |");
    }
    t.push_str("\nBaselines (mean over frames):\n\n| method | ms per frame | mean relMSE |\n|---|---:|---:|\n");
    for (name, family, _, ms, e) in &m {
        if !family.starts_with("ReSTIR") {
            let _ = writeln!(t, "| {name} | {ms:.1} | {e:.4} |");
        }
    }
    t
}

/// relMSE against frame for ReSTIR at C = 10 and the baselines nearest its time.
pub fn plot(rows: &[Row], path: &std::path::Path) -> anyhow::Result<()> {
    let m = means(rows);
    let restir_ms: Vec<f64> = m
        .iter()
        .filter(|r| r.1.starts_with("ReSTIR") && r.2 == 10)
        .map(|r| r.3)
        .collect();
    let typical = restir_ms.iter().sum::<f64>() / restir_ms.len().max(1) as f64;
    let nearest = |family: &str| {
        m.iter()
            .filter(|r| r.1 == family)
            .min_by(|a, b| (a.3 - typical).abs().total_cmp(&(b.3 - typical).abs()))
            .map(|r| r.0.clone())
    };
    let mut chosen: Vec<String> = m
        .iter()
        .filter(|r| r.1.starts_with("ReSTIR") && r.2 == 10)
        .map(|r| r.0.clone())
        .collect();
    chosen.extend(nearest("RIS"));
    chosen.extend(nearest("MC"));
    let series = chosen
        .iter()
        .map(|name| Series {
            name: name.clone(),
            points: rows
                .iter()
                .filter(|r| &r.method == name)
                .map(|r| (r.frame as f64, r.rel_mse))
                .collect(),
        })
        .collect();
    Plot {
        title: "relMSE against frame (ReSTIR C = 10; RIS and MC near its time)".into(),
        x_label: "frame".into(),
        y_label: "relMSE".into(),
        log_x: false,
        log_y: true,
        series,
    }
    .write_png(path)
}
