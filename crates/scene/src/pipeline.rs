//! The passes of one frame, their order and their data flow, shared by the GPU and the
//! CPU twin so that both run exactly the same schedule.
//!
//! Data flow of frame t (DESIGN.md section 2); `current`/`previous` G-buffers swap
//! roles every frame, `stored` holds the reservoirs that shading kept for frame t + 1:
//!
//! ```text
//! gbuffer          camera, BVH                       -> gbuffer.current
//! presample_lights lights, alias table               -> light_tiles (presampled only)
//! initial_ris      gbuffer.current, lights or tiles  -> A
//! visibility       A, BVH                            -> A   (W := 0 where occluded)
//! temporal_reuse   A, stored, gbuffer.previous       -> B
//! spatial_reuse    B -> A -> B ... (n iterations)    -> the last written slot
//! shade            last slot, gbuffer.current, BVH   -> image, stored
//! ```

use crate::file::Scene;
use crate::shared::*;

/// The passes. The name is the key everywhere: WGSL file, CPU twin, GPU label, bench row.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Pass {
    Gbuffer,
    PresampleLights,
    InitialRis,
    Visibility,
    TemporalReuse,
    SpatialReuse,
    Shade,
}

impl Pass {
    pub const ALL: [Pass; 7] = [
        Pass::Gbuffer,
        Pass::PresampleLights,
        Pass::InitialRis,
        Pass::Visibility,
        Pass::TemporalReuse,
        Pass::SpatialReuse,
        Pass::Shade,
    ];
    pub fn name(self) -> &'static str {
        match self {
            Pass::Gbuffer => "gbuffer",
            Pass::PresampleLights => "presample_lights",
            Pass::InitialRis => "initial_ris",
            Pass::Visibility => "visibility",
            Pass::TemporalReuse => "temporal_reuse",
            Pass::SpatialReuse => "spatial_reuse",
            Pass::Shade => "shade",
        }
    }
}

/// The two live reservoir buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    A,
    B,
}

impl Slot {
    pub fn other(self) -> Slot {
        match self {
            Slot::A => Slot::B,
            Slot::B => Slot::A,
        }
    }
}

/// One dispatch: a pass, its spatial iteration, and the reservoir slots it reads and writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dispatch {
    pub pass: Pass,
    pub iteration: u32,
    pub input: Slot,
    pub output: Slot,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Mis {
    /// Z = the confidence of every reservoir whose source pixel can produce the sample.
    OneOverZ,
    /// Generalised balance heuristic over the source pixels' visible targets, applied to
    /// the selected sample after selection (DESIGN.md section 3).
    Balance,
    /// Pairwise MIS: each reused reservoir weighed against the pixel's own, with the
    /// shadowed target at the pixel (docs/estimators.md).
    Pairwise,
}

/// A deliberately broken estimator, implemented in the CPU twin only, so that tests and
/// `restir verify --defect` can show that the unbiasedness check rejects it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Defect {
    None = 0,
    /// Reuse weights without the reused reservoir's W (the seed implementation's bug).
    NoNeighborW = 1,
    /// Z counts every reservoir's confidence, visible or not.
    ZWithoutVisibility = 2,
}

/// How RIS draws its candidate lights (the source pdf; `lights`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum LightSamplerKind {
    Uniform,
    /// In proportion to power, through the scene's alias table.
    Power,
    /// In proportion to power, presampled into light tiles once per frame; each 8 x 8
    /// pixel block draws its candidates uniformly from one tile. Every candidate is still
    /// distributed by power (the source pdf), so RIS stays unbiased; candidates in a block
    /// are correlated, and RIS reads one small tile instead of a large light list.
    Presampled,
}

/// Renderer settings (the command line's defaults are those of `Settings::default`).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Settings {
    pub candidates: u32,
    pub spatial_neighbors: u32,
    pub spatial_iterations: u32,
    pub spatial_radius: f32,
    pub temporal_cap: f32,
    pub temporal: bool,
    pub spatial: bool,
    pub unbiased: bool,
    pub mis: Mis,
    /// Select reused samples with the shadowed target p_hat_q * V(x_q, y) instead of
    /// p_hat_q (one shadow ray per reused candidate; see docs/estimators.md).
    pub reuse_visibility: bool,
    pub seed: u32,
    pub defect: Defect,
    pub light_sampler: LightSamplerKind,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            candidates: 32,
            spatial_neighbors: 5,
            spatial_iterations: 1,
            spatial_radius: 30.0,
            temporal_cap: 20.0,
            temporal: true,
            spatial: true,
            unbiased: false,
            mis: Mis::OneOverZ,
            reuse_visibility: false,
            seed: 0,
            defect: Defect::None,
            light_sampler: LightSamplerKind::Uniform,
        }
    }
}

impl Settings {
    /// Checks ranges the renderer relies on; the message names the option.
    pub fn validate(&self) -> Result<(), String> {
        if self.candidates == 0 {
            return Err("--candidates must be at least 1".into());
        }
        if self.spatial_neighbors > MAX_NEIGHBORS {
            return Err(format!(
                "--spatial-neighbors must be at most {MAX_NEIGHBORS}"
            ));
        }
        if !(self.spatial_radius.is_finite() && self.spatial_radius >= 1.0) {
            return Err(format!(
                "--spatial-radius must be at least 1 pixel, got {}",
                self.spatial_radius
            ));
        }
        if !(self.temporal_cap.is_finite() && self.temporal_cap > 0.0) {
            return Err(format!(
                "--temporal-cap must be positive, got {}",
                self.temporal_cap
            ));
        }
        Ok(())
    }

    /// The dispatches of one frame in order.
    pub fn schedule(&self) -> Vec<Dispatch> {
        let d = |pass, iteration, input, output| Dispatch {
            pass,
            iteration,
            input,
            output,
        };
        let mut out = vec![d(Pass::Gbuffer, 0, Slot::A, Slot::A)];
        if self.light_sampler == LightSamplerKind::Presampled {
            out.push(d(Pass::PresampleLights, 0, Slot::A, Slot::A));
        }
        out.push(d(Pass::InitialRis, 0, Slot::A, Slot::A));
        out.push(d(Pass::Visibility, 0, Slot::A, Slot::A));
        let mut cur = Slot::A;
        if self.temporal {
            out.push(d(Pass::TemporalReuse, 0, cur, cur.other()));
            cur = cur.other();
        }
        if self.spatial {
            for i in 0..self.spatial_iterations {
                out.push(d(Pass::SpatialReuse, i, cur, cur.other()));
                cur = cur.other();
            }
        }
        out.push(d(Pass::Shade, 0, cur, cur));
        out
    }

    /// The uniforms of frame `frame` (a static camera: the previous camera is the current one).
    pub fn frame_uniforms(
        &self,
        scene: &Scene,
        width: u32,
        height: u32,
        frame: u32,
    ) -> FrameUniforms {
        let camera = scene.camera.build(width, height);
        FrameUniforms {
            camera,
            prev_camera: camera,
            width,
            height,
            frame,
            seed: self.seed,
            candidates: self.candidates,
            light_count: scene.lights.len() as u32,
            node_count: scene.bvh.nodes.len() as u32,
            unbiased: self.unbiased as u32,
            mis: match self.mis {
                Mis::OneOverZ => MIS_ONE_OVER_Z,
                Mis::Balance => MIS_BALANCE,
                Mis::Pairwise => MIS_PAIRWISE,
            },
            spatial_neighbors: self.spatial_neighbors,
            spatial_radius: self.spatial_radius,
            temporal_cap: self.temporal_cap,
            ray_offset: ray_offset(scene.extent),
            // Pairwise MIS always selects with the shadowed target (its own code path), so
            // it needs no flag of its own here.
            reuse_visibility: self.reuse_visibility as u32,
            shade_ray: (!self.unbiased && !self.reuse_visibility && (self.temporal || self.spatial))
                as u32,
            defect: self.defect as u32,
            light_sampler: match self.light_sampler {
                LightSamplerKind::Uniform => LIGHT_SAMPLER_UNIFORM,
                LightSamplerKind::Power => LIGHT_SAMPLER_POWER,
                LightSamplerKind::Presampled => LIGHT_SAMPLER_PRESAMPLED,
            },
            ..Default::default()
        }
    }
}

/// Shadow rays start this far off the surface, relative to the scene's size.
pub fn ray_offset(extent: f32) -> f32 {
    1e-4 * extent
}
