//! Scene-file errors: each names the file, the field and the value.

use glam::Vec3;
use std::fmt;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone)]
pub struct SceneError {
    pub file: PathBuf,
    pub field: String,
    pub value: String,
    pub reason: String,
}

/// `s` cut to about `max` characters, saying how long it was: a message never echoes a
/// whole 50 MB value. Its start and its end are kept, since the end is what names the
/// thing in a path (the file) or a field (the leaf).
pub fn cut(s: &str, max: usize) -> String {
    let n = s.chars().count();
    if n <= max {
        return s.to_string();
    }
    let head: String = s.chars().take(max / 2).collect();
    let tail: String = s.chars().skip(n - max / 2).collect();
    format!("{head}...{tail} ({} bytes)", s.len())
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let file = cut(&self.file.display().to_string(), 120);
        let reason = cut(&self.reason, 300);
        if self.field.is_empty() {
            write!(f, "{file}: {reason}")
        } else {
            let (field, value) = (cut(&self.field, 80), cut(&self.value, 40));
            write!(f, "{file}: field `{field}` = {value}: {reason}")
        }
    }
}
impl std::error::Error for SceneError {}

pub(crate) struct Ctx<'a> {
    pub file: &'a Path,
}

impl Ctx<'_> {
    pub fn err(
        &self,
        field: impl Into<String>,
        value: impl fmt::Debug,
        reason: &str,
    ) -> SceneError {
        SceneError {
            file: self.file.to_path_buf(),
            field: field.into(),
            value: format!("{value:?}"),
            reason: reason.to_string(),
        }
    }
    pub fn finite(&self, field: &str, v: f64, max: f64) -> Result<f32, SceneError> {
        if !v.is_finite() {
            return Err(self.err(field, v, "must be a finite number"));
        }
        if v.abs() > max {
            return Err(self.err(field, v, &format!("magnitude must be at most {max:e}")));
        }
        Ok(v as f32)
    }
    pub fn vec3(&self, field: &str, v: impl Into<[f64; 3]>, max: f64) -> Result<Vec3, SceneError> {
        let v: [f64; 3] = v.into();
        for (i, c) in v.iter().enumerate() {
            if !c.is_finite() {
                return Err(self.err(format!("{field}[{i}]"), c, "must be a finite number"));
            }
            if c.abs() > max {
                return Err(self.err(
                    format!("{field}[{i}]"),
                    c,
                    &format!("magnitude must be at most {max:e}"),
                ));
            }
        }
        Ok(Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32))
    }
    pub fn positive(&self, field: &str, v: f64, max: f64) -> Result<f32, SceneError> {
        let f = self.finite(field, v, max)?;
        if v <= 0.0 || f <= 0.0 {
            return Err(self.err(field, v, "must be positive"));
        }
        Ok(f)
    }
    pub fn albedo(&self, field: &str, v: impl Into<[f64; 3]>) -> Result<[f32; 3], SceneError> {
        let v: [f64; 3] = v.into();
        for (i, c) in v.iter().enumerate() {
            if !(c.is_finite() && (0.0..=1.0).contains(c)) {
                return Err(self.err(format!("{field}[{i}]"), c, "albedo must lie in [0, 1]"));
            }
        }
        Ok(v.map(|c| c as f32))
    }
}

#[cfg(test)]
mod cut_tests {
    use super::cut;

    #[test]
    fn a_cut_keeps_both_ends() {
        assert_eq!(cut("short", 10), "short");
        let path = format!("/{}/scene.toml", "d".repeat(200));
        let c = cut(&path, 40);
        assert!(c.starts_with("/dddd"), "{c}");
        assert!(c.contains("scene.toml ("), "the file name is kept: {c}");
        assert!(c.ends_with(&format!("({} bytes)", path.len())), "{c}");
        assert!(c.chars().count() < 60, "{c}");
    }
}
