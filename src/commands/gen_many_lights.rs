//! `restir gen-many-lights` and `restir gen-many-emitters`: the many-lights scene with any
//! number of point lights or of emissive triangles; `restir gen-many-objects`: a hundred
//! moving bunnies or their still version; `restir gen-mesh`: the rays bench's
//! mesh with any number of triangles.

use crate::report::UsageError;
use anyhow::{Context, Result};
use std::io::Write;
use std::path::PathBuf;

pub fn gen_many_lights(count: u32, out: Option<PathBuf>, moving_camera: bool) -> Result<()> {
    write_scene(out, || match moving_camera {
        true => restir_scene::generate::many_lights_moving(count),
        false => restir_scene::generate::many_lights(count),
    })
}

pub fn gen_many_emitters(count: u32, out: Option<PathBuf>, moving_camera: bool) -> Result<()> {
    write_scene(out, || match moving_camera {
        true => restir_scene::generate::many_emitters_moving(count),
        false => restir_scene::generate::many_emitters(count),
    })
}

pub fn gen_many_objects(out: Option<PathBuf>, still: bool) -> Result<()> {
    write_scene(out, || restir_scene::generate::many_objects(!still))
}

pub fn gen_mesh(triangles: u32, out: Option<PathBuf>) -> Result<()> {
    write_scene(out, || restir_scene::generate::mesh_scene(triangles))
}

/// Writes the scene `text` makes to `out` (atomically) or to standard output.
fn write_scene(out: Option<PathBuf>, text: impl FnOnce() -> String) -> Result<()> {
    if let Some(p) = &out {
        refuse_dangling_link(p)?;
        // Never replace a device, a folder or a pipe with a text file.
        if p.exists() && !p.is_file() {
            return Err(UsageError(format!(
                "--out {}: exists and is not a regular file",
                p.display()
            ))
            .into());
        }
        // A folder that is not there is a wrong argument (exit 2), as render's --out is; a
        // write that fails in a folder that is there is the environment's (exit 1).
        let parent = std::path::absolute(p)
            .ok()
            .and_then(|a| a.parent().map(|d| d.to_path_buf()));
        if let Some(d) = parent.filter(|d| !d.is_dir()) {
            return Err(UsageError(format!(
                "--out {}: {} is not a folder",
                p.display(),
                d.display()
            ))
            .into());
        }
    }
    let text = text();
    // A link to a file is written through: its target gets the scene and the link
    // stays (the atomic rename would replace the link itself).
    let out = out.map(|p| std::fs::canonicalize(&p).unwrap_or(p));
    match out {
        Some(p) => restir_eval::write_atomic(&p, |tmp| {
            std::fs::write(tmp, &text).with_context(|| format!("cannot write {}", p.display()))
        }),
        None => {
            // A failed write (a full disk, a closed pipe) is an error, never a silent
            // success.
            let mut lock = std::io::stdout().lock();
            lock.write_all(text.as_bytes())
                .and_then(|_| lock.flush())
                .context("cannot write the scene to standard output")
        }
    }
}

/// Refuses an --out that is a symbolic link to nothing. Written through, it would create
/// a file where the command line does not show (the target may be in another folder,
/// left by a move or a deleted checkout), and replaced, the link would be lost; a link
/// to nothing is most often a stale one, and the refusal costs one `rm` where a write in
/// the wrong place cannot be undone. A link to a file is written through (`write_scene`).
fn refuse_dangling_link(p: &std::path::Path) -> Result<()> {
    let is_link = std::fs::symlink_metadata(p).is_ok_and(|m| m.file_type().is_symlink());
    let e = match std::fs::metadata(p) {
        Err(e) if is_link => e,
        _ => return Ok(()),
    };
    let target = std::fs::read_link(p).unwrap_or_default();
    let why = match e.kind() {
        std::io::ErrorKind::NotFound => "which does not exist".to_string(),
        _ => format!("which cannot be followed ({e})"),
    };
    Err(UsageError(format!(
        "--out {}: a symbolic link to {}, {why} (give the target itself, or remove the link)",
        p.display(),
        target.display()
    ))
    .into())
}
