//! `restir sweep`: error against time over a grid of methods (docs/design.md
//! section 7): plain Monte Carlo light sampling, RIS alone, ReSTIR biased and unbiased
//! with spatial, temporal or both, each at several candidate counts; every frame's time
//! (GPU timestamps) and error against the exact reference.

use crate::render::Renderer;
use anyhow::Result;
use restir_frame::{Mis, PointRis, Settings};
use restir_scene::Scene;

pub mod animated;
pub mod shard;
mod tables;
pub use tables::{tables, write, write_rows};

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

#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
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

/// RIS alone (no reuse) with `base`'s seed, radius and light sampler: the settings of
/// the MC and RIS baselines.
pub fn ris_only(base: &Settings) -> Settings {
    Settings {
        temporal: false,
        spatial: false,
        unbiased: true,
        ..base.clone()
    }
}

/// Gives each method the still cap of its own reuse (`restir_frame::default_temporal_cap`:
/// 20 with spatial reuse, 10,000 with temporal reuse alone), where the command line gives
/// none: the base is the default mode's, whose cap spatial families must not take.
pub fn own_caps(methods: &mut [Method]) {
    for m in methods {
        let s = &mut m.settings;
        s.temporal_cap = restir_frame::default_temporal_cap(s.spatial, s.temporal_permutation);
    }
}

/// `base` with point lights weighed by their drawn candidates (`PointRis::Counted`): the
/// families are named by their counts, and selected exactly a scene of L point lights
/// would give every count from L up one image.
pub fn counted(base: &Settings) -> Settings {
    Settings {
        point_ris: PointRis::Counted,
        ..base.clone()
    }
}

/// The default grid; `base` supplies the seed, radius and light sampler.
pub fn methods(base: &Settings, frames: u32) -> Vec<Method> {
    let base = &counted(base);
    let mut out = baselines(&ris_only(base));
    out.extend(restir_methods(base, frames));
    out
}

/// MC at 1 to 256 spp, RIS at M = 1 to 8192, and RIS at each ReSTIR candidate count
/// averaged over K frames; all one frame, from `ris`.
fn baselines(ris: &Settings) -> Vec<Method> {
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
    out
}

/// ReSTIR biased (1/M) and unbiased (1/Z) with spatial, temporal or both reuse, and
/// pairwise MIS with both and with temporal reuse alone (the command line's default mode),
/// at each candidate count, `frames` frames each. Every family sets its own reuse and MIS:
/// the base is the command line's mode, which has neither spatial reuse nor 1/Z.
fn restir_methods(base: &Settings, frames: u32) -> Vec<Method> {
    let reuses = [
        ("spatial", false, true),
        ("temporal", true, false),
        ("both", true, true),
    ];
    let mut families = Vec::new();
    for (mode, unbiased, mis) in [
        ("biased", false, Mis::OneOverZ),
        ("unbiased", true, Mis::OneOverZ),
    ] {
        families.extend(reuses.map(|(reuse, t, sp)| (mode, unbiased, mis, reuse, t, sp)));
    }
    families.push(("pairwise", true, Mis::Pairwise, "both", true, true));
    families.push(("pairwise", true, Mis::Pairwise, "temporal", true, false));
    let mut out = Vec::new();
    for (mode, unbiased, mis, reuse, temporal, spatial) in families {
        for c in CANDIDATES {
            out.push(Method {
                name: format!("ReSTIR {mode} {reuse} C={c}"),
                family: format!("ReSTIR {mode} {reuse}"),
                param: c,
                settings: Settings {
                    candidates: c,
                    temporal,
                    spatial,
                    unbiased,
                    mis,
                    ..base.clone()
                },
                spp: 1,
                frames,
            });
        }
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
    // Each frame of an animation against its own reference; a still scene has one.
    let frames = match scene.frames() {
        Some(_) => methods.iter().map(|m| m.frames).max().unwrap_or(1),
        None => 1,
    };
    let references: Vec<Vec<[f32; 4]>> = (0..frames)
        .map(|f| {
            let at = scene.at(f);
            restir_cpu::reference(&at, &at.frame_uniforms(&methods[0].settings, w, h, f))
        })
        .collect();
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
            let reference = &references[(f as usize).min(references.len() - 1)];
            let e = restir_eval::error_metrics(&acc, reference);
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
                ssim: restir_eval::ssim(&acc, reference, w, h, scene.film.exposure),
            });
        }
        progress(k + 1);
    }
    Ok(rows)
}
