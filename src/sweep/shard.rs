//! A shard of `restir sweep`: its methods' rows, in a folder that `restir merge` reads
//! (`crate::shard`).

use super::Row;
use crate::shard::{in_order, Manifest, MANIFEST};
use anyhow::{bail, Context, Result};
use std::path::Path;

/// The rows of the shard's methods (JSON; floats written to read back exactly).
pub const DATA: &str = "sweep-shard.json";

/// Everything but the rows that one run's result depends on.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SweepMeta {
    pub scene: String,
    pub width: u32,
    pub height: u32,
    pub frames: u32,
    pub animated: bool,
    /// Methods in the whole sweep (each shard runs its part, in order).
    pub methods: u32,
}

pub fn write(dir: &Path, m: &Manifest<SweepMeta>, rows: &[Row]) -> Result<()> {
    std::fs::write(dir.join(DATA), serde_json::to_string(rows)?)?;
    std::fs::write(dir.join(MANIFEST), serde_json::to_string_pretty(m)?)?;
    Ok(())
}

/// The shards in `dirs` combined: the description, the adapters they ran on, and every
/// method's rows in the order one `restir sweep` gives them.
pub fn merge(dirs: &[&Path]) -> Result<(SweepMeta, Vec<String>, Vec<Row>)> {
    let shards = in_order(dirs)?;
    let meta: SweepMeta = serde_json::from_value(shards[0].0.meta.clone())
        .with_context(|| format!("{}: not a sweep shard", shards[0].1.display()))?;
    let (mut adapters, mut rows) = (Vec::<String>::new(), Vec::new());
    for (m, dir) in &shards {
        let path = dir.join(DATA);
        let text = std::fs::read_to_string(&path)
            .with_context(|| format!("{}: cannot read", path.display()))?;
        let part: Vec<Row> = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a sweep shard's rows", path.display()))?;
        let methods = m.shard.part(meta.methods).len();
        let named = part
            .iter()
            .map(|r| &r.method)
            .collect::<std::collections::BTreeSet<_>>();
        if named.len() != methods {
            bail!(
                "{}: rows of {} methods, its shard has {methods}",
                path.display(),
                named.len()
            );
        }
        if !adapters.contains(&m.adapter) {
            adapters.push(m.adapter.clone());
        }
        rows.extend(part);
    }
    Ok((meta, adapters, rows))
}
