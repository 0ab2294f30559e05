//! The scene file's TOML shape, as serde reads it; `file` validates it.

use crate::camera::Projection;
use serde::Deserialize;
use std::collections::BTreeMap;

/// Exactly three numbers: TOML arrays of any other length are refused, not cut. Its
/// Debug form, which messages print (`Ctx::err`), is the array as a scene file writes
/// it: `[0.0, 0.0, 10.0]`, never `F3([...])`.
#[derive(Deserialize, Clone, Copy)]
#[serde(try_from = "Vec<f64>", expecting = "an array of three numbers")]
pub(crate) struct F3(pub [f64; 3]);
impl TryFrom<Vec<f64>> for F3 {
    type Error = String;
    fn try_from(v: Vec<f64>) -> Result<Self, String> {
        <[f64; 3]>::try_from(v.as_slice())
            .map(F3)
            .map_err(|_| format!("expected an array of exactly 3 numbers, got {}", v.len()))
    }
}

impl std::fmt::Debug for F3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}

impl From<F3> for [f64; 3] {
    fn from(v: F3) -> Self {
        v.0
    }
}
impl std::ops::Deref for F3 {
    type Target = [f64; 3];
    fn deref(&self) -> &[f64; 3] {
        &self.0
    }
}

/// Exactly three integers (a triangle's vertex indices); Debug prints the array, as F3's.
#[derive(Deserialize, Clone, Copy)]
#[serde(try_from = "Vec<i64>", expecting = "an array of three vertex indices")]
pub(crate) struct I3(pub [i64; 3]);
impl TryFrom<Vec<i64>> for I3 {
    type Error = String;
    fn try_from(v: Vec<i64>) -> Result<Self, String> {
        <[i64; 3]>::try_from(v.as_slice()).map(I3).map_err(|_| {
            format!(
                "expected an array of exactly 3 vertex indices, got {}",
                v.len()
            )
        })
    }
}
impl std::fmt::Debug for I3 {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        self.0.fmt(f)
    }
}
impl std::ops::Deref for I3 {
    type Target = [i64; 3];
    fn deref(&self) -> &[i64; 3] {
        &self.0
    }
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a scene (film, camera, materials, spheres, quads, meshes, lights, animation)"
)]
pub(crate) struct SceneFile {
    pub light_scale: Option<f64>,
    pub animation: Option<AnimationFile>,
    pub film: FilmFile,
    pub camera: CameraFile,
    #[serde(default)]
    pub materials: BTreeMap<String, MaterialFile>,
    #[serde(default)]
    pub spheres: Vec<SphereFile>,
    #[serde(default)]
    pub quads: Vec<QuadFile>,
    #[serde(default)]
    pub meshes: Vec<MeshFile>,
    #[serde(default)]
    pub lights: Vec<LightFile>,
    /// Set for a glTF file rendered by itself (`asset::direct`): its one mesh is the
    /// file, and the film, camera and lights come from the file once it is read.
    #[serde(skip)]
    pub direct: Option<DirectFile>,
}

/// What a glTF file rendered without a scene file asks for beyond the file.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct DirectFile {
    /// Which of the file's cameras (`--camera`); None: the first, else one framed from
    /// the bounds.
    pub camera: Option<u32>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a film table (width, height, exposure)"
)]
pub(crate) struct FilmFile {
    pub width: i64,
    pub height: i64,
    pub exposure: f64,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a camera table (projection, position, look_at, up, view_width or fov_y)"
)]
pub(crate) struct CameraFile {
    pub projection: Projection,
    pub position: F3,
    pub look_at: F3,
    pub up: F3,
    pub view_width: Option<f64>,
    pub fov_y: Option<f64>,
    #[serde(default)]
    pub keys: Vec<CameraKeyFile>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "an animation table (frames, optional shuffle_lights)"
)]
pub(crate) struct AnimationFile {
    pub frames: i64,
    #[serde(default)]
    pub shuffle_lights: bool,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a camera key (frame and any of position, look_at, up, view_width, fov_y)"
)]
pub(crate) struct CameraKeyFile {
    pub frame: i64,
    pub position: Option<F3>,
    pub look_at: Option<F3>,
    pub up: Option<F3>,
    pub view_width: Option<f64>,
    pub fov_y: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a light key (frame and any of position, color, intensity)"
)]
pub(crate) struct LightKeyFile {
    pub frame: i64,
    pub position: Option<F3>,
    pub color: Option<F3>,
    pub intensity: Option<f64>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a material table (albedo, optional checker, texture, alpha_cutoff, alpha, roughness, metallic, emission, emission_strength, emission_texture)"
)]
#[derive(Clone)]
pub(crate) struct MaterialFile {
    pub albedo: F3,
    pub checker: Option<CheckerFile>,
    /// A base-colour texture (PNG or JPEG, relative to the scene file, sRGB) whose colour
    /// multiplies `albedo` on triangles (at their mesh's `uvs`) and parallelograms (at
    /// their own parameters, edge_u then edge_v; row 0 of the image at v = 0).
    pub texture: Option<String>,
    /// Set by `asset` for a texture an asset file holds (glTF's `baseColorTexture`, an
    /// OBJ material's `map_Kd`), decoded; `texture` then names it for messages.
    #[serde(skip)]
    pub image: Option<crate::texture::TextureImage>,
    /// Alpha-masked (glTF's alphaMode MASK): where `alpha` times the texture's alpha is
    /// below this, the surface is a hole, for camera and shadow rays alike.
    pub alpha_cutoff: Option<f64>,
    /// The material's own alpha (default 1), multiplying its texture's.
    pub alpha: Option<f64>,
    /// Glossy where either is given: glTF's metallic-roughness BRDF (a GGX specular lobe
    /// over a diffuse one) with `albedo` as base colour; Lambertian otherwise.
    pub roughness: Option<f64>,
    pub metallic: Option<f64>,
    /// RGB emitted radiance (times `emission_strength`): triangles and quads of this
    /// material are lights.
    pub emission: Option<F3>,
    pub emission_strength: Option<f64>,
    /// An emission texture (PNG or JPEG, relative to the scene file, sRGB) whose colour
    /// multiplies `emission` point by point, at the coordinates `texture` uses.
    pub emission_texture: Option<String>,
    /// Set by `asset` for an emission texture an asset file holds (glTF's
    /// `emissiveTexture`), decoded.
    #[serde(skip)]
    pub emission_image: Option<crate::texture::TextureImage>,
    /// Set by `asset` for a glTF metallicRoughnessTexture (linear, `TEXTURE_LINEAR`):
    /// green multiplies `roughness`, blue `metallic`.
    #[serde(skip)]
    pub gloss_image: Option<crate::texture::TextureImage>,
}

#[derive(Deserialize, Debug, Clone)]
#[serde(deny_unknown_fields, expecting = "a checker table (albedo, size)")]
pub(crate) struct CheckerFile {
    pub albedo: F3,
    pub size: f64,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a sphere table (center, radius, material, optional keys)"
)]
pub(crate) struct SphereFile {
    pub center: F3,
    pub radius: f64,
    pub material: String,
    #[serde(default)]
    pub keys: Vec<ObjectKeyFile>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a quad table (origin, edge_u, edge_v, material, optional keys)"
)]
pub(crate) struct QuadFile {
    pub origin: F3,
    pub edge_u: F3,
    pub edge_v: F3,
    pub material: String,
    #[serde(default)]
    pub keys: Vec<ObjectKeyFile>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a mesh table (positions and triangles, or file with optional scale, rotation, translation; material; optional keys)"
)]
pub(crate) struct MeshFile {
    #[serde(default)]
    pub positions: Vec<F3>,
    #[serde(default)]
    pub triangles: Vec<I3>,
    /// Each position's texture coordinates (u, v), where its material has a `texture`;
    /// set by `asset` from a file's (glTF's TEXCOORD, OBJ's `vt` with v flipped, since
    /// an OBJ's v = 0 is the image's bottom row).
    #[serde(default)]
    pub uvs: Vec<[f64; 2]>,
    /// Each position's vertex normal, for shading (the triangle's own normal still decides
    /// its sides and where shadow rays start); set by `asset` from a file's (glTF's
    /// NORMAL, OBJ's `vn`), moved with the mesh.
    #[serde(default)]
    pub normals: Vec<F3>,
    /// Each position's vertex colour (linear RGB in [0, 1]), multiplying the albedo; set by
    /// `asset` from a file's (glTF's COLOR_0, OBJ's colours after `v`).
    #[serde(default)]
    pub colors: Vec<F3>,
    /// A Wavefront OBJ or glTF 2.0 file (relative to the scene file) whose triangles
    /// replace `positions` and `triangles` (`asset`), placed by `scale`, then `rotation`
    /// (degrees about x, then y, then z), then `translation`.
    pub file: Option<String>,
    pub scale: Option<f64>,
    pub rotation: Option<F3>,
    pub translation: Option<F3>,
    /// Every triangle's material; optional for a glTF file, whose own materials are then
    /// used (`triangle_materials`).
    pub material: Option<String>,
    #[serde(default)]
    pub keys: Vec<ObjectKeyFile>,
    /// Set by `asset` for a glTF file read without `material`: each triangle's material
    /// (one added to the scene per glTF material).
    #[serde(skip)]
    pub triangle_materials: Vec<String>,
}

#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "a light table (position or direction, color, intensity, optional spot, keys and present)"
)]
pub(crate) struct LightFile {
    /// A point or spot light's position; a directional light has `direction` instead.
    pub position: Option<F3>,
    /// Makes it a directional light: the direction its light travels (`directional`).
    pub direction: Option<F3>,
    pub color: F3,
    pub intensity: f64,
    /// Makes it a spot light (`spot`).
    pub spot: Option<SpotFile>,
    #[serde(default)]
    pub keys: Vec<LightKeyFile>,
    /// Inclusive frame ranges [first, last] in which the light exists.
    pub present: Option<Vec<Vec<i64>>>,
}

/// A spot light's cone: the axis it shines along and its angles from it in degrees.
#[derive(Deserialize, Debug, Clone, Copy)]
#[serde(
    deny_unknown_fields,
    expecting = "a spot table (direction, outer_angle, optional inner_angle)"
)]
pub(crate) struct SpotFile {
    pub direction: F3,
    pub outer_angle: f64,
    pub inner_angle: Option<f64>,
}

/// One `[[lights]]` table parsed on its own (`split`).
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields, expecting = "a light table")]
pub(crate) struct OneLight {
    pub lights: Vec<LightFile>,
}

/// A rigid object's pose at a frame: a translation, and a rotation about its centre
/// (degrees about x, then y, then z), both relative to the file's geometry.
#[derive(Deserialize, Debug)]
#[serde(
    deny_unknown_fields,
    expecting = "an object key (frame and any of translation, rotation)"
)]
pub(crate) struct ObjectKeyFile {
    pub frame: i64,
    pub translation: Option<F3>,
    pub rotation: Option<F3>,
}
