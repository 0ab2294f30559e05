//! glTF 1.0 recognised, to be refused as such: the gltf crate reads glTF 2.0 only, and
//! on a 1.0 file it gave serde's complaint about the first dictionary it met ("invalid
//! type: map, expected a sequence") or a binary header it could not read. A file is 1.0
//! where its `asset.version` says so, where its binary header has version 1, or where it
//! fails to read as 2.0 and its top level has 1.0's form: dictionaries of objects by id
//! where 2.0 has arrays, and `scene` an id string where 2.0 has an index.

use serde::de::{Deserializer, IgnoredAny, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;

const NOT_SUPPORTED: &str = "glTF 1.0 is not supported (glTF 2.0 only)";

/// The refusal of a file whose `asset.version` is below 2 (read as 2.0 regardless).
pub(super) fn declared(version: &str) -> Option<String> {
    let major = version.split('.').next()?.trim().parse::<u32>().ok()?;
    (major < 2).then(|| {
        format!(
            "{NOT_SUPPORTED}: its asset.version is \"{}\"",
            crate::error::cut(version, 20)
        )
    })
}

/// The refusal of `bytes`, which the gltf crate could not read, where they are glTF 1.0.
pub(super) fn older(bytes: &[u8]) -> Option<String> {
    if bytes.starts_with(b"glTF") {
        let version = u32::from_le_bytes(bytes.get(4..8)?.try_into().ok()?);
        return (version == 1).then(|| format!("{NOT_SUPPORTED}: a binary glTF of version 1"));
    }
    let head: Head = gltf::json::deserialize::from_slice(bytes).ok()?;
    if let Some(Kind::Str(v)) = head.asset.map(|a| a.version) {
        if let Some(why) = declared(&v) {
            return Some(why);
        }
    }
    let tables = [
        ("accessors", &head.accessors),
        ("bufferViews", &head.buffer_views),
        ("buffers", &head.buffers),
        ("materials", &head.materials),
        ("meshes", &head.meshes),
        ("nodes", &head.nodes),
        ("scenes", &head.scenes),
    ];
    if let Some((name, _)) = tables.iter().find(|(_, k)| matches!(k, Kind::Map)) {
        return Some(format!(
            "{NOT_SUPPORTED}: its `{name}` is a dictionary, as in glTF 1.0 (2.0 has an array)"
        ));
    }
    matches!(head.scene, Kind::Str(_)).then(|| {
        format!("{NOT_SUPPORTED}: its `scene` is an id string, as in glTF 1.0 (2.0 has an index)")
    })
}

/// What of a glTF file's top level tells 1.0 from 2.0; everything else is skipped.
#[derive(Deserialize)]
struct Head {
    #[serde(default)]
    asset: Option<AssetHead>,
    #[serde(default)]
    scene: Kind,
    #[serde(default)]
    accessors: Kind,
    #[serde(default, rename = "bufferViews")]
    buffer_views: Kind,
    #[serde(default)]
    buffers: Kind,
    #[serde(default)]
    materials: Kind,
    #[serde(default)]
    meshes: Kind,
    #[serde(default)]
    nodes: Kind,
    #[serde(default)]
    scenes: Kind,
}

#[derive(Deserialize)]
struct AssetHead {
    #[serde(default)]
    version: Kind,
}

/// The shape of a JSON value, read without keeping it (a string is kept: the version, or
/// 1.0's scene id).
#[derive(Default)]
enum Kind {
    #[default]
    Absent,
    Map,
    Seq,
    Str(String),
    Other,
}

impl<'de> Deserialize<'de> for Kind {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Kind, D::Error> {
        d.deserialize_any(Shape)
    }
}

struct Shape;

impl<'de> Visitor<'de> for Shape {
    type Value = Kind;
    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("a JSON value")
    }
    fn visit_map<A: MapAccess<'de>>(self, mut m: A) -> Result<Kind, A::Error> {
        while m.next_entry::<IgnoredAny, IgnoredAny>()?.is_some() {}
        Ok(Kind::Map)
    }
    fn visit_seq<A: SeqAccess<'de>>(self, mut s: A) -> Result<Kind, A::Error> {
        while s.next_element::<IgnoredAny>()?.is_some() {}
        Ok(Kind::Seq)
    }
    fn visit_str<E>(self, v: &str) -> Result<Kind, E> {
        Ok(Kind::Str(crate::error::cut(v, 40)))
    }
    fn visit_bool<E>(self, _: bool) -> Result<Kind, E> {
        Ok(Kind::Other)
    }
    fn visit_i64<E>(self, _: i64) -> Result<Kind, E> {
        Ok(Kind::Other)
    }
    fn visit_u64<E>(self, _: u64) -> Result<Kind, E> {
        Ok(Kind::Other)
    }
    fn visit_f64<E>(self, _: f64) -> Result<Kind, E> {
        Ok(Kind::Other)
    }
    fn visit_unit<E>(self) -> Result<Kind, E> {
        Ok(Kind::Other)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gltf_1_is_told_from_2_by_its_version_header_and_form() {
        assert!(declared("1.0").is_some() && declared("1.0.1").is_some());
        assert!(declared("2.0").is_none() && declared("x").is_none());
        let v1 = br#"{"asset": {"version": "1.0"}, "nodes": []}"#;
        assert!(older(v1).unwrap().contains("asset.version is \"1.0\""));
        let dict = br#"{"nodes": {"node_1": {"meshes": ["mesh_1"]}}}"#;
        assert!(older(dict).unwrap().contains("`nodes` is a dictionary"));
        let id = br#"{"scene": "defaultScene", "scenes": []}"#;
        assert!(older(id).unwrap().contains("`scene` is an id string"));
        let glb1 = [b"glTF".as_slice(), &1u32.to_le_bytes(), &[0; 12]].concat();
        assert!(older(&glb1).unwrap().contains("version 1"));
        let glb2 = [b"glTF".as_slice(), &2u32.to_le_bytes(), &[0; 12]].concat();
        assert!(older(&glb2).is_none());
        let v2 = br#"{"asset": {"version": "2.0"}, "nodes": [], "scene": 0}"#;
        assert!(older(v2).is_none() && older(b"not json").is_none());
    }
}
