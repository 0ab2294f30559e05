//! What a glTF file places besides triangles: its cameras and its KHR_lights_punctual
//! lights, each moved by its node's world transform, and the warnings for the parts of
//! the document (animations, skins, extensions) that are not read.

use super::notes::Notes;
use glam::{DMat4, Mat4, Vec3};

/// A camera as a node of the file places it.
#[derive(Debug, Clone)]
pub(crate) struct FileCamera {
    /// `camera 0 'name' (node 81)`.
    pub name: String,
    /// Its index in the file's `cameras` and its node's: the order `--camera` counts in.
    pub index: usize,
    pub node: usize,
    pub projection: FileProjection,
    /// The node's world transform: the camera looks down its -z with +y up.
    pub world: DMat4,
}

#[derive(Debug, Clone, Copy)]
pub(crate) enum FileProjection {
    /// Vertical field of view (radians) and the file's aspect ratio, if it gives one.
    Perspective { yfov: f32, aspect: Option<f32> },
    /// Half the view's width and height.
    Orthographic { xmag: f32, ymag: f32 },
}

/// A point light as a node of the file places it.
#[derive(Debug, Clone)]
pub(crate) struct FileLight {
    /// `light 0 'name' (node 3)`.
    pub name: String,
    pub position: Vec3,
    pub color: [f32; 3],
    /// A directional light's direction (its node's -z; `position` is then unused).
    pub direction: Option<crate::format::F3>,
    /// In candela (KHR_lights_punctual's unit for point and spot lights), a directional
    /// light's in lux.
    pub intensity: f32,
    /// A spot light's cone: its node's -z axis and KHR_lights_punctual's angles.
    pub spot: Option<crate::format::SpotFile>,
}

/// The camera `node` holds, placed by `m`, if any.
pub(super) fn camera(node: &gltf::Node, m: Mat4) -> Option<FileCamera> {
    let cam = node.camera()?;
    let projection = match cam.projection() {
        gltf::camera::Projection::Perspective(p) => FileProjection::Perspective {
            yfov: p.yfov(),
            aspect: p.aspect_ratio(),
        },
        gltf::camera::Projection::Orthographic(o) => FileProjection::Orthographic {
            xmag: o.xmag(),
            ymag: o.ymag(),
        },
    };
    Some(FileCamera {
        name: format!(
            "camera {} '{}' (node {})",
            cam.index(),
            cam.name().unwrap_or(""),
            node.index()
        ),
        index: cam.index(),
        node: node.index(),
        projection,
        world: m.as_dmat4(),
    })
}

/// The light `node` holds (point, spot or directional), placed by `m`, added to
/// `lights`. Returns whether the node holds a light.
pub(super) fn light(
    node: &gltf::Node,
    m: Mat4,
    lights: &mut Vec<FileLight>,
    notes: &mut Notes,
) -> bool {
    use gltf::khr_lights_punctual::Kind;
    let Some(l) = node.light() else { return false };
    let name = format!(
        "light {} '{}' (node {})",
        l.index(),
        l.name().unwrap_or(""),
        node.index()
    );
    let spot = match l.kind() {
        Kind::Point => None,
        Kind::Spot {
            inner_cone_angle,
            outer_cone_angle,
        } => {
            let axis = m.transform_vector3(Vec3::NEG_Z).as_dvec3();
            Some(crate::format::SpotFile {
                direction: crate::format::F3(axis.to_array()),
                outer_angle: (outer_cone_angle as f64).to_degrees(),
                inner_angle: Some((inner_cone_angle as f64).to_degrees()),
            })
        }
        Kind::Directional => None,
    };
    // KHR_lights_punctual: a spot or directional light shines along its node's -z.
    let direction = matches!(l.kind(), Kind::Directional)
        .then(|| crate::format::F3(m.transform_vector3(Vec3::NEG_Z).as_dvec3().to_array()));
    if l.range().is_some() {
        notes.add(
            "light range",
            &name,
            "ignored: point lights fall off as 1/d^2 without a cut-off",
        );
    }
    lights.push(FileLight {
        name,
        position: m.transform_point3(Vec3::ZERO),
        direction,
        color: l.color(),
        intensity: l.intensity(),
        spot,
    });
    true
}

/// Extensions whose content is read.
const READ_EXTENSIONS: [&str; 4] = [
    super::gltf_quantized::QUANTIZATION,
    "KHR_materials_emissive_strength",
    "KHR_lights_punctual",
    "KHR_texture_transform",
];

/// Warns of the document's animations, skins and the extensions it uses but are not read.
pub(super) fn document_notes(doc: &gltf::Document, notes: &mut Notes) {
    for a in doc.animations() {
        notes.add(
            "animations",
            format!("animation {} '{}'", a.index(), a.name().unwrap_or("")),
            "ignored: the file renders in its rest pose",
        );
    }
    for s in doc.skins() {
        notes.add(
            "skins",
            format!("skin {} '{}'", s.index(), s.name().unwrap_or("")),
            "ignored: skinned meshes render in their bind pose",
        );
    }
    for e in doc.extensions_used() {
        if !READ_EXTENSIONS.contains(&e) {
            notes.add(
                &format!("extension {e}"),
                "extensionsUsed",
                "not read: what it adds is left out",
            );
        }
    }
}
