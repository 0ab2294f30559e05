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

#[cfg(test)]
mod tests {
    use super::*;
    use restir_frame::rng::{rng_f32, rng_key, rng_u32};

    /// Pearson's chi-square statistic of `draws` samples against the claimed pmf (lights of
    /// probability 0 must never be drawn).
    fn chi_square(n: u32, draws: u32, sampler: &dyn LightSampler) -> f64 {
        let mut counts = vec![0u64; n as usize];
        let key = rng_key(1, 2, 3, 4, 5);
        for i in 0..draws {
            let (l, p) = sampler.sample(rng_u32(key, 2 * i), rng_f32(key, 2 * i + 1));
            assert_eq!(
                p,
                sampler.pmf(l),
                "sample() returns a pmf that pmf() does not"
            );
            assert!(p > 0.0, "light {l} of probability 0 was drawn");
            counts[l as usize] += 1;
        }
        let total: f64 = (0..n).map(|l| sampler.pmf(l) as f64).sum();
        assert!((total - 1.0).abs() < 1e-4, "pmf sums to {total}");
        counts
            .iter()
            .enumerate()
            .filter(|(l, _)| sampler.pmf(*l as u32) > 0.0)
            .map(|(l, &c)| {
                let e = draws as f64 * sampler.pmf(l as u32) as f64;
                (c as f64 - e).powi(2) / e
            })
            .sum()
    }

    /// The chi-square quantile at 1 - 1e-3 (Wilson-Hilferty).
    fn chi_square_critical(dof: f64) -> f64 {
        let z = 3.090;
        dof * (1.0 - 2.0 / (9.0 * dof) + z * (2.0 / (9.0 * dof)).sqrt()).powi(3)
    }

    /// Claims the pmf of the sampler it wraps but draws bucket 0 for one number in 64.
    struct Skewed<'a>(&'a dyn LightSampler);
    impl LightSampler for Skewed<'_> {
        fn sample(&self, r: u32, u: f32) -> (u32, f32) {
            self.0.sample(if r % 64 == 0 { 0 } else { r }, u)
        }
        fn pmf(&self, l: u32) -> f32 {
            self.0.pmf(l)
        }
    }

    #[test]
    fn uniform_light_sampler_sample_and_pmf_agree() {
        for n in [1u32, 2, 7, 1000] {
            let s = UniformLightSampler { count: n };
            let chi2 = chi_square(n, 200 * n.max(50), &s);
            let crit = if n > 1 {
                chi_square_critical((n - 1) as f64)
            } else {
                0.0
            };
            assert!(
                chi2 <= crit,
                "{n} lights: chi-square {chi2:.1} above {crit:.1}"
            );
        }
        // The check has power: a sampler that favours low indices but claims to be uniform.
        let s = UniformLightSampler { count: 7 };
        let chi2 = chi_square(7, 14000, &Skewed(&s));
        assert!(
            chi2 > chi_square_critical(6.0),
            "a skewed sampler passed ({chi2:.1})"
        );
    }

    #[test]
    fn power_light_sampler_sample_and_pmf_agree() {
        // Weights over six orders of magnitude, with zeros, and the many-lights scene's own.
        let key = rng_key(9, 8, 7, 6, 5);
        let mut weights: Vec<f64> = (0..500)
            .map(|i| 10f64.powf(6.0 * rng_f32(key, i) as f64))
            .collect();
        weights[3] = 0.0;
        weights[77] = 0.0;
        let scene = crate::load_scene(
            &std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../scenes/many_lights.toml"),
        )
        .unwrap_or_else(|e| panic!("{e}"));
        let (table, pmf) = alias_table(&weights);
        let random_lights: Vec<PointLight> = pmf
            .iter()
            .map(|&pmf| PointLight {
                pmf,
                ..Default::default()
            })
            .collect();
        for (name, table, lights) in [
            ("random", &table, &random_lights),
            ("many_lights", &scene.light_table, &scene.lights),
        ] {
            let s = PowerLightSampler { table, lights };
            let n = table.len() as u32;
            let dof = (0..n).filter(|&l| s.pmf(l) > 0.0).count() as f64 - 1.0;
            let chi2 = chi_square(n, 400 * n, &s);
            assert!(
                chi2 <= chi_square_critical(dof),
                "{name}: chi-square {chi2:.1} above {:.1}",
                chi_square_critical(dof)
            );
            let chi2 = chi_square(n, 400 * n, &Skewed(&s));
            assert!(
                chi2 > chi_square_critical(dof),
                "{name}: a skewed sampler passed ({chi2:.1})"
            );
        }
        // The pmf is the power share.
        let total: f64 = weights.iter().sum();
        for (l, w) in weights.iter().enumerate() {
            assert!(
                (pmf[l] as f64 - w / total).abs() <= 1e-6 * (w / total) + 1e-12,
                "light {l}"
            );
        }
    }
}
