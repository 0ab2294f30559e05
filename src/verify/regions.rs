//! Means over regions of the image (the whole image, blocks, tiles), per channel, summed
//! over runs.

use super::rule::{stats, z_score};

/// The channels ruled on: luminance, then R, G, B.
pub const CHANNELS: usize = 4;

/// Per-run means over regions (the image, blocks or tiles) in every channel, summed over
/// runs.
pub struct Regions {
    of: Vec<usize>,
    count: Vec<f64>,
    pub sum: Vec<[f64; CHANNELS]>,
    pub sum2: Vec<[f64; CHANNELS]>,
    pub reference: Vec<[f64; CHANNELS]>,
}

impl Regions {
    pub fn new(of: Vec<usize>, regions: usize, reference: &[[f64; CHANNELS]]) -> Regions {
        let mut r = Regions {
            count: vec![0.0; regions],
            sum: vec![[0.0; CHANNELS]; regions],
            sum2: vec![[0.0; CHANNELS]; regions],
            reference: vec![[0.0; CHANNELS]; regions],
            of,
        };
        for (i, v) in reference.iter().enumerate() {
            let g = r.of[i];
            r.count[g] += 1.0;
            for c in 0..CHANNELS {
                r.reference[g][c] += v[c];
            }
        }
        for g in 0..regions {
            for c in 0..CHANNELS {
                r.reference[g][c] /= r.count[g].max(1.0);
            }
        }
        r
    }
    pub fn add_run(&mut self, values: &[[f64; CHANNELS]]) {
        let mut run = vec![[0.0; CHANNELS]; self.count.len()];
        for (i, v) in values.iter().enumerate() {
            for c in 0..CHANNELS {
                run[self.of[i]][c] += v[c];
            }
        }
        for (g, m) in run.iter().enumerate() {
            for c in 0..CHANNELS {
                let mean = m[c] / self.count[g].max(1.0);
                self.sum[g][c] += mean;
                self.sum2[g][c] += mean * mean;
            }
        }
    }
    /// (z, relative standard error) of every region and channel.
    pub fn z(&self, k: f64) -> Vec<[(f64, f64); CHANNELS]> {
        (0..self.count.len())
            .map(|g| {
                std::array::from_fn(|c| {
                    let (mean, se) = stats(self.sum[g][c], self.sum2[g][c], k);
                    let r = self.reference[g][c];
                    (
                        z_score(mean, se, r),
                        if r > 0.0 { se / r } else { f64::NAN },
                    )
                })
            })
            .collect()
    }
}

pub fn channels(p: &[f32; 4]) -> [f64; CHANNELS] {
    [
        restir_eval::luminance(p),
        p[0] as f64,
        p[1] as f64,
        p[2] as f64,
    ]
}
