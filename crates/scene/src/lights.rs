//! Light selection for RIS (docs/design.md section 5). Samplers come as a pair, `sample`
//! and `pmf`, mirrored by `sample_light` and `light_pmf` in `shaders/shared/lights.wgsl`
//! (CPU twin: `restir_cpu::lights`); the tests below check by chi-square that they agree.
//!
//! Both draw a bucket as `r mod N` from a 32-bit random number r, and the power sampler
//! keeps the bucket's light when a second 32-bit coin is below its integer threshold. The
//! pmfs are these probabilities exactly (bucket b has probability
//! `rng::bucket_pmf(b, N)`), rounded to f32 only at the end (docs/numerics.md).

use restir_frame::rng::bucket_pmf;
use restir_frame::{AliasEntry, Light};

/// The pmf of every light, and how to draw one: `sample(r, coin)` with r and coin
/// uniform u32s returns the light and its probability.
pub trait LightSampler {
    fn sample(&self, r: u32, coin: u32) -> (u32, f32);
    fn pmf(&self, light: u32) -> f32;
}

/// Every light with probability 1/N.
#[derive(Clone, Copy, Debug)]
pub struct UniformLightSampler {
    pub count: u32,
}

impl LightSampler for UniformLightSampler {
    // Inline, so that a caller that keeps only the light skips the pmf's divisions.
    #[inline]
    fn sample(&self, r: u32, _coin: u32) -> (u32, f32) {
        let l = r % self.count;
        (l, self.pmf(l))
    }
    #[inline]
    fn pmf(&self, light: u32) -> f32 {
        bucket_pmf(light, self.count)
    }
}

/// Lights in proportion to their power, through an alias table (Walker 1977, Vose 1991);
/// each light holds its own probability (`Light::pmf`).
#[derive(Clone, Copy, Debug)]
pub struct PowerLightSampler<'a> {
    pub table: &'a [AliasEntry],
    pub lights: &'a [Light],
}

impl PowerLightSampler<'_> {
    /// The light of table entry `i` (a uniform index) and a 32-bit coin.
    #[inline]
    pub fn pick(&self, i: u32, coin: u32) -> u32 {
        let e = &self.table[i as usize];
        if coin < e.threshold {
            i
        } else {
            e.other
        }
    }
}

impl LightSampler for PowerLightSampler<'_> {
    fn sample(&self, r: u32, coin: u32) -> (u32, f32) {
        let l = self.pick(r % self.table.len() as u32, coin);
        (l, self.pmf(l))
    }
    fn pmf(&self, light: u32) -> f32 {
        self.lights[light as usize].pmf
    }
}

/// Builds the alias table of `weights` (Vose's method, in f64) and each light's pmf: the
/// probability that `PowerLightSampler::sample` really gives that light, from the integer
/// thresholds and the bucket probabilities of `r mod N`, exact until the final rounding to
/// f32. A light of positive weight keeps at least one coin value of its bucket, so that
/// its pmf is never 0 however small its share (it is then larger than its share, which
/// costs variance, not bias). All-zero weights give the uniform table.
pub fn alias_table(weights: &[f64]) -> (Vec<AliasEntry>, Vec<f32>) {
    let n = weights.len();
    let positive = |x: f64| x.is_finite() && x > 0.0;
    let total: f64 = weights.iter().filter(|w| positive(**w)).sum();
    let w: Vec<f64> = if total > 0.0 {
        weights
            .iter()
            .map(|&x| {
                if positive(x) {
                    x * n as f64 / total
                } else {
                    0.0
                }
            })
            .collect()
    } else {
        vec![1.0; n]
    };
    let has_weight: Vec<bool> = w.iter().map(|&x| x > 0.0).collect();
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
    // What is left holds (up to rounding) exactly one bucket's worth: it keeps every coin
    // (threshold u32::MAX with itself as the alias).
    let table: Vec<AliasEntry> = (0..n)
        .map(|i| {
            let full = threshold[i] >= 1.0 || alias[i] == i as u32;
            let t = (threshold[i] * 4294967296.0).round().min(u32::MAX as f64) as u32;
            let min = u32::from(has_weight[i]);
            AliasEntry {
                threshold: if full { u32::MAX } else { t.max(min) },
                other: if full { i as u32 } else { alias[i] },
            }
        })
        .collect();
    // pmf(l) = sum over buckets b of P(b) (coins kept) / 2^32, in integers: P(b) 2^32 is
    // floor(2^32 / n) or one more, and a full bucket gives all 2^32 coins to itself.
    let (q, rem) = (
        (1u128 << 32) / n.max(1) as u128,
        (1u128 << 32) % n.max(1) as u128,
    );
    let mut count = vec![0u128; n];
    for (b, e) in table.iter().enumerate() {
        let pb = q + u128::from((b as u128) < rem);
        let keep = e.threshold as u128 + u128::from(e.other == b as u32);
        count[b] += pb * keep.min(1 << 32);
        if e.other != b as u32 {
            count[e.other as usize] += pb * ((1u128 << 32) - e.threshold as u128);
        }
    }
    let pmf = count
        .iter()
        .map(|&c| (c as f64 / 2f64.powi(64)) as f32)
        .collect();
    (table, pmf)
}

/// The probability that `PowerLightSampler::sample` gives each light, found from the
/// sampler alone: per bucket, the number of `r` values that select it and, by bisection
/// over the coin (it keeps its light below some value and not above), the coins that
/// keep it. For checking stored pmfs against what sampling does.
pub fn exact_sampling_probabilities(table: &[AliasEntry], lights: &[Light]) -> Vec<f64> {
    let s = PowerLightSampler { table, lights };
    let n = table.len() as u64;
    let mut p = vec![0.0f64; table.len()];
    for b in 0..n {
        let buckets = ((1u64 << 32) / n + u64::from(b < (1u64 << 32) % n)) as f64;
        let r = b as u32;
        let own = |coin: u32| s.sample(r, coin).0 == r;
        // The number of coins that keep the bucket's own light: all below the first that
        // does not.
        let (mut lo, mut hi) = (0u64, 1u64 << 32);
        while lo < hi {
            let mid = (lo + hi) / 2;
            if own(mid as u32) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        let keep = lo as f64;
        p[b as usize] += buckets * keep / 2f64.powi(64);
        if keep < 4294967296.0 {
            let other = s.sample(r, u32::MAX).0 as usize;
            p[other] += buckets * (4294967296.0 - keep) / 2f64.powi(64);
        }
    }
    p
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
            let (l, p) = sampler.sample(rng_u32(key, 2 * i), rng_u32(key, 2 * i + 1));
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
        fn sample(&self, r: u32, coin: u32) -> (u32, f32) {
            self.0.sample(if r % 64 == 0 { 0 } else { r }, coin)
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
        let random_lights: Vec<Light> = pmf
            .iter()
            .map(|&pmf| Light {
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

    fn scene_file(rel: &str) -> crate::Scene {
        let p = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../..")
            .join(rel);
        crate::load_scene(&p).unwrap_or_else(|e| panic!("{e}"))
    }

    /// The stored pmf of every light is the probability that sampling gives it, found
    /// from the sampler alone (bisection over its coin), to f32 rounding: on the hard case
    /// whose faint light has an alias threshold of 1.3e-8 (a 24-bit coin kept it 4.5 times
    /// too often), twelve orders of intensity, and the many-lights scene.
    #[test]
    fn stored_pmfs_are_the_exact_sampling_probabilities() {
        for file in [
            "scenes/hard/alias_small_threshold.toml",
            "scenes/hard/intensity_range.toml",
            "scenes/many_lights.toml",
        ] {
            let s = scene_file(file);
            let exact = exact_sampling_probabilities(&s.light_table, &s.lights);
            for (l, light) in s.lights.iter().enumerate() {
                let (p, e) = (light.pmf as f64, exact[l]);
                assert!(e > 0.0, "{file}: light {l} is never drawn");
                assert!(
                    (p - e).abs() <= 1e-7 * e,
                    "{file}: light {l}: pmf {p:e}, drawn with {e:e}"
                );
            }
        }
        // The faint light's pmf is its share, 1 / 150000001, to the threshold's integer
        // quantisation (57 coins of 2^32 in its bucket: 0.5%).
        let s = scene_file("scenes/hard/alias_small_threshold.toml");
        let share = 1.0 / 150_000_001.0;
        assert!(
            (s.lights[0].pmf as f64 - share).abs() < 1e-2 * share,
            "{}",
            s.lights[0].pmf
        );
    }

    #[test]
    fn a_light_of_any_positive_power_keeps_a_positive_pmf_and_zero_power_none() {
        let (table, pmf) = alias_table(&[1.0, 1e-30, 0.0, 3.0]);
        assert!(pmf[1] > 0.0 && pmf[1] < 1e-9, "{}", pmf[1]);
        assert_eq!(pmf[2], 0.0);
        let lights: Vec<Light> = pmf
            .iter()
            .map(|&pmf| Light {
                pmf,
                ..Default::default()
            })
            .collect();
        let exact = exact_sampling_probabilities(&table, &lights);
        for l in 0..4 {
            assert!(
                (pmf[l] as f64 - exact[l]).abs() <= 1e-7 * exact[l],
                "light {l}"
            );
        }
        assert!((pmf.iter().map(|&p| p as f64).sum::<f64>() - 1.0).abs() < 1e-6);
    }
}
