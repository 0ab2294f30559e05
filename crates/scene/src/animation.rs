//! Animation: keyframes of the camera and the lights, interpolated per frame, and the
//! light-id translation between two frames' light lists that temporal reuse needs. The
//! scene at frame f (`Scene::at`) is put together in `model`: the scene holds its
//! animation, so the animation must not reach back up to the scene.
//!
//! Interpolation: every keyed quantity has its own track (the keys that give it). Light
//! positions, intensities and colours, the camera's up vector, view width and field of
//! view are linear between keys; the camera's position and look_at follow a cubic
//! Hermite curve through their keys with Catmull-Rom tangents (finite differences over
//! the neighbouring keys, one-sided at the ends), so that a camera path has no kinks.
//! Before the first key and after the last a track holds its end value.

use crate::camera::CameraSpec;
use glam::Vec3;
use restir_frame::{Light, LightLink, NO_LIGHT};

pub use crate::track::Track;

/// Longest animation accepted (frames).
pub const MAX_ANIMATION_FRAMES: u32 = 100_000;

/// A light's `area`, `edge1` and `edge2` (`restir_frame::Light`): zeros for a point
/// light, a spot's axis and falloff (`spot`), or a directional light's (`directional`).
#[derive(Debug, Clone, Copy, Default)]
pub struct Shape {
    pub area: f32,
    pub edge1: [f32; 3],
    pub edge2: [f32; 3],
}

#[derive(Debug, Clone, Default)]
pub struct CameraTracks {
    pub position: Track<Vec3>,
    pub look_at: Track<Vec3>,
    pub up: Track<Vec3>,
    pub view_width: Track<f32>,
    pub fov_y: Track<f32>,
}

/// One light of the file with its tracks; `color * intensity * light_scale` is its RGB
/// intensity at a frame.
#[derive(Debug, Clone)]
pub struct LightTracks {
    pub position: Vec3,
    pub color: Vec3,
    pub intensity: f32,
    pub tracks_position: Track<Vec3>,
    pub tracks_color: Track<Vec3>,
    pub tracks_intensity: Track<f32>,
    /// Inclusive frame ranges in which the light exists; empty: every frame.
    pub present: Vec<(u32, u32)>,
    /// A spot light's axis and falloff or a directional light's cross-section and centre
    /// (`Light::area`, `edge1`, `edge2`; zeros: a point light).
    pub shape: Shape,
}

#[derive(Clone)]
pub struct Animation {
    pub frames: u32,
    /// Reorder the light list every frame (a fixed pseudo-random permutation per frame),
    /// so that light indices never mean the same light twice.
    pub shuffle_lights: bool,
    pub camera: CameraTracks,
    pub light_scale: f32,
    /// Every light of the file, in file order (its stable id is its position here).
    pub lights: Vec<LightTracks>,
    /// Whether any object has keys; every file object's tracks (`ObjectTracks`), and
    /// then every frame's geometry, built at load (empty when nothing moves).
    pub moving_objects: bool,
    pub objects: Vec<crate::motion::ObjectTracks>,
    pub geometry: Vec<crate::motion::FrameGeometry>,
    /// How long the objects' trees took to build, once (ms; `motion::animation_geometry`).
    pub object_trees_ms: f64,
    /// The emissive triangles when the geometry is still (else each frame's geometry
    /// holds its own).
    pub emitters: Vec<Light>,
}

impl Animation {
    pub fn camera_at(&self, base: &CameraSpec, f: u32) -> CameraSpec {
        let c = &self.camera;
        CameraSpec {
            position: c.position.smooth(f, base.position),
            look_at: c.look_at.smooth(f, base.look_at),
            up: c.up.linear(f, base.up),
            view_width: c.view_width.linear(f, base.view_width),
            fov_y: c.fov_y.linear(f, base.fov_y),
            ..*base
        }
    }

    pub fn light_at(&self, id: usize, f: u32) -> Light {
        let l = &self.lights[id];
        let color = l.tracks_color.linear(f, l.color);
        let intensity = l.tracks_intensity.linear(f, l.intensity);
        Light {
            position: l.tracks_position.linear(f, l.position).into(),
            area: l.shape.area,
            emission: (color * intensity * self.light_scale).into(),
            edge1: l.shape.edge1,
            edge2: l.shape.edge2,
            ..Light::default()
        }
    }

    /// `emitters::falloff_floor` over every frame from `base`'s camera: lights and camera
    /// move, and the weights must stay finite at the frame where they come closest.
    pub fn falloff_floor(&self, base: &CameraSpec) -> f64 {
        (0..self.frames)
            .map(|f| crate::emitters::falloff_floor(&self.lights(f).0, &self.camera_at(base, f)))
            .fold(f64::INFINITY, f64::min)
    }

    pub fn present(&self, id: usize, f: u32) -> bool {
        let p = &self.lights[id].present;
        p.is_empty() || p.iter().any(|&(a, b)| a <= f && f <= b)
    }

    /// The stable ids of the lights in frame f's list, in list order.
    pub fn light_ids(&self, f: u32) -> Vec<u32> {
        let mut ids: Vec<u32> = (0..self.lights.len() as u32)
            .filter(|&i| self.present(i as usize, f))
            .collect();
        if self.shuffle_lights {
            ids.sort_by_key(|&i| {
                restir_frame::rng::pcg_hash(i ^ restir_frame::rng::pcg_hash(f + 1))
            });
        }
        ids
    }

    /// Frame f's light list (pmfs unset) and its stable ids: the point lights present,
    /// then the emissive triangles (ids after the file's point lights, in file order).
    pub fn lights(&self, f: u32) -> (Vec<Light>, Vec<u32>) {
        let mut ids = self.light_ids(f);
        let mut lights: Vec<Light> = ids.iter().map(|&i| self.light_at(i as usize, f)).collect();
        let emitters = match self.moving_objects {
            true => &self.geometry[f as usize].emitters,
            false => &self.emitters,
        };
        lights.extend_from_slice(emitters);
        ids.extend((0..emitters.len() as u32).map(|k| self.lights.len() as u32 + k));
        (lights, ids)
    }
}

/// Where each light of one list sits in the other (`LightLink`); `len` entries.
pub fn light_links(previous: &[u32], current: &[u32], len: usize) -> Vec<LightLink> {
    let max = previous
        .iter()
        .chain(current)
        .max()
        .map_or(0, |&m| m as usize + 1);
    let mut at_prev = vec![NO_LIGHT; max];
    let mut at_cur = vec![NO_LIGHT; max];
    for (k, &id) in previous.iter().enumerate() {
        at_prev[id as usize] = k as u32;
    }
    for (k, &id) in current.iter().enumerate() {
        at_cur[id as usize] = k as u32;
    }
    (0..len.max(1))
        .map(|k| LightLink {
            to_current: previous.get(k).map_or(NO_LIGHT, |&id| at_cur[id as usize]),
            to_previous: current.get(k).map_or(NO_LIGHT, |&id| at_prev[id as usize]),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracks_pass_through_their_keys_and_hold_at_the_ends() {
        let t = Track(vec![
            (2, Vec3::ZERO),
            (6, Vec3::new(4.0, 0.0, 0.0)),
            (10, Vec3::new(4.0, 8.0, 0.0)),
        ]);
        for (f, want) in [
            (0, Vec3::ZERO),
            (2, Vec3::ZERO),
            (6, Vec3::new(4.0, 0.0, 0.0)),
            (12, Vec3::new(4.0, 8.0, 0.0)),
        ] {
            assert_eq!(t.smooth(f, Vec3::ONE), want);
            assert_eq!(t.linear(f, Vec3::ONE), want);
        }
        assert_eq!(t.linear(4, Vec3::ONE), Vec3::new(2.0, 0.0, 0.0));
        // Keys on a line at equal steps: the curve is the line (Catmull-Rom tangents are
        // the slope); a corner is rounded, not cut.
        let line = Track(vec![
            (0, Vec3::ZERO),
            (2, Vec3::splat(2.0)),
            (4, Vec3::splat(4.0)),
        ]);
        assert!((line.smooth(1, Vec3::ONE) - Vec3::ONE).length() < 1e-6);
        assert!((line.smooth(3, Vec3::ONE) - Vec3::splat(3.0)).length() < 1e-6);
        assert!(
            t.smooth(7, Vec3::ONE).x > 4.0,
            "the corner at frame 6 is rounded"
        );
        assert_eq!(Track::<Vec3>::default().smooth(3, Vec3::ONE), Vec3::ONE);
    }

    #[test]
    fn links_translate_both_ways() {
        let l = light_links(&[5, 1, 2], &[2, 7, 5], 4);
        let to_cur: Vec<u32> = l.iter().map(|k| k.to_current).collect();
        let to_prev: Vec<u32> = l.iter().map(|k| k.to_previous).collect();
        assert_eq!(to_cur, vec![2, NO_LIGHT, 0, NO_LIGHT]);
        assert_eq!(to_prev, vec![2, NO_LIGHT, 0, NO_LIGHT]);
    }
}
