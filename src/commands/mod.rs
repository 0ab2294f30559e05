//! One module per command, and what they share: loading the scene and checking the
//! settings before any output.

use crate::cli::{ModeArgs, DEFAULT_SCENE};
use crate::report::UsageError;
use anyhow::Result;
use restir::render::Backend;
use restir_frame::{Defect, LightSamplerKind, Settings};
use restir_scene::Scene;
use std::path::{Path, PathBuf};

pub mod accumulate;
pub mod gen_many_lights;
pub mod merge;
pub mod render;
pub mod sweep;
pub mod verify;

/// Loads the scene and checks the settings: everything that can fail on user input,
/// before anything is written.
pub fn prepare(scene: &Path, mode: &ModeArgs) -> Result<(Scene, Settings)> {
    let opts = restir_scene::LoadOptions {
        camera: mode.camera,
    };
    let scene = restir_scene::load_scene_with(&resolve_scene(scene), opts)?;
    let mut settings = mode.settings();
    if mode.light_sampler.is_none() {
        settings.light_sampler = default_light_sampler(&scene);
    }
    if mode.motion_candidates.is_none() {
        settings.motion_candidates =
            restir_frame::default_motion_candidates(settings.candidates, scene.lights.len());
    }
    settings.validate().map_err(UsageError)?;
    if settings.defect != Defect::None && mode.backend != Some(Backend::Cpu) {
        return Err(
            UsageError("--defect exists in the CPU twin only: add --backend cpu".into()).into(),
        );
    }
    for line in &scene.notes {
        eprintln!("{line}");
    }
    if settings.disocclusion_neighbors > 0 && !settings.spatial {
        // The boost sets how many neighbours spatial reuse takes; without it there are none.
        eprintln!(
            "notice: --disocclusion-neighbors acts in spatial reuse only: add --spatial \
             (sweep applies it to its spatial families)"
        );
    }
    if scene.primitives.is_empty() {
        eprintln!(
            "notice: {} has no geometry: the image is black",
            scene.path.display()
        );
    } else if scene.lights.is_empty() {
        eprintln!(
            "notice: {} has no lights: the image is black",
            scene.path.display()
        );
    }
    Ok((scene, settings))
}

/// The light sampler without `--light-sampler`: the light tree for more lights than
/// `initial_ris` weighs all at once (`POINT_TARGET_TABLE`), where at equal time it had a
/// third to a half of the power sampler's error (docs/results.md, "The light tree"); else
/// what the scene asks for (a glTF file with emitters: power), else uniform.
fn default_light_sampler(scene: &Scene) -> LightSamplerKind {
    if scene.lights.len() > restir_frame::POINT_TARGET_TABLE as usize {
        return LightSamplerKind::Tree;
    }
    scene.light_sampler.unwrap_or(LightSamplerKind::Uniform)
}

/// `--still`: the scene at its first frame with its animation dropped, as a still scene
/// of that frame's geometry (one BVH, no previous tree), camera and lights.
pub fn held_still(scene: Scene) -> Scene {
    let Some(a) = scene.animation.clone() else {
        return scene;
    };
    let mut s = scene.at(0).into_owned();
    if a.moving_objects {
        let g = &a.geometry[0];
        (s.bvh, s.primitives) = (g.bvh.clone(), g.primitives.clone());
        s.prim_objects = g.objects.clone();
        s.objects = restir_scene::motion::motions(&g.poses, &g.poses);
        (s.prev_tree, s.moved) = (None, Vec::new());
    }
    s.animation = None;
    s
}

/// Finds the scene: as given, or (for the default) beside this program's sources.
pub fn resolve_scene(p: &Path) -> PathBuf {
    if !p.exists() && p == Path::new(DEFAULT_SCENE) {
        let beside = Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_SCENE);
        if beside.exists() {
            return beside;
        }
    }
    p.to_path_buf()
}
