//! The verdict of `restir verify`, and its power: the smallest uniform and local biases
//! the rule detects with 99% probability at the run's own standard errors.

/// Differences below this fraction of the reference are float rounding (sums in another
/// order, f32 against the reference's f64), not bias: it is added in quadrature to every
/// standard error, so that a noiseless region cannot produce a huge z from rounding.
pub const ROUNDING: f64 = 1e-5;
/// Slack on the energy ratio beyond its standard errors (rounding of the image sums).
pub const ENERGY_SLACK: f64 = 1e-4;
/// |z| above which one of the 16 blocks fails (with 4 channels, 64 tests: a normal
/// distribution exceeds it somewhere with probability 4e-4).
pub const BLOCK_Z: f64 = 4.5;
/// |z| above which a 4x4 tile counts, and the share of tiles (or the count, if larger)
/// that may: a bias spread thinly over many tiles.
pub const TILE_Z: f64 = 4.0;
pub const TILE_SHARE: f64 = 0.01;
pub const TILE_COUNT: usize = 2;
/// The chance that one of the image's tiles passes [`tile_z_max`] in luminance with
/// normal statistics: a bias in a few tiles fails however few they are.
/// 1e-4, not the blocks' 4e-4: ReSTIR's tiles have longer tails than the normal's at any
/// run count measured (correct estimators' tiles at |z| 5-7.7 at 256-768 runs,
/// docs/results.md "How often verify cries wolf"), and a few-tile bias that matters
/// stands far out (three tiles x 1.2: |z| 16 at 256 runs on the seed scene at 96x72).
pub const TILE_ALPHA: f64 = 1e-4;
/// Pixels that render one value in every run below the reference (larger values no run
/// drew, such as a light no run sampled: with few runs and rare lights there are many,
/// but they lack little energy) may lack at most this share of the reference energy.
pub const UNLIT_SHARE: f64 = 0.01;
/// The chance that some pixel rendering one value in every run exceeds the reference by
/// more than values no run drew could take away (rule 5), for a correct estimator. Taken
/// at the most runs a check may add: a failure at fewer only adds runs, and the power at
/// the first count stays (a few % where the first count's own would allow 25-45%).
/// Such pixels are common where the estimator's weight is exact for its sample (point
/// lights selected exactly: a pixel whose other lights are rarely selected renders one
/// light's colour in every run, in the reference's luminance).
pub const CONSTANT_ALPHA: f64 = 1e-4;
/// The one-sided normal quantile of 99% power.
pub const Z_POWER: f64 = 2.326;
/// A failing check adds runs (doubling them) up to this multiple of the runs asked for,
/// by default, and the verdict is that of the last count: estimators with long tails
/// (rare large values: RIS over thousands of lights, 1/Z beside small emitters) put
/// tiles and blocks far below the reference when few runs drew no tail, and a bias stays
/// at every count. The level can only fall (a correct estimator fails only if it fails at
/// every count) and the power at the first count is nearly kept (a bias's z grows with
/// the runs).
pub const MAX_RUNS_FACTOR: u32 = 16;

pub const RULE: &str = "PASS iff (1) no NaN or Inf; (2) in luminance and in each of R, G, B: |energy ratio - 1| <= 4 standard \
errors + 1e-4; (3) none of the 4x4 grid of image blocks has |z| > 4.5 in any channel; (4) in each channel at most 1% of \
4x4-pixel tiles (or 2, if more) have |z| > 4, and in luminance none has |z| above the level that T normal tiles pass \
with probability 1e-4 (5.17 for T = 432); (5) a pixel that renders one value x in every run, in every channel, exceeds \
the reference in no channel by more than q x, q the probability the other values may have together that the most \
runs allowed, M, miss in one of the C pixels the reference lights with probability 1e-4 ((1 - q)^M = 1e-4 / C: unseen \
values can take at most q x from the mean, no pixel being negative), and those below it (larger values no run drew, such as a light no run sampled) lack at \
most 1% of the energy. z = (mean - reference) / hypot(standard error, reference's standard error, 1e-5 reference); \
a block's or tile's z against the runs' skew (below the reference where rare large values skew them right) is \
Hall's skewness-corrected z where that is nearer 0; a constant pixel equals the reference within 1e-5 of it and 4.5 of its standard errors. A FAIL at K runs is checked again at 2K, 4K, ... \
(the runs so far kept) up to the most runs allowed; the verdict is the last count's.";

/// P(|Z| > z) of a standard normal Z: erfc(z / sqrt 2), from Numerical Recipes' Chebyshev
/// fit of erfc (relative error under 1.2e-7 everywhere).
pub fn normal_two_sided(z: f64) -> f64 {
    let x = z.abs() / std::f64::consts::SQRT_2;
    let t = 1.0 / (1.0 + 0.5 * x);
    let c = [
        -1.26551223,
        1.00002368,
        0.37409196,
        0.09678418,
        -0.18628806,
        0.27886807,
        -1.13520398,
        1.48851587,
        -0.82215223,
        0.17087277,
    ];
    let poly = c.iter().rev().fold(0.0, |acc, &k| acc * t + k);
    t * (-x * x + poly).exp()
}

/// The |z| that one of `tests` normal z-scores passes with probability [`TILE_ALPHA`]
/// (Bonferroni: each at TILE_ALPHA / tests), by bisection.
pub fn tile_z_max(tests: usize) -> f64 {
    let p = TILE_ALPHA / tests.max(1) as f64;
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..100 {
        let mid = 0.5 * (lo + hi);
        (lo, hi) = if normal_two_sided(mid) > p {
            (mid, hi)
        } else {
            (lo, mid)
        };
    }
    hi
}

/// Mean and standard error of K samples given their sum and sum of squares.
pub fn stats(sum: f64, sum2: f64, k: f64) -> (f64, f64) {
    let mean = sum / k;
    let var = ((sum2 - k * mean * mean) / (k - 1.0)).max(0.0);
    (mean, (var / k).sqrt())
}

/// A region's z with the runs' skewness taken into account where it would overstate the
/// evidence (Hall 1992, "On the removal of skewness by transformation", JRSS B 54: 221-228;
/// the monotone form of Johnson's 1978 modified t). `a` is the skewness of the statistic
/// mean - reference: the runs' third central moment over K^2 and the cube of z's
/// denominator. A right-skewed estimator (rare large values: 1/Z beside the spheres a
/// moving light grazes, RIS over 4,096 lights) puts its mean below the reference, with a
/// standard error too small, in the sets that drew little of its tail, and only there:
/// its z is skewed left, so that a z against the tail (below the reference, for a > 0) is
/// taken as Hall's g(z) = z + a z^2 / 3 + a^2 z^3 / 27 + a / 6 where that is nearer 0.
/// z with the tail is left as it is: the correction would raise it, so that side stays as
/// conservative as before. (moving_lights at 32x24, 1/Z, tile (7, 0) of frame 16: z -6.8
/// at 6,144 runs where five other seed sets put the tile at -0.2 to +1.0; g(z) -4.8.)
pub fn skew_corrected(z: f64, a: f64) -> f64 {
    if !a.is_finite() || a == 0.0 || z * a >= 0.0 {
        return z;
    }
    // The mirror image for a left skew: g(z; a) = -g(-z; -a).
    let (t, b) = (z * a.signum(), a.abs());
    let g = t + b * t * t / 3.0 + b * b * t * t * t / 27.0 + b / 6.0;
    // Within [z, 0]: near 0, g's b / 6 would cross to the other side.
    t.max(g.min(0.0)) * a.signum()
}

/// The skewness of the difference between the mean of K runs and the reference: the runs'
/// third central moment (from the sums of the runs' values, squares and cubes) over K^2,
/// over `s`^3, s the standard deviation of that difference (z's denominator).
pub fn mean_skewness(sum: f64, sum2: f64, sum3: f64, k: f64, s: f64) -> f64 {
    let mean = sum / k;
    let m3 = sum3 / k - 3.0 * mean * sum2 / k + 2.0 * mean * mean * mean;
    let a = m3 / (k * k * s * s * s);
    if a.is_finite() {
        a
    } else {
        0.0
    }
}

/// z of a mean against its reference, rounding and the reference's own standard error
/// `ref_se` (0 for an exact one) included.
pub fn z_score(mean: f64, se: f64, reference: f64, ref_se: f64) -> f64 {
    let d = mean - reference;
    let s = z_denominator(se, reference, ref_se);
    if s > 0.0 {
        d / s
    } else if d.abs() <= 1e-30 {
        0.0
    } else {
        f64::INFINITY.copysign(d)
    }
}

/// The standard deviation of mean - reference that z divides by.
pub fn z_denominator(se: f64, reference: f64, ref_se: f64) -> f64 {
    se.hypot(ROUNDING * reference.abs()).hypot(ref_se)
}

/// The smallest relative bias of the whole image (every channel scaled alike) that (2)
/// detects with 99% probability: in the channel with the smallest standard error.
pub fn uniform_power(ratio_se: &[f64]) -> f64 {
    ratio_se
        .iter()
        .filter(|se| se.is_finite())
        .map(|se| (4.0 + Z_POWER) * se + ENERGY_SLACK)
        .fold(f64::INFINITY, f64::min)
}

/// The smallest relative bias of one region that a |z| limit `z_limit` detects with 99%
/// probability, for the median region (relative standard errors of the regions).
pub fn region_power(z_limit: f64, rel_se: &[f64]) -> f64 {
    let mut v: Vec<f64> = rel_se.iter().copied().filter(|v| v.is_finite()).collect();
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    (z_limit + Z_POWER) * v[v.len() / 2]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn power_is_the_threshold_plus_the_99_percent_quantile() {
        // A bias of exactly the reported size sits Z_POWER standard errors beyond the
        // threshold: it is detected unless the noise pulls it back by more, 1% of the time.
        let se = 0.001;
        let b = uniform_power(&[2.0 * se, se, f64::NAN]);
        assert!(((b - ENERGY_SLACK) / se - (4.0 + Z_POWER)).abs() < 1e-9);
        assert_eq!(
            region_power(BLOCK_Z, &[0.01, f64::NAN, 0.03, 0.02]),
            (BLOCK_Z + Z_POWER) * 0.02
        );
        assert_eq!(z_score(1.0, 0.0, 1.0, 0.0), 0.0);
        assert!(
            z_score(1.1, 0.0, 1.0, 0.0) > 1e3,
            "a noiseless mismatch has a huge z"
        );
        // The reference's own error counts like the run's.
        assert!((z_score(1.1, 0.03, 1.0, 0.04) - 2.0).abs() < 1e-3);
    }

    #[test]
    fn normal_tails_and_the_tile_limit() {
        use crate::verify::{NORMAL_ABOVE_3, NORMAL_ABOVE_4};
        for (z, p) in [(3.0, NORMAL_ABOVE_3), (4.0, NORMAL_ABOVE_4), (0.0, 1.0)] {
            assert!((normal_two_sided(z) / p - 1.0).abs() < 1e-4, "{z}");
        }
        // 5.7330e-7 = P(|Z| > 5).
        assert!((normal_two_sided(5.0) / 5.7330e-7 - 1.0).abs() < 1e-4);
        // The RULE's example: 432 tiles (96x72).
        let z = tile_z_max(432);
        assert!((z - 5.17).abs() < 0.005, "{z}");
        assert!((normal_two_sided(z) * 432.0 / TILE_ALPHA - 1.0).abs() < 1e-6);
        assert!(tile_z_max(10) < z && z < tile_z_max(100_000));
    }

    /// z and the skewness `a` of one set of n draws against the true mean.
    fn set_z(draws: &[f64], truth: f64) -> (f64, f64) {
        let k = draws.len() as f64;
        let [s1, s2, s3] = [1, 2, 3].map(|p| draws.iter().map(|x| x.powi(p)).sum::<f64>());
        let (mean, se) = stats(s1, s2, k);
        let a = mean_skewness(s1, s2, s3, k, z_denominator(se, truth, 0.0));
        (z_score(mean, se, truth, 0.0), a)
    }

    #[test]
    fn hall_correction_is_monotone_and_only_pulls_against_the_tail_towards_0() {
        assert_eq!(skew_corrected(-5.6, 0.0), -5.6);
        assert_eq!(skew_corrected(5.6, 0.1), 5.6, "z with the tail stays");
        let g = -5.6 + 0.1 * 5.6 * 5.6 / 3.0 - 0.01 * 5.6f64.powi(3) / 27.0 + 0.1 / 6.0;
        assert!((skew_corrected(-5.6, 0.1) - g).abs() < 1e-12);
        assert_eq!(skew_corrected(5.6, -0.1), -skew_corrected(-5.6, 0.1));
        // Far past -9 / a the cubic would overshoot: z stays.
        assert_eq!(skew_corrected(-100.0, 0.1), -100.0);
        let grid: Vec<f64> = (0..400_000).map(|i| -200.0 + 0.001 * i as f64).collect();
        for a in [0.02, 0.1, 0.5, 30.0] {
            let c: Vec<f64> = grid.iter().map(|&z| skew_corrected(z, a)).collect();
            assert!(c.windows(2).all(|w| w[0] <= w[1]), "monotone at a = {a}");
            // Never farther from 0 than z, nor across it: only a FAIL turns into a PASS.
            let within = |(z, c): (&f64, &f64)| c * z >= 0.0 && c.abs() <= z.abs();
            assert!(grid.iter().zip(&c).all(within), "a = {a}");
        }
        assert_eq!(skew_corrected(-0.01, 0.5), 0.0);
        // Four runs 0, 0, 0, 4: mean 1, third central moment 6, over K^2 = 16.
        assert!((mean_skewness(4.0, 16.0, 64.0, 4.0, 1.0) - 0.375).abs() < 1e-12);
    }

    #[test]
    fn the_correction_keeps_a_long_tail_from_crying_wolf_and_a_bias_fails() {
        // Pareto draws of index 1.8 (the Hill index of the tile that failed, moving_lights
        // 1/Z): 384 runs, 2,000 sets. Below -4 the plain z falls in 46 of them (the
        // normal's 0.003%: none), the corrected z in 2.
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut uniform = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state >> 11) as f64 / (1u64 << 53) as f64
        };
        let (alpha, n, sets) = (1.8, 384, 2000);
        let truth = alpha / (alpha - 1.0);
        let (mut plain, mut corrected) = (0, 0);
        for _ in 0..sets {
            let v: Vec<f64> = (0..n)
                .map(|_| (1.0 - uniform()).powf(-1.0 / alpha))
                .collect();
            let (z, a) = set_z(&v, truth);
            plain += (z < -4.0) as u32;
            corrected += (skew_corrected(z, a) < -4.0) as u32;
        }
        assert!(plain >= 15, "the plain z cries wolf in {plain} of {sets}");
        assert!(corrected <= 8, "the corrected z in {corrected} of {sets}");
        // A bias of 6 standard errors in normal-like draws (sums of 12 uniforms): the
        // correction moves z little (sample skewness alone), and 93% of sets fail past 4.5.
        let mut caught = 0;
        for _ in 0..50 {
            let v: Vec<f64> = (0..n)
                .map(|_| (0..12).map(|_| uniform()).sum::<f64>() - 6.0)
                .collect();
            let (z, a) = set_z(&v, 6.0 / (n as f64).sqrt());
            let c = skew_corrected(z, a);
            assert!((c - z).abs() < 0.3, "{z} -> {c}");
            caught += (c < -4.5) as u32;
        }
        assert!(caught >= 40, "{caught} of 50");
    }
}
