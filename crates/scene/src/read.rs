//! Reading a scene file: the size limits, and TOML parsing with the `[[lights]]` tables
//! parsed one by one (`split`), so that a million lights do not build a million-table tree.

use crate::error::SceneError;
use crate::file::validate;
use crate::format::*;
use crate::model::Scene;
use std::path::Path;

/// Largest scene file read (bytes): a 10M-light file is 1.07 GiB.
pub const MAX_SCENE_BYTES: u64 = 1536 << 20;
/// Largest part of a scene file parsed as one TOML document: everything but the
/// `[[lights]]` tables (`split`), or the whole file when it cannot be split. toml's tree
/// takes about 26 times the text's size.
pub const MAX_DOCUMENT_BYTES: usize = 256 << 20;

/// How a scene is loaded beyond its file.
#[derive(Debug, Clone, Copy, Default)]
pub struct LoadOptions {
    /// A glTF file rendered by itself: which of its cameras (`--camera`).
    pub camera: Option<u32>,
}

/// Reads, parses and validates a scene file.
pub fn load_scene(path: &Path) -> Result<Scene, SceneError> {
    load_scene_with(path, LoadOptions::default())
}

/// `load_scene` with `opts`. A `.gltf` or `.glb` file is a scene by itself: one mesh, the
/// file, whose film, camera and lights come from it (`asset::direct`).
pub fn load_scene_with(path: &Path, opts: LoadOptions) -> Result<Scene, SceneError> {
    if crate::asset::direct::is_gltf(path) {
        return validate(path, crate::asset::direct::scene_file(path, opts.camera));
    }
    if let Some(k) = opts.camera {
        return Err(SceneError {
            file: path.to_path_buf(),
            field: String::new(),
            value: String::new(),
            reason: format!("--camera {k} picks a camera of a glTF file rendered by itself; this scene file's camera is its [camera] table"),
        });
    }
    load_toml(path)
}

fn load_toml(path: &Path) -> Result<Scene, SceneError> {
    use std::io::Read;
    let fail = |reason: String| SceneError {
        file: path.to_path_buf(),
        field: String::new(),
        value: String::new(),
        reason,
    };
    // Only a regular file: opening a FIFO would block until something writes to it, and
    // a device such as /dev/zero has no end.
    crate::asset::source::regular_size(path)
        .map_err(|e| fail(format!("cannot read the scene file: {e}")))?;
    let mut file =
        std::fs::File::open(path).map_err(|e| fail(format!("cannot read the scene file: {e}")))?;
    // Read in pieces, at most one byte past the limit (the file may grow meanwhile); a
    // NUL byte (never valid in TOML) stops the read at once.
    let mut bytes = Vec::new();
    let mut piece = vec![0u8; 1 << 16];
    loop {
        let n = file
            .read(&mut piece)
            .map_err(|e| fail(format!("cannot read the scene file: {e}")))?;
        if n == 0 {
            break;
        }
        if let Some(k) = piece[..n].iter().position(|&b| b == 0) {
            return Err(fail(format!(
                "the scene file is not TOML text (a NUL byte at byte {})",
                bytes.len() + k
            )));
        }
        bytes.extend_from_slice(&piece[..n]);
        if bytes.len() as u64 > MAX_SCENE_BYTES {
            return Err(fail(format!(
                "scene files are limited to {} MiB",
                MAX_SCENE_BYTES >> 20
            )));
        }
    }
    let text = String::from_utf8(bytes).map_err(|e| {
        fail(format!(
            "the scene file is not UTF-8 text (byte {})",
            e.utf8_error().valid_up_to()
        ))
    })?;
    parse_scene(path, &text)
}

/// Parses and validates scene text; `path` is only used in messages.
pub fn parse_scene(path: &Path, text: &str) -> Result<Scene, SceneError> {
    let document = |text: &str| {
        if text.len() > MAX_DOCUMENT_BYTES {
            return Err(SceneError {
                file: path.to_path_buf(),
                field: String::new(),
                value: String::new(),
                reason: format!(
                    "at most {} MiB of a scene file may be other than plain [[lights]] tables (toml's tree takes about 26 times its text; lights are parsed one by one)",
                    MAX_DOCUMENT_BYTES >> 20
                ),
            });
        }
        toml::from_str::<SceneFile>(text).map_err(|e| toml_error(path, text, 0, e))
    };
    let whole = || document(text);
    let file = match crate::split::split(text) {
        Some(split) if !split.lights.is_empty() => {
            let mut file = document(&split.rest)?;
            if file.lights.is_empty() {
                file.lights.reserve_exact(split.lights.len());
                for (first, table) in split.lights {
                    let one: OneLight =
                        toml::from_str(table).map_err(|e| toml_error(path, table, first - 1, e))?;
                    file.lights.extend(one.lights);
                }
                file
            } else {
                // Lights also written another way (an inline array): keep the file's order.
                whole()?
            }
        }
        _ => whole()?,
    };
    validate(path, file)
}

/// toml's error as one line naming the line of `text` (which starts at line `first + 1`
/// of the file).
fn toml_error(path: &Path, text: &str, first: usize, e: toml::de::Error) -> SceneError {
    // toml's message may span lines: one line here.
    let lines: Vec<&str> = e
        .message()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect();
    let mut reason = lines.join(": ");
    if let Some(span) = e.span() {
        let mut line = text[..span.start.min(text.len())].matches('\n').count() + 1;
        // An unclosed array is reported where the parser gave up, a line late: name the
        // line that opened it.
        if reason.contains("expected `]`") {
            let all: Vec<&str> = text.lines().collect();
            if let Some(k) = (0..line.min(all.len()))
                .rev()
                .find(|&k| all[k].matches('[').count() > all[k].matches(']').count())
            {
                line = k + 1;
            }
        }
        let snippet = crate::error::cut(text.lines().nth(line - 1).unwrap_or("").trim(), 60);
        reason = format!("line {}: {reason} (in `{snippet}`)", line + first);
    }
    SceneError {
        file: path.to_path_buf(),
        field: String::new(),
        value: String::new(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lights_parsed_one_by_one_equal_the_whole_parse() {
        let text = crate::generate::many_lights(300);
        let whole: SceneFile = toml::from_str(&text).unwrap();
        let split = parse_scene(Path::new("x.toml"), &text).unwrap();
        let whole = validate(Path::new("x.toml"), whole).unwrap();
        assert_eq!(split.lights.len(), 300);
        assert_eq!(split.lights, whole.lights);
        assert_eq!(split.primitives.len(), whole.primitives.len());
    }

    #[test]
    fn an_error_in_a_light_names_its_line_in_the_file() {
        let mut text = crate::generate::many_lights(3);
        let line = text.lines().count() + 3; // after a blank line and the header
        text.push_str("\n[[lights]]\nposition = [0, 0]\ncolor = [1, 1, 1]\nintensity = 1\n");
        let Err(e) = parse_scene(Path::new("x.toml"), &text) else {
            panic!("a two-element position was accepted");
        };
        assert!(
            e.reason.starts_with(&format!("line {line}:")),
            "{}",
            e.reason
        );
    }
}
