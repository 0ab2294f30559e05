//! Light selection for RIS (DESIGN.md section 5). Samplers come as a pair, `sample(u)`
//! and `pmf(light)`, mirrored by `sample_light` and `light_pmf` in
//! `shaders/shared/common.wgsl`; `tests/estimator_truth.rs` checks that they agree.

/// Every light with probability 1/N.
#[derive(Clone, Copy, Debug)]
pub struct UniformLightSampler {
    pub count: u32,
}

impl UniformLightSampler {
    /// The light for a uniform number u in [0, 1), and its probability.
    pub fn sample(&self, u: f32) -> (u32, f32) {
        let l = ((u * self.count as f32) as u32).min(self.count - 1);
        (l, self.pmf(l))
    }
    pub fn pmf(&self, _light: u32) -> f32 {
        1.0 / self.count as f32
    }
}
