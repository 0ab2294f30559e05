//! Animation: keyframes of the camera and the lights, interpolated per frame, and the
//! scene at frame f (`Scene::at`) with what temporal reuse needs of frame f - 1: the
//! previous camera, the previous light list and the light-id translation between them.
//!
//! Interpolation: every keyed quantity has its own track (the keys that give it). Light
//! positions, intensities and colours, the camera's up vector, view width and field of
//! view are linear between keys; the camera's position and look_at follow a cubic
//! Hermite curve through their keys with Catmull-Rom tangents (finite differences over
//! the neighbouring keys, one-sided at the ends), so that a camera path has no kinks.
//! Before the first key and after the last a track holds its end value.

use crate::camera::CameraSpec;
use crate::model::Scene;
use glam::Vec3;
use restir_frame::{Light, LightLink, NO_LIGHT};
use std::borrow::Cow;

/// Longest animation accepted (frames).
pub const MAX_ANIMATION_FRAMES: u32 = 100_000;

/// A keyed quantity: (frame, value) in increasing frame order.
#[derive(Debug, Clone, Default)]
pub struct Track<T>(pub Vec<(u32, T)>);

impl Track<Vec3> {
    pub fn linear(&self, f: u32, base: Vec3) -> Vec3 {
        self.segment(f, base, |a, b, t| a.lerp(b, t))
    }

    /// Cubic Hermite with Catmull-Rom tangents (module comment).
    pub fn smooth(&self, f: u32, base: Vec3) -> Vec3 {
        let k = &self.0;
        let Some(i) = k.iter().position(|&(kf, _)| kf > f) else {
            return k.last().map_or(base, |k| k.1);
        };
        if i == 0 {
            return k[0].1;
        }
        let (f0, p0) = (k[i - 1].0 as f32, k[i - 1].1);
        let (f1, p1) = (k[i].0 as f32, k[i].1);
        let tangent = |j: usize| -> Vec3 {
            let (a, b) = (j.saturating_sub(1), (j + 1).min(k.len() - 1));
            (k[b].1 - k[a].1) / (k[b].0 as f32 - k[a].0 as f32)
        };
        let h = f1 - f0;
        let (m0, m1) = (tangent(i - 1) * h, tangent(i) * h);
        let t = (f as f32 - f0) / h;
        let (t2, t3) = (t * t, t * t * t);
        p0 * (2.0 * t3 - 3.0 * t2 + 1.0)
            + m0 * (t3 - 2.0 * t2 + t)
            + p1 * (-2.0 * t3 + 3.0 * t2)
            + m1 * (t3 - t2)
    }
}

impl Track<f32> {
    pub fn linear(&self, f: u32, base: f32) -> f32 {
        self.segment(f, base, |a, b, t| a + (b - a) * t)
    }
}

impl<T: Copy> Track<T> {
    fn segment(&self, f: u32, base: T, mix: impl Fn(T, T, f32) -> T) -> T {
        let k = &self.0;
        match k.iter().position(|&(kf, _)| kf > f) {
            None => k.last().map_or(base, |k| k.1),
            Some(0) => k[0].1,
            Some(i) => {
                let (f0, f1) = (k[i - 1].0, k[i].0);
                mix(k[i - 1].1, k[i].1, (f - f0) as f32 / (f1 - f0) as f32)
            }
        }
    }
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
            emission: (color * intensity * self.light_scale).into(),
            ..Light::default()
        }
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

impl Scene {
    /// The scene at frame f of its animation, with frame f - 1's camera and lights as
    /// the previous ones (frame 0 is its own previous frame); a still scene is itself.
    pub fn at(&self, f: u32) -> Cow<'_, Scene> {
        let Some(a) = &self.animation else {
            return Cow::Borrowed(self);
        };
        // Past the last frame the animation holds: its previous frame is the same frame.
        let p = f.saturating_sub(1).min(a.frames - 1);
        let f = f.min(a.frames - 1);
        let (mut lights, ids) = a.lights(f);
        let (prev_lights, prev_ids) = a.lights(p);
        let (light_table, pmf) = crate::lights::alias_table(&crate::emitters::light_power(&lights));
        for (l, p) in lights.iter_mut().zip(pmf) {
            l.pmf = p;
        }
        let mut s = self.clone();
        if a.moving_objects {
            let (cur, prev) = (&a.geometry[f as usize], &a.geometry[p as usize]);
            let node_offset = cur.bvh.nodes.len() as u32;
            s.bvh = crate::bvh::Bvh {
                wide: cur.bvh.wide.clone(),
                nodes: [&cur.bvh.nodes[..], &prev.bvh.nodes[..]].concat(),
                bounds: cur.bvh.bounds,
            };
            s.primitives = [&cur.primitives[..], &prev.primitives[..]].concat();
            s.prim_objects = [&cur.objects[..], &prev.objects[..]].concat();
            s.prev_tree = Some(crate::model::PrevTree {
                wide: prev.bvh.wide.clone(),
                node_offset,
                prim_offset: cur.primitives.len() as u32,
                node_count: prev.bvh.nodes.len() as u32,
            });
            s.objects = crate::motion::motions(&cur.poses, &prev.poses);
            s.moved = crate::motion::moved_bounds(cur, prev);
        }
        s.camera = a.camera_at(&self.base_camera, f);
        s.prev_camera = a.camera_at(&self.base_camera, p);
        s.light_links = light_links(&prev_ids, &ids, self.max_lights);
        s.lights = lights;
        s.prev_lights = prev_lights;
        s.light_table = light_table;
        s.frame = f;
        Cow::Owned(s)
    }

    pub fn frames(&self) -> Option<u32> {
        self.animation.as_ref().map(|a| a.frames)
    }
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
