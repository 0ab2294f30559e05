//! Output folders written all at once: a command writes into a staging folder beside
//! `--out` and moves the files in only when it succeeds, so that a failed run leaves the
//! folder as it was. A path that cannot be a folder is bad input (exit 2).

use crate::report::UsageError;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};

pub struct Staged {
    target: PathBuf,
    staging: PathBuf,
}

impl Staged {
    /// Checks `--out` and makes the staging folder, before any work is done.
    pub fn begin(out: &Path) -> Result<Staged> {
        let bad = |why: String| UsageError(format!("--out {}: {why}", out.display()));
        if out.exists() && !out.is_dir() {
            return Err(bad("exists and is not a folder".into()).into());
        }
        let abs = std::path::absolute(out).map_err(|e| bad(e.to_string()))?;
        let parent = abs.parent().unwrap_or(Path::new("/")).to_path_buf();
        let name = abs.file_name().and_then(|n| n.to_str()).unwrap_or("out");
        std::fs::create_dir_all(&parent)
            .map_err(|e| bad(format!("cannot create {}: {e}", parent.display())))?;
        let staging = parent.join(format!(".{name}.restir-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        std::fs::create_dir(&staging)
            .map_err(|e| bad(format!("cannot write in {}: {e}", parent.display())))?;
        Ok(Staged {
            target: out.to_path_buf(),
            staging,
        })
    }

    /// Where to write `name` now.
    pub fn path(&self, name: &str) -> PathBuf {
        self.staging.join(name)
    }

    /// The staging folder (for writers that take a folder).
    pub fn dir(&self) -> &Path {
        &self.staging
    }

    /// Where `name` will be once the command succeeded (for reports and messages).
    pub fn final_path(&self, name: &str) -> PathBuf {
        self.target.join(name)
    }

    /// Moves every staged file into `--out`.
    pub fn commit(self) -> Result<()> {
        std::fs::create_dir_all(&self.target)
            .with_context(|| format!("cannot create output folder {}", self.target.display()))?;
        for e in std::fs::read_dir(&self.staging)? {
            let e = e?;
            let to = self.target.join(e.file_name());
            // A folder (OUT/frames) replaces the previous run's whole, not file by file.
            if e.file_type()?.is_dir() && to.is_dir() {
                std::fs::remove_dir_all(&to)
                    .with_context(|| format!("cannot replace {}", to.display()))?;
            }
            std::fs::rename(e.path(), &to)
                .with_context(|| format!("cannot move {} into place", to.display()))?;
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
    }
}
