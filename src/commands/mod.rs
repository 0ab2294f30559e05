//! One module per command, and what they share: loading the scene and checking the
//! settings before any output.

use crate::cli::{ModeArgs, DEFAULT_SCENE};
use crate::report::UsageError;
use anyhow::Result;
use restir::render::Backend;
use restir_frame::{Defect, Settings};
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
    let scene = restir_scene::load_scene(&resolve_scene(scene))?;
    let settings = mode.settings();
    settings.validate().map_err(UsageError)?;
    if settings.defect != Defect::None && mode.backend != Some(Backend::Cpu) {
        return Err(
            UsageError("--defect exists in the CPU twin only: add --backend cpu".into()).into(),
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
