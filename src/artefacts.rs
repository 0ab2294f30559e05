//! Temporal artefacts of one rendered sequence, measured against each frame's exact
//! reference (luminance throughout):
//!
//! - flicker: how much the error changes from frame to frame, sum((e_t - e_{t-1})^2) /
//!   sum(R_t^2) with e = image - reference (0 for the reference itself, and for an error
//!   that stays put);
//! - disocclusion: relMSE over the pixels whose surface the previous frame did not see
//!   (the temporal-reuse reprojection test fails: `restir_cpu::temporal_reuse::reprojected`)
//!   against relMSE over the rest;
//! - correlation: the error image's autocorrelation at 1, 2, 4 and 8 pixels (mean of the
//!   horizontal and vertical shifts): blotchy noise stays correlated at larger shifts;
//! - lag: when a light appears (or switches on) or vanishes (or switches off), the region
//!   where its light is over 10% of the reference (this frame's, or the previous frame's
//!   for a vanished light), and the frames until that region's energy is within 5% of its
//!   reference (a biased mode whose bias exceeds 5% there never is).

use restir_eval::luminance;
use restir_frame::{FrameUniforms, GBufferEntry, Settings, NO_LIGHT};
use restir_scene::Scene;

pub const SHIFTS: [usize; 4] = [1, 2, 4, 8];

#[derive(Clone, Debug, serde::Serialize)]
pub struct FrameArtefacts {
    pub flicker: Option<f64>,
    pub disoccluded_pixels: usize,
    pub disocclusion_rel_mse: Option<f64>,
    pub rest_rel_mse: f64,
    /// At SHIFTS pixels.
    pub error_autocorrelation: [f64; 4],
}

#[derive(Clone, Debug, serde::Serialize)]
pub struct LagEvent {
    /// The frame (1-based) whose light list gained or lost the light.
    pub frame: u32,
    /// "appeared" or "vanished".
    pub change: &'static str,
    pub region_pixels: usize,
    /// Region energy / its reference energy, from the event frame on.
    pub energy_ratio: Vec<f64>,
    /// Frames after the event until within 5% (0: already at the event frame).
    pub frames_to_within_5pct: Option<u32>,
}

pub struct Tracker {
    w: u32,
    h: u32,
    settings: Settings,
    prev: Option<(Vec<f64>, Vec<f64>, Vec<GBufferEntry>)>,
    events: Vec<(LagEvent, Vec<bool>)>,
}

fn rel_mse(err: &[f64], reference: &[f64], mask: impl Fn(usize) -> bool) -> Option<f64> {
    let (mut sum, mut n) = (0.0, 0usize);
    let mean: f64 = reference.iter().sum::<f64>() / reference.len().max(1) as f64;
    let eps = restir_eval::REL_MSE_EPS * mean * mean;
    for i in (0..err.len()).filter(|&i| mask(i)) {
        let d = reference[i] * reference[i] + eps;
        if d > 0.0 {
            sum += err[i] * err[i] / d;
        }
        n += 1;
    }
    (n > 0).then(|| sum / n as f64)
}

impl Tracker {
    pub fn new(w: u32, h: u32, settings: &Settings) -> Self {
        Tracker {
            w,
            h,
            settings: settings.clone(),
            prev: None,
            events: Vec::new(),
        }
    }

    /// Frame f (0-based) of the loaded scene, its image and reference.
    pub fn frame(
        &mut self,
        scene: &Scene,
        f: u32,
        image: &[[f32; 4]],
        reference: &[[f32; 4]],
    ) -> FrameArtefacts {
        let (w, h) = (self.w as usize, self.h as usize);
        let at = scene.at(f);
        let u = at.frame_uniforms(&self.settings, self.w, self.h, f);
        let gbuf: Vec<GBufferEntry> = (0..w * h)
            .map(|i| restir_cpu::gbuffer_pixel(&at, &u, (i % w) as u32, (i / w) as u32))
            .collect();
        let r: Vec<f64> = reference.iter().map(luminance).collect();
        let e: Vec<f64> = image
            .iter()
            .zip(&r)
            .map(|(p, r)| luminance(p) - r)
            .collect();
        let disoccluded = self.disoccluded(&at, &u, f, &gbuf);
        let flicker = self.flicker(&e, &r);
        let error_autocorrelation = autocorrelation(&e, w, h);
        self.start_lag_events(&at, f, &gbuf, &r);
        self.follow_lag_events(&e, &r);
        let out = FrameArtefacts {
            flicker,
            disoccluded_pixels: disoccluded.iter().filter(|&&d| d).count(),
            disocclusion_rel_mse: rel_mse(&e, &r, |i| disoccluded[i]),
            rest_rel_mse: rel_mse(&e, &r, |i| !disoccluded[i] && gbuf[i].hit != 0).unwrap_or(0.0),
            error_autocorrelation,
        };
        self.prev = Some((e, r, gbuf));
        out
    }

    /// The pixels whose surface the previous frame did not see (none at the first frame).
    fn disoccluded(
        &self,
        at: &Scene,
        u: &FrameUniforms,
        f: u32,
        gbuf: &[GBufferEntry],
    ) -> Vec<bool> {
        match &self.prev {
            Some((_, _, g_prev)) if f > 0 => gbuf
                .iter()
                .map(|g| {
                    g.hit != 0
                        && restir_cpu::temporal_reuse::reprojected(at, u, g, g_prev, (0, 0))
                            .is_none()
                })
                .collect(),
            _ => vec![false; self.w as usize * self.h as usize],
        }
    }

    fn flicker(&self, e: &[f64], r: &[f64]) -> Option<f64> {
        let r2: f64 = r.iter().map(|x| x * x).sum();
        self.prev.as_ref().map(|(e_prev, _, _)| {
            let d: f64 = e.iter().zip(e_prev).map(|(a, b)| (a - b) * (a - b)).sum();
            if r2 > 0.0 {
                d / r2
            } else {
                0.0
            }
        })
    }

    /// A light appeared or vanished: follow the region it lights (lit).
    fn start_lag_events(&mut self, at: &Scene, f: u32, gbuf: &[GBufferEntry], r: &[f64]) {
        let (true, Some((_, r_prev, g_prev))) = (f > 0, &self.prev) else {
            return;
        };
        for (change, c) in light_changes(at, gbuf, g_prev) {
            let region: Vec<bool> = (0..self.w as usize * self.h as usize)
                .map(|i| c[i] > 0.1 * r[i].max(r_prev[i]))
                .collect();
            let n = region.iter().filter(|&&b| b).count();
            if n > 0 {
                let ev = LagEvent {
                    frame: f + 1,
                    change,
                    region_pixels: n,
                    energy_ratio: Vec::new(),
                    frames_to_within_5pct: None,
                };
                self.events.push((ev, region));
            }
        }
    }

    /// Every event's region energy over its reference's at this frame.
    fn follow_lag_events(&mut self, e: &[f64], r: &[f64]) {
        let n = self.w as usize * self.h as usize;
        for (ev, region) in &mut self.events {
            let (mut img, mut re) = (0.0, 0.0);
            for i in (0..n).filter(|&i| region[i]) {
                img += e[i] + r[i];
                re += r[i];
            }
            let ratio = if re > 0.0 { img / re } else { 1.0 };
            if ev.frames_to_within_5pct.is_none() && (ratio - 1.0).abs() <= 0.05 {
                ev.frames_to_within_5pct = Some(ev.energy_ratio.len() as u32);
            }
            ev.energy_ratio.push(ratio);
        }
    }

    pub fn lag(&self) -> Vec<LagEvent> {
        self.events.iter().map(|(e, _)| e.clone()).collect()
    }
}

/// The error's autocorrelation at SHIFTS pixels, the mean of the horizontal and vertical
/// shifts.
fn autocorrelation(e: &[f64], w: usize, h: usize) -> [f64; 4] {
    let e2: f64 = e.iter().map(|x| x * x).sum();
    SHIFTS.map(|s| {
        let mut c = 0.0;
        for y in 0..h {
            for x in 0..w {
                let i = y * w + x;
                if x + s < w {
                    c += 0.5 * e[i] * e[i + s];
                }
                if y + s < h {
                    c += 0.5 * e[i] * e[i + s * w];
                }
            }
        }
        if e2 > 0.0 {
            c / e2
        } else {
            0.0
        }
    })
}

/// Each light that appeared (lighting this frame's surfaces) or vanished (lighting the
/// previous frame's), with its unshadowed light per pixel where visible.
fn light_changes(
    at: &Scene,
    gbuf: &[GBufferEntry],
    g_prev: &[GBufferEntry],
) -> Vec<(&'static str, Vec<f64>)> {
    let light = |g: &GBufferEntry, l: &restir_frame::Light, previous: bool| {
        let c =
            restir_cpu::geometry::luminance(restir_cpu::geometry::unshadowed(at, g, l, 0)) as f64;
        // Point lights (emitters never appear or vanish).
        let pos = restir_cpu::geometry::light_point(l, 0);
        if c > 0.0 && !restir_cpu::traversal::occluded_from(at, g, pos, previous) {
            c
        } else {
            0.0
        }
    };
    let appeared = (0..at.lights.len()).filter(|&k| at.light_links[k].to_previous == NO_LIGHT);
    let vanished = (0..at.prev_lights.len()).filter(|&k| at.light_links[k].to_current == NO_LIGHT);
    let mut changes: Vec<(&'static str, Vec<f64>)> = Vec::new();
    for k in appeared {
        changes.push((
            "appeared",
            gbuf.iter()
                .map(|g| light(g, &at.lights[k], false))
                .collect(),
        ));
    }
    for k in vanished {
        changes.push((
            "vanished",
            g_prev
                .iter()
                .map(|g| light(g, &at.prev_lights[k], true))
                .collect(),
        ));
    }
    changes
}
