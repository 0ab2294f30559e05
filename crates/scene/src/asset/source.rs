//! Reading the bytes of a scene file, an asset file or a glTF buffer: only regular files
//! (a FIFO would block the read forever, a device such as `/dev/zero` never ends), their
//! size checked from their metadata before they are opened and again while they are read.

use super::MAX_ASSET_BYTES;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The size of `path` if it is a regular file (links are followed); else why not:
/// what it is, or why it cannot be looked at.
pub(crate) fn regular_size(path: &Path) -> Result<u64, String> {
    use std::os::unix::fs::FileTypeExt;
    let meta = std::fs::metadata(path).map_err(|e| e.to_string())?;
    let t = meta.file_type();
    if t.is_file() {
        return Ok(meta.len());
    }
    let kind = if t.is_dir() {
        "a directory"
    } else if t.is_fifo() {
        "a FIFO"
    } else if t.is_char_device() {
        "a character device"
    } else if t.is_block_device() {
        "a block device"
    } else if t.is_socket() {
        "a socket"
    } else {
        "not a file"
    };
    Err(format!("not a regular file ({kind})"))
}

/// `regular_size`, its error naming the path.
pub(crate) fn regular_file(path: &Path) -> Result<u64, String> {
    regular_size(path).map_err(|e| format!("cannot read {}: {e}", path.display()))
}

/// The bytes of the regular file `path`, refused past `cap` bytes (what is left of the
/// asset cap): from its metadata before it is opened, and while it is read (it may grow
/// meanwhile).
pub(crate) fn read_capped(path: &Path, cap: u64) -> Result<Vec<u8>, String> {
    let too_big = |n: u64| {
        format!(
            "{}: {n} bytes; at most {MAX_ASSET_BYTES} ({} MiB, buffers included)",
            path.display(),
            MAX_ASSET_BYTES >> 20
        )
    };
    let size = regular_file(path)?;
    if size > cap {
        return Err(too_big(size));
    }
    let file =
        std::fs::File::open(path).map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(cap + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {}: {e}", path.display()))?;
    if bytes.len() as u64 > cap {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// The file a glTF buffer's `uri` names, beside the glTF file in `dir` (as the gltf crate
/// resolves it: `file:` and `file://` give a path, anything else with a `:` is a scheme
/// not read, and a relative reference is percent-decoded); None for a `data:` URI.
pub(crate) fn buffer_path(dir: &Path, uri: &str) -> Result<Option<PathBuf>, String> {
    if uri.starts_with("data:") {
        return Ok(None);
    }
    if let Some(rest) = uri.strip_prefix("file://").or(uri.strip_prefix("file:")) {
        return Ok(Some(PathBuf::from(rest)));
    }
    if uri.contains(':') {
        return Err(format!(
            "uri `{}`: an unsupported scheme",
            crate::error::cut(uri, 40)
        ));
    }
    Ok(Some(dir.join(percent_decoded(uri))))
}

/// `%XX` escapes replaced by their bytes (a malformed escape is kept as it is).
fn percent_decoded(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |k: usize| b.get(k).and_then(|&c| (c as char).to_digit(16));
        match (b[i], hex(i + 1), hex(i + 2)) {
            (b'%', Some(h), Some(l)) => {
                out.push((h * 16 + l) as u8);
                i += 3;
            }
            (c, _, _) => {
                out.push(c);
                i += 1;
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}
