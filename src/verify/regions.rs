//! Means over regions of the image (the whole image, blocks, tiles), per channel, summed
//! over runs.

use super::rule::{mean_skewness, skew_corrected, stats, z_denominator, z_score};

/// The channels ruled on: luminance, then R, G, B.
pub const CHANNELS: usize = 4;

/// A partition of the image into regions (the image, blocks or tiles) with each region's
/// reference mean in every channel.
pub struct Regions {
    of: Vec<usize>,
    count: Vec<f64>,
    pub reference: Vec<[f64; CHANNELS]>,
    /// The variance of each region's reference mean (pixels' errors independent).
    pub ref_var: Vec<[f64; CHANNELS]>,
}

impl Regions {
    /// `ref_se`: each pixel's reference standard error per channel.
    pub fn new(
        of: Vec<usize>,
        regions: usize,
        reference: &[[f64; CHANNELS]],
        ref_se: &[[f64; CHANNELS]],
    ) -> Regions {
        let mut r = Regions {
            count: vec![0.0; regions],
            reference: vec![[0.0; CHANNELS]; regions],
            ref_var: vec![[0.0; CHANNELS]; regions],
            of,
        };
        for (i, (v, e)) in reference.iter().zip(ref_se).enumerate() {
            let g = r.of[i];
            r.count[g] += 1.0;
            for c in 0..CHANNELS {
                r.reference[g][c] += v[c];
                r.ref_var[g][c] += e[c] * e[c];
            }
        }
        for g in 0..regions {
            let n = r.count[g].max(1.0);
            for c in 0..CHANNELS {
                r.reference[g][c] /= n;
                r.ref_var[g][c] /= n * n;
            }
        }
        r
    }
    pub fn sums(&self) -> RegionSums {
        let zero = vec![[0.0; CHANNELS]; self.count.len()];
        RegionSums {
            sum: zero.clone(),
            sum2: zero.clone(),
            sum3: zero,
        }
    }

    /// Adds one run's region means (from its pixels' `values`) to `s`.
    pub fn add_run(&self, s: &mut RegionSums, values: &[[f64; CHANNELS]]) {
        let mut run = vec![[0.0; CHANNELS]; self.count.len()];
        for (i, v) in values.iter().enumerate() {
            for c in 0..CHANNELS {
                run[self.of[i]][c] += v[c];
            }
        }
        for (g, m) in run.iter().enumerate() {
            for c in 0..CHANNELS {
                let mean = m[c] / self.count[g].max(1.0);
                s.sum[g][c] += mean;
                s.sum2[g][c] += mean * mean;
                s.sum3[g][c] += mean * mean * mean;
            }
        }
    }
    /// (z, relative standard error of the runs' mean over the reference) of every region
    /// and channel; both count the reference's error too, and z the runs' skewness
    /// (`skew_corrected`).
    pub fn z(&self, s: &RegionSums, k: f64) -> Vec<[(f64, f64); CHANNELS]> {
        (0..self.count.len())
            .map(|g| {
                std::array::from_fn(|c| {
                    let (mean, se) = stats(s.sum[g][c], s.sum2[g][c], k);
                    let (r, r_se) = (self.reference[g][c], self.ref_var[g][c].sqrt());
                    let a = mean_skewness(
                        s.sum[g][c],
                        s.sum2[g][c],
                        s.sum3[g][c],
                        k,
                        z_denominator(se, r, r_se),
                    );
                    // The ratio mean / r near 1: its standard error counts the reference's.
                    (
                        skew_corrected(z_score(mean, se, r, r_se), a),
                        if r > 0.0 {
                            se.hypot(r_se) / r
                        } else {
                            f64::NAN
                        },
                    )
                })
            })
            .collect()
    }
}

/// Each region's per-run means in every channel, summed over runs (and their squares and
/// cubes).
#[derive(Clone)]
pub struct RegionSums {
    pub sum: Vec<[f64; CHANNELS]>,
    pub sum2: Vec<[f64; CHANNELS]>,
    pub sum3: Vec<[f64; CHANNELS]>,
}

impl RegionSums {
    pub fn combine(&mut self, o: &RegionSums) {
        let pairs = [
            (&mut self.sum, &o.sum),
            (&mut self.sum2, &o.sum2),
            (&mut self.sum3, &o.sum3),
        ];
        for (a, b) in pairs {
            for (x, y) in a.iter_mut().zip(b) {
                for c in 0..CHANNELS {
                    x[c] += y[c];
                }
            }
        }
    }
}

/// A reference pixel's standard errors (R, G, B, luminance: `restir_cpu::reference`) in
/// the order of `channels`.
pub fn channels_se(e: &[f32; 4]) -> [f64; CHANNELS] {
    [e[3] as f64, e[0] as f64, e[1] as f64, e[2] as f64]
}

pub fn channels(p: &[f32; 4]) -> [f64; CHANNELS] {
    [
        restir_eval::luminance(p),
        p[0] as f64,
        p[1] as f64,
        p[2] as f64,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_region_z_is_corrected_by_the_skew_of_its_runs() {
        // One pixel, reference 2 (exact): runs 0, 0, 0, 4 (mean 1, third central moment
        // 6: skewed right, the mean below the reference).
        let r = Regions::new(vec![0], 1, &[[2.0; CHANNELS]], &[[0.0; CHANNELS]]);
        let mut s = r.sums();
        for v in [0.0, 0.0, 0.0, 4.0] {
            r.add_run(&mut s, &[[v; CHANNELS]]);
        }
        assert_eq!(s.sum3[0][0], 64.0);
        let (mean, se) = stats(4.0, 16.0, 4.0);
        let plain = z_score(mean, se, 2.0, 0.0);
        let den = z_denominator(se, 2.0, 0.0);
        let a = 6.0 / (16.0 * den * den * den);
        let z = r.z(&s, 4.0)[0][0].0;
        assert!((z - skew_corrected(plain, a)).abs() < 1e-12);
        assert!(plain < z && z < 0.0, "{plain} -> {z}");
    }
}
