//! Output folders replaced whole: a command writes into a staging folder and, only when it
//! succeeds, puts that folder in place of `--out` in one step (Linux's
//! `renameat2(RENAME_EXCHANGE)`, or a plain rename where `--out` does not exist yet). A
//! run killed at any instant leaves `--out` holding every file of the old run or every
//! file of the new one, and a new run holds no file of an old one.
//!
//! Each run lists what it wrote in `--out`/`.restir-files`. Where `--out` holds files
//! that no run listed (the user's own), or is a mount point (a container volume: it
//! cannot be renamed), the files are moved in one at a time instead, the old run's listed
//! files that this one did not write are removed and the user's are kept; a kill during
//! that step can leave a mix, and a message says so. A staging folder is removed when the
//! run fails, on Ctrl-C, SIGTERM and SIGHUP (`watch_signals`), and, left by a killed run,
//! by the next run. A path that cannot be a folder is bad input (exit 2).

use crate::report::UsageError;
use anyhow::{Context, Result};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The list of what a run wrote, inside `--out`.
const MANIFEST: &str = ".restir-files";

/// Staging folders of this process, for the signal thread to remove; held while a commit
/// runs, so that a signal waits for it to finish.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

pub struct Staged {
    target: PathBuf,
    staging: PathBuf,
    /// Staging inside `--out` (a mount point): files move in one at a time.
    inside: bool,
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
        let inside = abs.is_dir() && is_mount_point(&abs);
        let (dir, prefix) = match inside {
            true => (abs.clone(), ".restir-staging-".to_string()),
            false => (parent.clone(), format!(".{name}.restir-")),
        };
        remove_stale(&dir, &prefix);
        let staging = dir.join(format!("{prefix}{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&staging);
        // Listed before it exists, and made under the lock: the signal thread, which
        // exits holding it, removes the folder either after it is made or before it is
        // listed (and then this thread waits at the lock until the process ends).
        let mut live = LIVE.lock().unwrap();
        live.push(staging.clone());
        std::fs::create_dir(&staging)
            .map_err(|e| bad(format!("cannot write in {}: {e}", dir.display())))?;
        drop(live);
        Ok(Staged {
            target: abs,
            staging,
            inside,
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

    /// Puts the staged files in place of `--out`'s.
    pub fn commit(self) -> Result<()> {
        let _hold = LIVE.lock().unwrap();
        let names = entries(&self.staging)?;
        std::fs::write(self.staging.join(MANIFEST), names.join("\n") + "\n")
            .with_context(|| format!("cannot write in {}", self.staging.display()))?;
        if self.inside {
            eprintln!(
                "note: --out {} is a mount point: its files are replaced one at a time",
                self.target.display()
            );
            return merge(&self.staging, &self.target, &names);
        }
        if !self.target.exists() {
            return std::fs::rename(&self.staging, &self.target)
                .with_context(|| format!("cannot move {} into place", self.target.display()));
        }
        let foreign = foreign_files(&self.target)?;
        if foreign.is_empty() && exchange(&self.staging, &self.target).is_ok() {
            // The staging path now holds the old run's files.
            return Ok(());
        }
        if let Some(f) = foreign.first() {
            eprintln!(
                "note: --out {} holds {f} (and {} more), which no run wrote: files are replaced one at a time, and those are kept",
                self.target.display(),
                foreign.len() - 1
            );
        }
        merge(&self.staging, &self.target, &names)
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.staging);
        if let Ok(mut live) = LIVE.lock() {
            live.retain(|p| p != &self.staging);
        }
    }
}

/// Moves the staged entries `names` into `target` one at a time (a folder replaces the
/// old one whole), removes the old run's listed entries that this run did not write, and
/// moves the list in last.
fn merge(staging: &Path, target: &Path, names: &[String]) -> Result<()> {
    let old = std::fs::read_to_string(target.join(MANIFEST)).unwrap_or_default();
    let trash = staging.join(".old");
    std::fs::create_dir(&trash)?;
    let cannot = |what: &Path| format!("cannot replace {}", what.display());
    for n in names {
        let to = target.join(n);
        if to.is_dir() && !to.is_symlink() {
            std::fs::rename(&to, trash.join(n)).with_context(|| cannot(&to))?;
        }
        std::fs::rename(staging.join(n), &to).with_context(|| cannot(&to))?;
    }
    for n in old
        .lines()
        .filter(|n| !n.is_empty() && !names.iter().any(|m| m == n))
    {
        let p = target.join(n);
        if valid_name(n) && std::fs::symlink_metadata(&p).is_ok() {
            std::fs::rename(&p, trash.join(n)).with_context(|| cannot(&p))?;
        }
    }
    let list = target.join(MANIFEST);
    std::fs::rename(staging.join(MANIFEST), &list).with_context(|| cannot(&list))
}

/// A name a manifest may list: one path component of an ordinary file or folder.
fn valid_name(n: &str) -> bool {
    !n.contains('/') && n != "." && n != ".." && n != MANIFEST
}

/// The entries of `dir` by name, sorted.
fn entries(dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for e in std::fs::read_dir(dir).with_context(|| format!("cannot read {}", dir.display()))? {
        names.push(e?.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    Ok(names)
}

/// The entries of `--out` that no run listed in its manifest (all of them without one),
/// leaving out the manifest itself and staging folders.
fn foreign_files(target: &Path) -> Result<Vec<String>> {
    let listed = std::fs::read_to_string(target.join(MANIFEST)).unwrap_or_default();
    let listed: Vec<&str> = listed.lines().collect();
    Ok(entries(target)?
        .into_iter()
        .filter(|n| n != MANIFEST && !n.starts_with(".restir-staging-") && !listed.contains(&&**n))
        .collect())
}

/// Whether `p` is on another file system than its parent (or is the root).
fn is_mount_point(p: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    let Some(parent) = p.parent() else {
        return true;
    };
    match (std::fs::metadata(p), std::fs::metadata(parent)) {
        (Ok(a), Ok(b)) => a.dev() != b.dev(),
        _ => false,
    }
}

/// Removes the staging folders `prefix` + PID in `dir` whose process has ended (left by a
/// killed run).
fn remove_stale(dir: &Path, prefix: &str) {
    let Ok(list) = std::fs::read_dir(dir) else {
        return;
    };
    for e in list.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = std::fs::remove_dir_all(e.path());
        }
    }
}

/// Swaps two paths in one step (Linux `renameat2` with `RENAME_EXCHANGE`).
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<()> {
    use std::os::unix::ffi::OsStrExt;
    let c =
        |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (a, b) = (c(a)?, c(b)?);
    // SAFETY: two NUL-terminated paths, relative to nothing (absolute).
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            a.as_ptr(),
            libc::AT_FDCWD,
            b.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<()> {
    Err(std::io::Error::from(std::io::ErrorKind::Unsupported))
}

/// Blocks SIGINT, SIGTERM and SIGHUP in this thread (so in every thread started after it)
/// and waits for them on a thread of their own, which removes this process's staging
/// folders and exits with 128 + the signal. Call first in `main`.
pub fn watch_signals() {
    // SAFETY: plain libc calls on a signal set owned here.
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        for s in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
            libc::sigaddset(&mut set, s);
        }
        if libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) != 0 {
            return;
        }
        std::thread::spawn(move || {
            let mut sig = 0;
            if libc::sigwait(&set, &mut sig) == 0 {
                let live = LIVE.lock().unwrap_or_else(|e| e.into_inner());
                for p in live.iter() {
                    remove_while_written(p);
                }
                eprintln!("restir: stopped by signal {sig}; --out was left as it was");
                std::process::exit(128 + sig);
            }
        });
    }
}

/// Removes folder `p`, which the other threads may still be writing files into: a file
/// made during the removal makes it fail (the folder not empty), so it tries again, for
/// up to about a second. Once the folder is gone their writes fail, nothing makes it
/// again (no writer creates parent folders).
fn remove_while_written(p: &Path) {
    for _ in 0..500 {
        if std::fs::remove_dir_all(p).is_ok() || !p.exists() {
            return;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
}

#[cfg(test)]
mod tests;
