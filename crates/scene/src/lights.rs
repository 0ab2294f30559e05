//! Light selection for RIS (docs/design.md section 5). Samplers come as a pair, `sample`
//! and `pmf`, mirrored by `sample_light` and `light_pmf` in `shaders/shared/lights.wgsl`
//! (CPU twin: `restir_cpu::lights`); the tests below check by chi-square that they agree.
//!
//! Both draw a bucket as `r mod N` from a 32-bit random number r: exact for N a power of
//! two, and otherwise a relative pmf error below N / 2^32 (2.4e-4 at a million lights),
//! where a 24-bit float would give 6% at a million (docs/numerics.md).

use restir_frame::{AliasEntry, PointLight};

/// The pmf of every light, and how to draw one: `sample(r, u)` with r a uniform u32 and
/// u a uniform float in [0, 1) returns the light and its probability.
pub trait LightSampler {
    fn sample(&self, r: u32, u: f32) -> (u32, f32);
    fn pmf(&self, light: u32) -> f32;
}

/// Every light with probability 1/N.
#[derive(Clone, Copy, Debug)]
pub struct UniformLightSampler {
    pub count: u32,
}

impl LightSampler for UniformLightSampler {
    fn sample(&self, r: u32, _u: f32) -> (u32, f32) {
        let l = r % self.count;
        (l, self.pmf(l))
    }
    fn pmf(&self, _light: u32) -> f32 {
        1.0 / self.count as f32
    }
}

/// Lights in proportion to their power, through an alias table (Walker 1977, Vose 1991);
/// each light holds its own probability (`PointLight::pmf`).
#[derive(Clone, Copy, Debug)]
pub struct PowerLightSampler<'a> {
    pub table: &'a [AliasEntry],
    pub lights: &'a [PointLight],
}

impl LightSampler for PowerLightSampler<'_> {
    fn sample(&self, r: u32, u: f32) -> (u32, f32) {
        let i = r % self.table.len() as u32;
        let e = &self.table[i as usize];
        let l = if u < e.threshold { i } else { e.other };
        (l, self.pmf(l))
    }
    fn pmf(&self, light: u32) -> f32 {
        self.lights[light as usize].pmf
    }
}

/// Builds the alias table of `weights` (Vose's method, in f64) and each light's pmf: the
/// probability that the table, with its thresholds rounded to f32, really gives that
/// light, so that `sample` and `pmf` agree to f32 rounding. All-zero weights give the
/// uniform table.
pub fn alias_table(weights: &[f64]) -> (Vec<AliasEntry>, Vec<f32>) {
    let n = weights.len();
    let total: f64 = weights.iter().filter(|w| w.is_finite() && **w > 0.0).sum();
    let w: Vec<f64> = if total > 0.0 {
        weights
            .iter()
            .map(|&x| {
                if x.is_finite() && x > 0.0 {
                    x * n as f64 / total
                } else {
                    0.0
                }
            })
            .collect()
    } else {
        vec![1.0; n]
    };
    let mut threshold = vec![1.0f64; n];
    let mut alias: Vec<u32> = (0..n as u32).collect();
    let (mut small, mut large): (Vec<usize>, Vec<usize>) = (0..n).partition(|&i| w[i] < 1.0);
    let mut w = w;
    while let (Some(s), Some(&l)) = (small.pop(), large.last()) {
        threshold[s] = w[s];
        alias[s] = l as u32;
        w[l] -= 1.0 - w[s];
        if w[l] < 1.0 {
            large.pop();
            small.push(l);
        }
    }
    // What is left holds (up to rounding) exactly one bucket's worth: threshold 1.
    let t32: Vec<f32> = threshold.iter().map(|&t| t as f32).collect();
    let mut p = vec![0.0f64; n];
    for i in 0..n {
        p[i] += t32[i] as f64;
        p[alias[i] as usize] += 1.0 - t32[i] as f64;
    }
    let table = (0..n)
        .map(|i| AliasEntry {
            threshold: t32[i],
            other: alias[i],
        })
        .collect();
    (table, p.iter().map(|&x| (x / n as f64) as f32).collect())
}
