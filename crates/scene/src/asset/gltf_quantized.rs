//! KHR_mesh_quantization, the default of web-optimised assets (gltfpack's output): vertex
//! attributes in BYTE, UNSIGNED_BYTE, SHORT or UNSIGNED_SHORT as well as FLOAT,
//! normalised (x / 127, 255, 32767 or 65535, the signed ones held at -1: glTF 2.0 section
//! 3.11) or not (the integer's value, which the node's transform scales back). The gltf
//! crate reads positions and normals as FLOAT bytes whatever the accessor says, and does
//! not know the extension, which it refuses where a file requires it.

use gltf::accessor::{DataType, Item, Iter};

/// The extension's name, read where a file uses or requires it.
pub(super) const QUANTIZATION: &str = "KHR_mesh_quantization";

/// The component types a POSITION, NORMAL or TEXCOORD accessor may have, FLOAT first (a
/// POSITION's only one where the file does not use the extension).
pub(super) const ATTRIBUTE_TYPES: [DataType; 5] = [
    DataType::F32,
    DataType::I8,
    DataType::U8,
    DataType::I16,
    DataType::U16,
];

/// The document, validated; a file that requires KHR_mesh_quantization is read when the
/// gltf crate's refusal of that requirement is all its validation found, and otherwise
/// refused for the rest alone.
pub(super) fn parse(bytes: &[u8]) -> gltf::Result<gltf::Gltf> {
    match gltf::Gltf::from_slice(bytes) {
        Err(gltf::Error::Validation(errors)) => {
            let rest: Vec<_> = errors
                .into_iter()
                .filter(|e| !required(&e.0, e.1))
                .collect();
            match rest.is_empty() {
                true => gltf::Gltf::from_slice_without_validation(bytes),
                false => Err(gltf::Error::Validation(rest)),
            }
        }
        parsed => parsed,
    }
}

/// Whether a validation error is the refusal of this extension in `extensionsRequired`.
fn required(path: &gltf::json::Path, e: gltf::json::validation::Error) -> bool {
    let p = path.as_str();
    e == gltf::json::validation::Error::Unsupported
        && p.starts_with("extensionsRequired[")
        && p.ends_with(&format!("= \"{QUANTIZATION}\""))
}

/// Accessor `a`'s elements as floats, integers divided to [0, 1] or [-1, 1] where
/// `normalized` (None: UNSIGNED_INT, or no bytes to read).
pub(super) fn floats<'a, 's, F, const N: usize>(
    a: gltf::Accessor<'a>,
    get: F,
    normalized: bool,
) -> Option<Vec<[f32; N]>>
where
    F: Clone + Fn(gltf::Buffer<'a>) -> Option<&'s [u8]>,
    [f32; N]: Item,
    [i8; N]: Item,
    [u8; N]: Item,
    [i16; N]: Item,
    [u16; N]: Item,
{
    let n = normalized;
    Some(match a.data_type() {
        DataType::F32 => Iter::<[f32; N]>::new(a, get)?.collect(),
        DataType::I8 => Iter::<[i8; N]>::new(a, get)?
            .map(|v| scaled(v, n, 127.0))
            .collect(),
        DataType::U8 => Iter::<[u8; N]>::new(a, get)?
            .map(|v| scaled(v, n, 255.0))
            .collect(),
        DataType::I16 => Iter::<[i16; N]>::new(a, get)?
            .map(|v| scaled(v, n, 32767.0))
            .collect(),
        DataType::U16 => Iter::<[u16; N]>::new(a, get)?
            .map(|v| scaled(v, n, 65535.0))
            .collect(),
        DataType::U32 => return None,
    })
}

/// As the gltf crate normalises (times the reciprocal, then held at -1), so that the
/// texture coordinates it read before are bitwise the same.
fn scaled<T: Into<f32>, const N: usize>(v: [T; N], normalized: bool, max: f32) -> [f32; N] {
    v.map(|x| match normalized {
        true => (x.into() * max.recip()).max(-1.0),
        false => x.into(),
    })
}
