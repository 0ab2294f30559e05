//! `restir gen-many-lights`: the many-lights scene with any number of lights.

use anyhow::{Context, Result};
use std::path::PathBuf;

pub fn gen_many_lights(count: u32, out: Option<PathBuf>) -> Result<()> {
    let text = restir_scene::generate::many_lights(count);
    match out {
        Some(p) => restir_eval::write_atomic(&p, |tmp| {
            std::fs::write(tmp, &text).with_context(|| format!("cannot write {}", p.display()))
        }),
        None => {
            use std::io::Write;
            std::io::stdout().write_all(text.as_bytes())?;
            Ok(())
        }
    }
}
