//! A shard of `restir verify`: its blocks' sums and the references they are checked
//! against, in a folder that `restir merge` reads (`crate::shard`).

use super::{block_count, outputs, Checked, FrameCheck, Sums, VerifyOutput};
use crate::shard::{in_order, Manifest, Shard, MANIFEST};
use anyhow::{bail, Context, Result};
use restir_cpu::reference::Reference;
use std::path::Path;

/// The sums, after the manifest: each checked frame's reference (image, standard errors;
/// f32), then every block's sums of each checked frame (`Sums::write`).
pub const DATA: &str = "verify-shard.bin";

/// Everything but the sums that one run's result depends on.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct VerifyMeta {
    pub checked: Checked,
    pub width: u32,
    pub height: u32,
    pub runs: u32,
    pub frames: u32,
    pub animated: bool,
}

/// Writes shard `m.shard`'s folder `dir`: the manifest and the data.
pub fn write(
    dir: &Path,
    m: &Manifest<VerifyMeta>,
    checks: &[FrameCheck],
    blocks: &[Vec<Sums>],
) -> Result<()> {
    let mut data = Vec::new();
    for c in checks {
        for part in c.reference() {
            let values = part.iter().flatten().map(|&v| v as f64);
            super::sums::put(&mut data, values);
        }
    }
    for b in blocks.iter().flatten() {
        b.write(&mut data);
    }
    std::fs::write(dir.join(DATA), data)?;
    std::fs::write(dir.join(MANIFEST), serde_json::to_string_pretty(m)?)?;
    Ok(())
}

/// One shard read back: its references as checks, and its blocks' sums.
struct Read {
    checks: Vec<FrameCheck>,
    blocks: Vec<Vec<Sums>>,
}

fn read(dir: &Path, meta: &VerifyMeta, shard: Shard) -> Result<Read> {
    let path = dir.join(DATA);
    let bytes = std::fs::read(&path).with_context(|| format!("{}: cannot read", path.display()))?;
    let input = &mut bytes.as_slice();
    let n = (meta.width * meta.height) as usize;
    let mut checks = Vec::new();
    for _ in &meta.checked.check {
        let mut part = || -> Result<Vec<[f32; 4]>> {
            let v = super::sums::take_f64(input, 4 * n)?;
            Ok(v.chunks_exact(4)
                .map(|c| [0, 1, 2, 3].map(|k| c[k] as f32))
                .collect())
        };
        let (image, std_error) = (part()?, part()?);
        checks.push(FrameCheck::new(
            Reference { image, std_error },
            meta.width,
            meta.height,
        ));
    }
    let mut blocks = Vec::new();
    for _ in shard.part(block_count(meta.runs)) {
        let mut block = Vec::new();
        for c in &checks {
            let mut s = c.sums();
            s.read(input)
                .with_context(|| format!("{}", path.display()))?;
            block.push(s);
        }
        blocks.push(block);
    }
    if !input.is_empty() {
        bail!(
            "{}: {} bytes more than its manifest describes",
            path.display(),
            input.len()
        );
    }
    Ok(Read { checks, blocks })
}

/// The shards in `dirs` combined: the description, the adapters they ran on, and every
/// checked frame's result, bit for bit that of one `restir verify`.
pub fn merge(dirs: &[&Path]) -> Result<(VerifyMeta, Vec<String>, Vec<VerifyOutput>)> {
    let shards = in_order(dirs)?;
    let meta: VerifyMeta = serde_json::from_value(shards[0].0.meta.clone())
        .with_context(|| format!("{}: not a verify shard", shards[0].1.display()))?;
    let mut adapters: Vec<String> = Vec::new();
    let (mut checks, mut totals) = (Vec::new(), Vec::new());
    for (k, (m, dir)) in shards.iter().enumerate() {
        let r = read(dir, &meta, m.shard)?;
        if !adapters.contains(&m.adapter) {
            adapters.push(m.adapter.clone());
        }
        if k == 0 {
            totals = r.checks.iter().map(FrameCheck::sums).collect();
            checks = r.checks;
        } else if checks
            .iter()
            .zip(&r.checks)
            .any(|(a, b)| a.reference() != b.reference())
        {
            bail!(
                "{}: its references differ from shard 0's (another version of the code?)",
                dir.display()
            );
        }
        for block in &r.blocks {
            totals.iter_mut().zip(block).for_each(|(t, b)| t.combine(b));
        }
    }
    Ok((
        meta.clone(),
        adapters,
        // A sharded check takes exactly its runs.
        outputs(&meta.checked, &checks, &totals, 0),
    ))
}
