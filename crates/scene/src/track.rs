//! A keyed quantity and its interpolation (the rules are in `animation`'s comment). It
//! uses nothing of the crate, so that the camera's, the lights' and the objects' tracks
//! can all be built on it.

use glam::Vec3;

/// A keyed quantity: (frame, value) in increasing frame order.
#[derive(Debug, Clone, Default)]
pub struct Track<T>(pub Vec<(u32, T)>);

impl Track<Vec3> {
    pub fn linear(&self, f: u32, base: Vec3) -> Vec3 {
        self.segment(f, base, |a, b, t| a.lerp(b, t))
    }

    /// Cubic Hermite with Catmull-Rom tangents (`animation`'s module comment).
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
