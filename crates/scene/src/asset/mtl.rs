//! An OBJ file's `mtllib` materials as the scene's Lambertian ones: `Kd` as albedo times
//! its texture (`map_Kd`, sampled), `Ke` as emission times its texture (`map_Ke`,
//! looked up per point). A library that cannot be read is warned of and its materials
//! left out; it and its textures are read only as regular files, through the asset cap.

use super::notes::Notes;
use super::source::read_capped;
use crate::format::{MaterialFile, F3};
use crate::texture::{texture_image, TextureImage};
use std::cell::{Cell, RefCell};
use std::path::Path;

/// The albedo of a material without `Kd`: MTL gives no default, and 0.8 is what common
/// importers (Blender's, tinyobjloader's viewer) take.
const DEFAULT_KD: [f32; 3] = [0.8; 3];

/// What reading an OBJ's materials shares: the OBJ's folder (libraries and textures are
/// relative to it), its warnings and what is left of the asset cap.
pub(super) struct Mtl<'a> {
    pub dir: &'a Path,
    pub notes: RefCell<Notes>,
    pub budget: Cell<u64>,
}

impl Mtl<'_> {
    /// tobj's loader for one `mtllib`: the library read, or a warning and none.
    pub fn load(&self, name: &Path) -> tobj::MTLLoadResult {
        let path = self.dir.join(name);
        let r = read_capped(&path, self.budget.get()).and_then(|bytes| {
            self.budget
                .set(self.budget.get() - (bytes.len() as u64).min(self.budget.get()));
            tobj::load_mtl_buf(&mut &bytes[..]).map_err(|e| format!("not a readable MTL file: {e}"))
        });
        r.map_err(|e| {
            self.notes.borrow_mut().add(
                "mtllib unreadable",
                format!("mtllib {}", name.display()),
                &format!("{e}: its materials are not used"),
            );
            tobj::LoadError::OpenFileFailed
        })
    }

    /// The texture file `map` names (its options, as in `-bm 1 file.png`, come before
    /// the file's name), read as `how`; one that cannot be read is warned of as
    /// `feature` and left out.
    fn read_map<T>(
        &self,
        map: &str,
        feature: &str,
        at: &str,
        how: impl Fn(&[u8]) -> Result<T, String>,
    ) -> Option<T> {
        let file = map.split_whitespace().last().unwrap_or("");
        let path = self.dir.join(file);
        let r = read_capped(&path, self.budget.get()).and_then(|b| {
            self.budget
                .set(self.budget.get() - (b.len() as u64).min(self.budget.get()));
            how(&b)
        });
        r.map_err(|e| {
            let feature = format!("{feature} unreadable");
            self.notes.borrow_mut().add_material(
                &feature,
                at,
                &format!("{e}; its colour alone is used"),
            );
        })
        .ok()
    }

    /// One MTL material as the scene's, warning of what it leaves out.
    pub fn material(&self, m: &tobj::Material, k: usize) -> MaterialFile {
        let at = format!("material {k} '{}'", m.name);
        let kd = m.diffuse.unwrap_or(DEFAULT_KD);
        let image: Option<TextureImage> = m
            .diffuse_texture
            .as_ref()
            .and_then(|map| self.read_map(map, "map_Kd", &at, texture_image));
        let ke = m.emissive.unwrap_or([0.0; 3]);
        let emission_image: Option<TextureImage> = m
            .unknown_param
            .get("map_Ke")
            .and_then(|map| self.read_map(map, "map_Ke", &at, texture_image));
        self.left_out(m, &at);
        let f3 = |v: [f32; 3]| F3(v.map(|x| x as f64));
        let emissive = ke.iter().any(|&x| x != 0.0);
        MaterialFile {
            albedo: f3(kd.map(|x| {
                if x.is_finite() {
                    x.clamp(0.0, 1.0)
                } else {
                    0.0
                }
            })),
            checker: None,
            texture: None,
            image,
            alpha_cutoff: None,
            alpha: None,
            roughness: None,
            metallic: None,
            emission: emissive.then(|| f3(ke)),
            emission_strength: None,
            emission_texture: None,
            emission_image: emission_image.filter(|_| emissive),
            gloss_image: None,
        }
    }

    fn left_out(&self, m: &tobj::Material, at: &str) {
        let mut notes = self.notes.borrow_mut();
        if m.specular.is_some_and(|s| s.iter().any(|&x| x > 0.0)) || m.specular_texture.is_some() {
            notes.add_material(
                "Ks (specular)",
                at,
                "ignored: OBJ materials are Lambertian (diffuse)",
            );
        }
        if m.dissolve.is_some_and(|d| d < 1.0) || m.dissolve_texture.is_some() {
            notes.add_material("d (dissolve)", at, "ignored: every surface is opaque");
        }
        if m.normal_texture.is_some() || m.unknown_param.contains_key("norm") {
            notes.add_material(
                "bump and normal maps",
                at,
                "ignored: surfaces are shaded with their triangles' own normals",
            );
        }
    }
}

/// How many distinct texture files the materials name.
pub(super) fn textures(materials: &[tobj::Material]) -> usize {
    let mut names: Vec<&String> = materials
        .iter()
        .flat_map(|m| {
            [
                m.diffuse_texture.as_ref(),
                m.unknown_param.get("map_Ke"),
                m.specular_texture.as_ref(),
                m.normal_texture.as_ref(),
                m.dissolve_texture.as_ref(),
            ]
        })
        .flatten()
        .collect();
    names.sort();
    names.dedup();
    names.len()
}
