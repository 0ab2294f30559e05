//! `--accumulate`: a still view converges as a path tracer's does, and ReSTIR gives each
//! of its frames a better start than one sample a pixel. While nothing changes between
//! frames (camera, lights, materials, geometry), the image shown, written and measured is
//! a mean of the frames since the last change (`Accumulator`); any change starts it again.
//! Consecutive frames are correlated through temporal reuse, so its error falls more
//! slowly than 1 / frames.

use restir_scene::Scene;

/// Running sums of two blocks of frames: the last complete one and the current one.
/// Blocks start at the frames 1, 2, 4, 8, ... since the last change, so the mean covers
/// the frames from about half of them on: the first frames, before temporal reuse has
/// gathered its history, are noisier than the later ones (on the seed scene the mean of
/// all frames had 1.8x the last frame's relMSE at frame 16), and any fixed weighting of
/// unbiased frames is unbiased.
#[derive(Default)]
pub struct Accumulator {
    blocks: [(Vec<[f64; 3]>, u32); 2],
    /// Frames since the last change.
    frames: u32,
    /// What the frames summed showed (`frame_key`).
    key: Option<u64>,
}

impl Accumulator {
    /// Adds a frame's image of `scene` (the scene at that frame): the mean image, and how
    /// many frames it holds.
    pub fn add(&mut self, scene: &Scene, image: &[[f32; 4]]) -> (Vec<[f32; 4]>, u32) {
        let key = frame_key(scene);
        if self.key != Some(key) {
            *self = Accumulator {
                key: Some(key),
                ..Default::default()
            };
        }
        self.frames += 1;
        if self.frames.is_power_of_two() {
            self.blocks.swap(0, 1);
            self.blocks[1] = (vec![[0.0; 3]; image.len()], 0);
        }
        let cur = &mut self.blocks[1];
        cur.1 += 1;
        for (s, p) in cur.0.iter_mut().zip(image) {
            for c in 0..3 {
                s[c] += p[c] as f64;
            }
        }
        let [(prev, n0), (cur, n1)] = &self.blocks;
        let n = n0 + n1;
        let mean = (0..image.len())
            .map(|i| {
                let s = |c: usize| prev.get(i).map_or(0.0, |p| p[c]) + cur[i][c];
                let m = |c| (s(c) / n as f64) as f32;
                [m(0), m(1), m(2), image[i][3]]
            })
            .collect();
        (mean, n)
    }
}

/// A hash of everything a frame's image depends on but the random numbers: the camera, the
/// lights (their order too), the materials and the primitives.
fn frame_key(s: &Scene) -> u64 {
    let c = &s.camera;
    let camera = [c.position, c.look_at, c.up].map(|v| v.to_array());
    let view = [c.view_width, c.fov_y];
    let mut h = 0xcbf2_9ce4_8422_2325u64;
    let parts: [&[u8]; 6] = [
        bytemuck::cast_slice(&camera),
        bytemuck::bytes_of(&view),
        &[c.projection as u8],
        bytemuck::cast_slice(&s.lights),
        bytemuck::cast_slice(&s.materials),
        bytemuck::cast_slice(&s.primitives),
    ];
    for b in parts.iter().flat_map(|p| p.iter()) {
        h = (h ^ *b as u64).wrapping_mul(0x100_0000_01b3);
    }
    h
}
