//! Shards: one of N processes doing part of a verify or sweep (`--shard K/N`), each writing
//! its part to a folder that `restir merge` combines into exactly one run's result
//! (docs/sharding.md runs them as a Kubernetes Indexed Job or a Slurm job array).

use anyhow::{bail, Context, Result};
use std::path::Path;

/// Shard `index` of `count` (0-based, as JOB_COMPLETION_INDEX and SLURM_ARRAY_TASK_ID).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Shard {
    pub index: u32,
    pub count: u32,
}

impl Shard {
    /// The part of `0..n` this shard does: contiguous, the shards' parts in shard order
    /// making up the whole.
    pub fn part(&self, n: u32) -> std::ops::Range<u32> {
        let at = |k: u32| (n as u64 * k as u64 / self.count as u64) as u32;
        at(self.index)..at(self.index + 1)
    }
}

/// `K/N` with 0 <= K < N.
pub fn parse(s: &str) -> Result<Shard, String> {
    let bad = || format!("'{s}' is not K/N with 0 <= K < N (shard K of N, from 0)");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let (index, count) = (
        k.trim().parse().map_err(|_| bad())?,
        n.trim().parse().map_err(|_| bad())?,
    );
    if count == 0 || index >= count || count > 100_000 {
        return Err(bad());
    }
    Ok(Shard { index, count })
}

/// The file naming a shard folder's command, shard and the command's own description.
pub const MANIFEST: &str = "shard.json";

/// The version a shard is written with and merged at: the program's, and the layout of
/// its data (2: verify's region sums hold the runs' cubes, 2026-12-24), since a layout
/// can change within one program version.
pub const VERSION: &str = concat!(env!("CARGO_PKG_VERSION"), "+shards.2");

#[derive(serde::Serialize, serde::Deserialize)]
pub struct Manifest<M> {
    /// "verify" or "sweep".
    pub command: String,
    pub shard: Shard,
    /// The program version that wrote it: shards of different versions are not merged.
    pub version: String,
    /// The adapter it ran on (shards may run on different machines).
    pub adapter: String,
    pub meta: M,
}

/// Reads the manifest of shard folder `dir`.
pub fn read_manifest(dir: &Path) -> Result<Manifest<serde_json::Value>> {
    let path = dir.join(MANIFEST);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("{}: not a shard folder (no {MANIFEST})", dir.display()))?;
    let m: Manifest<serde_json::Value> = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a shard manifest", path.display()))?;
    if m.version != VERSION {
        bail!(
            "{}: written by restir {}, this is {VERSION}",
            path.display(),
            m.version,
        );
    }
    Ok(m)
}

/// The manifests of shard folders `dirs` in shard order, checked to be one command's N
/// shards, each once, with the same description (all but the shard and adapter).
pub fn in_order<'a>(dirs: &[&'a Path]) -> Result<Vec<(Manifest<serde_json::Value>, &'a Path)>> {
    let mut shards = Vec::new();
    for &dir in dirs {
        shards.push((read_manifest(dir)?, dir));
    }
    let first = &shards[0].0;
    let (command, count, meta) = (first.command.clone(), first.shard.count, first.meta.clone());
    for (m, dir) in &shards {
        if m.command != command || m.shard.count != count {
            bail!(
                "{}: shard {}/{} of {}, the first folder's of {command} in {count} shards",
                dir.display(),
                m.shard.index,
                m.shard.count,
                m.command,
            );
        }
        if m.meta != meta {
            bail!(
                "{}: another {command} (scene, size, settings or runs) than the first folder's",
                dir.display()
            );
        }
    }
    shards.sort_by_key(|(m, _)| m.shard.index);
    for (k, (m, _)) in shards.iter().enumerate() {
        if m.shard.index != k as u32 {
            bail!("shard {k}/{count} is missing or given twice");
        }
    }
    if shards.len() != count as usize {
        bail!("{} folders given for {count} shards", shards.len());
    }
    Ok(shards)
}
