//! Scene description for the ReSTIR renderer: the scene file and its validation, the
//! camera, the BVH (obvhs), the plain-data types shared with WGSL, the counter-based
//! RNG and the per-frame pass schedule that both backends follow.

pub mod bvh;
pub mod file;
pub mod generate;
pub mod lights;
pub mod pipeline;
pub mod rng;
pub mod shared;
pub mod state;

pub use file::{load_scene, parse_scene, CameraSpec, Film, Projection, Scene, SceneError};
pub use pipeline::{Defect, Dispatch, LightSamplerKind, Mis, Pass, Settings, Slot};
pub use shared::*;
pub use state::FrameState;

/// Rec. 709 luminance: the target function's scalar.
pub const LUMINANCE: [f32; 3] = [0.2126, 0.7152, 0.0722];
