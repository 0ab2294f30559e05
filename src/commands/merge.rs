//! `restir merge`: shards of one verify or sweep (`--shard K/N`) combined into the result
//! one run would have given.

use crate::cli::MergeArgs;
use crate::output::Staged;
use crate::report::UsageError;
use anyhow::Result;
use std::path::Path;
use std::process::ExitCode;

pub fn merge(args: MergeArgs) -> Result<ExitCode> {
    let dirs: Vec<&Path> = args.shards.iter().map(|p| p.as_path()).collect();
    // Folders that are not one command's shards are the user's input: exit 2.
    let usage = |e: anyhow::Error| UsageError(format!("{e:#}"));
    let first = restir::shard::read_manifest(dirs[0]).map_err(usage)?;
    let staged = Staged::begin(&args.out)?;
    match first.command.as_str() {
        "verify" => {
            let (meta, adapters, outs) = restir::verify::shard::merge(&dirs).map_err(usage)?;
            super::verify::conclude(staged, &meta, &adapters.join(", "), &outs)
        }
        "sweep" => {
            let (meta, adapters, rows) = restir::sweep::shard::merge(&dirs).map_err(usage)?;
            super::sweep::conclude(staged, &meta, &adapters.join(", "), &rows)?;
            Ok(ExitCode::SUCCESS)
        }
        other => Err(UsageError(format!(
            "{}: a shard of '{other}', which restir merge does not know",
            dirs[0].display()
        ))
        .into()),
    }
}
