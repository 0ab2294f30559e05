//! Renderer settings: what the command line chooses, checked, and the mode fields of the
//! frame uniforms that follow from them.

use crate::consts::*;
use crate::shared::FrameUniforms;

/// How unbiased reuse weighs its sources (`--mis`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Mis {
    /// Z = the confidence of every reservoir whose pixel sees the sample.
    OneOverZ,
    /// Generalised balance heuristic over the source pixels' visible targets, applied
    /// to the selected sample (docs/design.md section 3).
    Balance,
    /// Pairwise MIS against the pixel's own reservoir, with the shadowed target (two
    /// shadow rays per reused reservoir; docs/estimators.md).
    Pairwise,
}

/// The default mode's temporal cap in a frame where anything moved, against 20 in a still
/// one: on the creeping camera, the moving lights and the moving Cornell box the mean
/// error fell to 0.45-0.85 of the cap of 20's, on the other moving scenes to 0.93-1.00
/// (docs/results.md, "A shorter history under motion").
pub const MOTION_TEMPORAL_CAP: f32 = 5.0;

/// The temporal cap in a still frame with temporal reuse alone (the default mode): the
/// history grows with the frames, so that a still view converges as 1 / frames instead of
/// levelling off once the history is full (seed scene, 64x48: relMSE 0.00087 at 512
/// frames, 0.0100 with the cap of 20, 0.0015 with the cap of 20 and `--accumulate`;
/// docs/results.md, "A still view's history"). With spatial reuse the cap stays
/// [`SPATIAL_TEMPORAL_CAP`]: neighbours' long histories recombined frame after frame
/// raised the pairwise mode's error there (0.15 to 0.37 at 128 frames) and darkened the
/// biased one (energy 0.50 to 0.31). M stays within 10,001 times the candidates.
pub const STILL_TEMPORAL_CAP: f32 = 10_000.0;

/// The temporal cap in a still frame with spatial reuse or the temporal permutation,
/// which read other pixels' histories (Bitterli et al.'s 20).
pub const SPATIAL_TEMPORAL_CAP: f32 = 20.0;

/// RIS candidates in a frame whose history is shortened (anything moved, a light changed
/// its power), as a multiple of `--candidates`, in a scene of more lights than
/// `initial_ris` weighs all at once (`POINT_TARGET_TABLE`, where the light tree is the
/// default sampler): under motion the capped history leans on the frame's own candidates,
/// and among thousands of lights more candidates find the ones that matter. Default mode,
/// mean relMSE over frames 2-16: many_emitters_moving 0.813 -> 0.424 at 1.30x the frame
/// (0.68x the error per unit time; Mitsuba's time to its error 3.14x restir's), exact on
/// many_lights_moving 0.231 -> 0.145; with few lights they bought nothing
/// (moving_cornell 0.052-0.053 at 16, 32 and 64 candidates; moving_camera 0.116 -> 0.107
/// at about 1.1x the frame). docs/results.md, "More candidates under motion".
pub const MOTION_CANDIDATES_FACTOR: u32 = 3;

/// The motion candidates a scene of `light_count` lights gets where the command line gives
/// none: [`MOTION_CANDIDATES_FACTOR`] times `candidates` past `POINT_TARGET_TABLE` lights
/// (within `MAX_CANDIDATES`), else 0 (as `candidates`).
pub fn default_motion_candidates(candidates: u32, light_count: usize) -> u32 {
    match light_count > POINT_TARGET_TABLE as usize {
        true => candidates
            .saturating_mul(MOTION_CANDIDATES_FACTOR)
            .min(MAX_CANDIDATES),
        false => 0,
    }
}

/// The still-frame cap a mode gets where none is given (`--temporal-cap`):
/// [`SPATIAL_TEMPORAL_CAP`] where reuse reads other pixels' histories (spatial reuse, the
/// temporal permutation), [`STILL_TEMPORAL_CAP`] otherwise.
pub fn default_temporal_cap(spatial: bool, temporal_permutation: bool) -> f32 {
    match spatial || temporal_permutation {
        true => SPATIAL_TEMPORAL_CAP,
        false => STILL_TEMPORAL_CAP,
    }
}

/// The largest cap for `candidates`: (cap + 1) candidates within 16 MAX_CANDIDATES, so
/// that a history's M times the weights that `weights_stay_finite` bounds (MAX_CANDIDATES
/// of them below f32::MAX / 16) stays finite (docs/numerics.md). 8.4 million at 32.
pub fn history_cap(candidates: u32) -> f32 {
    (16.0 * MAX_CANDIDATES as f32 / candidates.max(1) as f32 - 1.0).max(1.0)
}

/// Whether this build has the deliberately broken estimators (the `defects` feature: the
/// tests' builds, never a release).
pub const DEFECTS: bool = cfg!(feature = "defects");

/// A deliberately broken estimator, implemented in the CPU twin only, so that tests and
/// `restir verify --defect` can show that the unbiasedness check rejects it. They take
/// effect only where `DEFECTS` (`FrameUniforms::defect` is 0 elsewhere, and every read of
/// it in the twin is then the constant 0: `restir_cpu::defect`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "kebab-case")]
pub enum Defect {
    #[cfg_attr(feature = "clap", value(skip))]
    None = 0,
    /// Reuse weights without the reused reservoir's W (the seed implementation's bug).
    NoNeighborW = 1,
    /// Z counts every reservoir's confidence, visible or not.
    ZWithoutVisibility = 2,
    /// The image scaled by 1.005 (a uniform 0.5% bias).
    ScaleImage = 3,
    /// The top-left block (a quarter of each side) scaled by 1.05 (a local 5% bias).
    ScaleRegion = 4,
    /// Temporal reuse evaluates the previous reservoir's target at the current surface
    /// with the current lights, not where and when the reservoir was made.
    PrevTargetAtCurrent = 5,
    /// Temporal reuse without light-id translation between frames: the previous
    /// reservoir's light index is read as an index into this frame's light list.
    NoLightTranslation = 6,
    /// Temporal reuse traces the previous reservoir's shadow rays through the current
    /// geometry (the approximation that keeping the previous BVH avoids).
    PrevVisibilityCurrentGeometry = 7,
    /// Three 4x4 tiles (on the middle row of tiles, at a quarter, a half and three
    /// quarters of the width) scaled by 1.2: a bias too small in area for blocks and the
    /// energy, which the tile limit must see.
    ScaleTiles = 8,
    /// Light from an emissive triangle scaled by 1.05 at points on one side of it (x
    /// above its first vertex's): a bias that follows an emitter, not the image's grid.
    EmitterSide = 9,
}

/// How RIS draws its candidate lights (the source pdf; `lights`; `--light-sampler`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum LightSamplerKind {
    /// Every light equally likely.
    Uniform,
    /// In proportion to power, through an alias table.
    Power,
    /// By power, presampled each frame into 128 tiles of 1024 lights; each 8x8 pixel
    /// block draws from one tile (coherent reads: use it for many lights). Every
    /// candidate is still distributed by power, so RIS stays unbiased.
    Presampled,
    /// Down a tree of the lights, at each node by its power over the squared distance to
    /// it (zero where the whole node is behind the surface): the lights near a pixel are
    /// drawn more, with the exact pmf of the path (many local emitters).
    Tree,
}

/// How `initial_ris` weighs point lights where it computes every light's target at once
/// (at most 16 lights, all points, no more than the candidates, drawn from the list:
/// `FrameUniforms::point_targets`; `--point-ris`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum PointRis {
    /// RIS over the M candidates the light sampler draws, each light weighed by how many of
    /// them it drew (the paper's estimator, grouped by light).
    #[default]
    Counted,
    /// Each light selected in proportion to its unshadowed target, W the targets' sum over
    /// the selected one's: the limit of infinitely many candidates, M only the
    /// reservoir's confidence (the seed scene's relMSE 12-15% lower than counted, with no
    /// draws; docs/results.md).
    Exact,
}

/// The light tree's tiles at an image size (`LightSamplerKind::Tree`): square blocks of
/// 16 pixels, or of 32, 64, ... where that many would leave a block fewer than 64 of the
/// light-tile buffer's entries; each block gets an equal share of the buffer, at most
/// `TREE_TILE_ENTRIES` (a tree draw costs about 24 node weights: more entries cost more
/// than the candidates they spare correlating). Returns (block side, blocks a row,
/// entries a block).
pub fn tree_tiles(width: u32, height: u32) -> (u32, u32, u32) {
    let total = (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as u64;
    let mut side = 16u32;
    let blocks = |s: u32| width.div_ceil(s) as u64 * height.div_ceil(s) as u64;
    while blocks(side) * 64 > total {
        side *= 2;
    }
    let entries = (total / blocks(side).max(1)).min(TREE_TILE_ENTRIES as u64) as u32;
    (side, width.div_ceil(side), entries)
}

/// Most entries of a light-tree tile.
pub const TREE_TILE_ENTRIES: u32 = 128;

/// The light-tile entries `presample_lights` writes in frame `u`: under the light tree,
/// its blocks' (`tree_tiles`), often a small part of the buffer; otherwise all of them.
/// The GPU dispatches those alone: on lavapipe the 131,072 entries' threads cost about 4
/// ms a frame even where all but 128 returned at once (an 8x8 image).
pub fn light_tile_entries(u: &FrameUniforms) -> u32 {
    if u.light_sampler != LIGHT_SAMPLER_TREE {
        return LIGHT_TILE_COUNT * LIGHT_TILE_SIZE;
    }
    u.tile_blocks_x * u.height.div_ceil(u.tile_block.max(1)) * u.tile_entries
}

/// Renderer settings (the command line's defaults are `Settings::default_mode`, with the
/// light sampler and the motion candidates chosen for the scene).
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Settings {
    pub candidates: u32,
    pub spatial_neighbors: u32,
    /// Spatial neighbours for a pixel with no temporal history (disoccluded, or the first
    /// frame): more where reuse has least to start from. 0: as `spatial_neighbors`.
    pub disocclusion_neighbors: u32,
    pub spatial_iterations: u32,
    pub spatial_radius: f32,
    pub temporal_cap: f32,
    /// The cap in a frame where anything moved (camera, lights, objects;
    /// `Scene::frame_uniforms`): a long history, made where the surface and the light
    /// samples' visibility were different, outweighs the pixel's fresh candidates
    /// (docs/results.md, "A shorter history under motion").
    pub motion_temporal_cap: f32,
    /// RIS candidates in such a frame; 0: as `candidates` ([`default_motion_candidates`]).
    pub motion_candidates: u32,
    pub temporal: bool,
    pub spatial: bool,
    pub unbiased: bool,
    pub mis: Mis,
    /// Select reused samples with the shadowed target p_hat_q * V(x_q, y) instead of
    /// p_hat_q (one shadow ray per reused candidate; see docs/estimators.md).
    pub reuse_visibility: bool,
    /// Temporal reuse reads the previous reservoir a random -1..1 pixel off the
    /// reprojected one in x and y (RTXDI's permutation sampling).
    pub temporal_permutation: bool,
    pub seed: u32,
    pub defect: Defect,
    pub light_sampler: LightSamplerKind,
    /// Reports written before it had the counted draw alone.
    #[serde(default)]
    pub point_ris: PointRis,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            candidates: 32,
            spatial_neighbors: 5,
            disocclusion_neighbors: 0,
            spatial_iterations: 1,
            spatial_radius: 30.0,
            temporal_cap: SPATIAL_TEMPORAL_CAP,
            motion_temporal_cap: SPATIAL_TEMPORAL_CAP,
            motion_candidates: 0,
            temporal: true,
            spatial: true,
            unbiased: false,
            mis: Mis::OneOverZ,
            reuse_visibility: false,
            temporal_permutation: false,
            seed: 0,
            defect: Defect::None,
            light_sampler: LightSamplerKind::Uniform,
            point_ris: PointRis::Counted,
        }
    }
}

impl Settings {
    /// The mode the command line gives without mode flags: unbiased, pairwise MIS,
    /// temporal reuse alone. At equal time it had the least error of the modes measured on
    /// five of six scenes, still and moving (on the sixth the biased mode, which loses 3%
    /// of the light), and it keeps its energy (docs/results.md, "The default mode";
    /// tests/default_mode.rs); in a still view its history grows ([`STILL_TEMPORAL_CAP`]),
    /// under motion it is shorter ([`MOTION_TEMPORAL_CAP`]); few point lights are selected
    /// exactly ([`PointRis::Exact`]). `Settings::default()` stays
    /// the biased 1/M
    /// base with spatial reuse that the tests build their cases on.
    pub fn default_mode() -> Settings {
        Settings {
            unbiased: true,
            mis: Mis::Pairwise,
            spatial: false,
            temporal_cap: STILL_TEMPORAL_CAP,
            motion_temporal_cap: MOTION_TEMPORAL_CAP,
            point_ris: PointRis::Exact,
            ..Settings::default()
        }
    }

    /// Checks ranges the renderer relies on; the message names the option.
    pub fn validate(&self) -> Result<(), String> {
        if self.defect != Defect::None && !DEFECTS {
            return Err(
                "--defect exists only in builds with the `defects` feature (the tests'): this is a release build"
                    .into(),
            );
        }
        if self.candidates == 0 || self.candidates > MAX_CANDIDATES {
            return Err(format!(
                "--candidates must be between 1 and {MAX_CANDIDATES} (the confidence M is counted in f32, exact to 2^24), got {}",
                self.candidates
            ));
        }
        if self.motion_candidates > MAX_CANDIDATES {
            return Err(format!(
                "--motion-candidates must be at most {MAX_CANDIDATES}, got {}",
                self.motion_candidates
            ));
        }
        if self.spatial_neighbors > MAX_NEIGHBORS {
            return Err(format!(
                "--spatial-neighbors must be at most {MAX_NEIGHBORS}"
            ));
        }
        if self.disocclusion_neighbors > MAX_NEIGHBORS {
            return Err(format!(
                "--disocclusion-neighbors must be at most {MAX_NEIGHBORS}"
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
        if !(self.motion_temporal_cap.is_finite() && self.motion_temporal_cap > 0.0) {
            return Err(format!(
                "--motion-temporal-cap must be positive, got {}",
                self.motion_temporal_cap
            ));
        }
        if self.spatial && self.spatial_iterations > MAX_SPATIAL_ITERATIONS {
            return Err(format!(
                "--spatial-iterations must be at most {MAX_SPATIAL_ITERATIONS}"
            ));
        }
        Ok(())
    }

    /// The mode fields of the frame uniforms; the scene adds camera and counts
    /// (`restir_scene::Scene::frame_uniforms`).
    pub fn mode_uniforms(&self) -> FrameUniforms {
        FrameUniforms {
            seed: self.seed,
            candidates: self.candidates,
            unbiased: self.unbiased as u32,
            mis: match self.mis {
                Mis::OneOverZ => MIS_ONE_OVER_Z,
                Mis::Balance => MIS_BALANCE,
                Mis::Pairwise => MIS_PAIRWISE,
            },
            spatial_neighbors: self.spatial_neighbors,
            disocclusion_neighbors: self.disocclusion_neighbors,
            spatial_radius: self.spatial_radius,
            temporal_cap: self.temporal_cap,
            // Pairwise MIS always selects with the shadowed target (its own code path), so
            // it needs no flag of its own here.
            reuse_visibility: self.reuse_visibility as u32,
            temporal_permutation: self.temporal_permutation as u32,
            shade_ray: (!self.unbiased && !self.reuse_visibility && (self.temporal || self.spatial))
                as u32,
            defect: if DEFECTS { self.defect as u32 } else { 0 },
            light_sampler: match self.light_sampler {
                LightSamplerKind::Uniform => LIGHT_SAMPLER_UNIFORM,
                LightSamplerKind::Power => LIGHT_SAMPLER_POWER,
                LightSamplerKind::Presampled => LIGHT_SAMPLER_PRESAMPLED,
                LightSamplerKind::Tree => LIGHT_SAMPLER_TREE,
            },
            ..Default::default()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three times the candidates past the 16 lights `initial_ris` weighs at once, within
    /// what M can count; as the candidates (0) up to them.
    #[test]
    fn motion_candidates_triple_past_sixteen_lights() {
        let most = POINT_TARGET_TABLE as usize;
        assert_eq!(default_motion_candidates(32, most), 0);
        assert_eq!(default_motion_candidates(32, most + 1), 96);
        assert_eq!(default_motion_candidates(1, 1 << 20), 3);
        assert_eq!(
            default_motion_candidates(MAX_CANDIDATES / 2, most + 1),
            MAX_CANDIDATES
        );
        assert_eq!(
            default_motion_candidates(u32::MAX, most + 1),
            MAX_CANDIDATES
        );
    }
}
