//! The scene: the scene file and its validation, the camera, the BVH (obvhs) and the
//! light-sampling tables. The frame contract (shared structs, passes, settings) is in
//! `restir-frame`.

pub mod animation;
pub mod asset;
mod attributes;
pub mod bvh;
pub mod camera;
mod directional;
pub mod emitters;
pub mod error;
pub mod file;
mod format;
pub mod generate;
mod keys;
pub mod light_tree;
pub mod lights;
mod limits;
mod materials;
pub mod model;
pub mod motion;
mod primitives;
pub mod read;
mod split;
mod spot;
mod texture;
mod textures;
mod track;

pub use camera::{CameraSpec, Projection};
pub use error::SceneError;
pub use model::{Film, Scene};
pub use read::{load_scene, load_scene_with, parse_scene, LoadOptions};
