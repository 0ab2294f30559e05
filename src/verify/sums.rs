//! What verify accumulates over the runs of one checked frame, in blocks of `BLOCK_RUNS`
//! runs. The total is the blocks' sums added in block order, in one process or after
//! `restir merge` of shards (each shard holds whole blocks): the same additions in the same
//! order, so that a merged result is bit for bit that of one run.

use super::regions::{channels, RegionSums, Regions, CHANNELS};
use anyhow::{bail, Result};

/// Runs a block: a shard holds whole blocks.
pub const BLOCK_RUNS: u32 = 8;

#[derive(Clone)]
pub struct Sums {
    pub runs: u32,
    pub sum: Vec<f64>,
    pub sum2: Vec<f64>,
    /// The first run's value in every channel, and whether every run gave that value.
    pub first: Vec<[f64; CHANNELS]>,
    pub all_equal: Vec<bool>,
    pub rgb_sum: Vec<[f64; 3]>,
    pub non_finite: Vec<bool>,
    pub image: RegionSums,
    pub blocks: RegionSums,
    pub tiles: RegionSums,
}

impl Sums {
    pub fn new(n: usize, [image, blocks, tiles]: [&Regions; 3]) -> Sums {
        Sums {
            runs: 0,
            sum: vec![0.0; n],
            sum2: vec![0.0; n],
            first: vec![[0.0; CHANNELS]; n],
            all_equal: vec![true; n],
            rgb_sum: vec![[0.0; 3]; n],
            non_finite: vec![false; n],
            image: image.sums(),
            blocks: blocks.sums(),
            tiles: tiles.sums(),
        }
    }

    /// One run's image; returns its pixels' channel values (0 where not finite).
    pub fn add_pixels(&mut self, img: &[[f32; 4]]) -> Vec<[f64; CHANNELS]> {
        let mut values = vec![[0.0f64; CHANNELS]; self.sum.len()];
        for (i, p) in img.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                self.non_finite[i] = true;
                continue;
            }
            let v = channels(p);
            self.sum[i] += v[0];
            self.sum2[i] += v[0] * v[0];
            if self.runs == 0 {
                self.first[i] = v;
            } else if v != self.first[i] {
                self.all_equal[i] = false;
            }
            for c in 0..3 {
                self.rgb_sum[i][c] += p[c] as f64;
            }
            values[i] = v;
        }
        self.runs += 1;
        values
    }

    /// Adds a later block's sums.
    pub fn combine(&mut self, o: &Sums) {
        for (a, b) in [(&mut self.sum, &o.sum), (&mut self.sum2, &o.sum2)] {
            a.iter_mut().zip(b).for_each(|(x, y)| *x += y);
        }
        for (a, b) in self.rgb_sum.iter_mut().zip(&o.rgb_sum) {
            (0..3).for_each(|c| a[c] += b[c]);
        }
        for i in 0..self.sum.len() {
            if self.runs == 0 {
                (self.first[i], self.all_equal[i]) = (o.first[i], o.all_equal[i]);
            } else {
                self.all_equal[i] &= o.all_equal[i] && o.first[i] == self.first[i];
            }
            self.non_finite[i] |= o.non_finite[i];
        }
        self.image.combine(&o.image);
        self.blocks.combine(&o.blocks);
        self.tiles.combine(&o.tiles);
        self.runs += o.runs;
    }

    /// The sums as little-endian bytes (a shard's file).
    pub fn write(&self, out: &mut Vec<u8>) {
        out.extend(self.runs.to_le_bytes());
        put(out, self.sum.iter().chain(&self.sum2).copied());
        put(out, self.first.iter().flatten().copied());
        put(out, self.rgb_sum.iter().flatten().copied());
        let flags = self.all_equal.iter().zip(&self.non_finite);
        out.extend(flags.map(|(&e, &f)| e as u8 | (f as u8) << 1));
        for r in [&self.image, &self.blocks, &self.tiles] {
            put(
                out,
                r.sum
                    .iter()
                    .chain(&r.sum2)
                    .chain(&r.sum3)
                    .flatten()
                    .copied(),
            );
        }
    }

    /// Reads what `write` wrote into sums shaped as `self`.
    pub fn read(&mut self, input: &mut &[u8]) -> Result<()> {
        let n = self.sum.len();
        self.runs = u32::from_le_bytes(take(input, 4)?.try_into()?);
        let v = take_f64(input, 2 * n)?;
        (self.sum, self.sum2) = (v[..n].to_vec(), v[n..].to_vec());
        self.first = arrays(&take_f64(input, CHANNELS * n)?);
        self.rgb_sum = arrays(&take_f64(input, 3 * n)?);
        let flags = take(input, n)?;
        self.all_equal = flags.iter().map(|f| f & 1 != 0).collect();
        self.non_finite = flags.iter().map(|f| f & 2 != 0).collect();
        for r in [&mut self.image, &mut self.blocks, &mut self.tiles] {
            let g = r.sum.len();
            let v: Vec<[f64; CHANNELS]> = arrays(&take_f64(input, 3 * CHANNELS * g)?);
            (r.sum, r.sum2, r.sum3) = (v[..g].to_vec(), v[g..2 * g].to_vec(), v[2 * g..].to_vec());
        }
        Ok(())
    }
}

pub fn put(out: &mut Vec<u8>, v: impl Iterator<Item = f64>) {
    v.for_each(|x| out.extend(x.to_le_bytes()));
}

fn take<'a>(input: &mut &'a [u8], n: usize) -> Result<&'a [u8]> {
    if input.len() < n {
        bail!("the shard's data ends early");
    }
    let (head, tail) = input.split_at(n);
    *input = tail;
    Ok(head)
}

pub fn take_f64(input: &mut &[u8], n: usize) -> Result<Vec<f64>> {
    let bytes = take(input, 8 * n)?;
    Ok(bytes
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().expect("8 bytes")))
        .collect())
}

fn arrays<const N: usize>(v: &[f64]) -> Vec<[f64; N]> {
    v.chunks_exact(N)
        .map(|c| c.try_into().expect("N values"))
        .collect()
}
