//! The scene file's materials: Lambertian albedo, an optional checker or texture, and
//! emission.

use crate::error::{Ctx, SceneError};
use crate::format::SceneFile;
use crate::limits::MAX_COORD;
use crate::textures::Textures;
use glam::Vec3;
use restir_frame::Material;
use std::collections::BTreeMap;

/// Every material of the file (in name order), each name's index, and their textures.
pub(crate) fn materials(
    c: &Ctx,
    f: &SceneFile,
    light_scale: f32,
) -> Result<(Vec<Material>, BTreeMap<String, u32>, Textures), SceneError> {
    let mut materials = Vec::new();
    let mut material_ids = BTreeMap::new();
    let mut textures = Textures::default();
    for (name, m) in &f.materials {
        let field = format!("materials.{name}");
        if m.checker.is_some() && m.texture.is_some() {
            return Err(c.err(
                format!("{field}.texture"),
                m.texture.as_deref().unwrap_or(""),
                "give a material a checker or a texture, not both",
            ));
        }
        let texture = textures.add(c, &field, m)?;
        let albedo = c.albedo(&format!("{field}.albedo"), m.albedo)?;
        let (albedo2, checker_size) = match &m.checker {
            Some(ch) => (
                c.albedo(&format!("{field}.checker.albedo"), ch.albedo)?,
                c.positive(&format!("{field}.checker.size"), ch.size, MAX_COORD)?,
            ),
            None => (albedo, 0.0),
        };
        let emission = match m.emission {
            Some(e) => {
                let colour = c.vec3(&format!("{field}.emission"), e, 1e30)?;
                if colour.min_element() < 0.0 {
                    return Err(c.err(
                        format!("{field}.emission"),
                        e.0.map(|x| x as f32),
                        "must not be negative",
                    ));
                }
                let strength = match m.emission_strength {
                    Some(k) => c.finite(&format!("{field}.emission_strength"), k, 1e30)?,
                    None => 1.0,
                };
                if strength < 0.0 {
                    return Err(c.err(
                        format!("{field}.emission_strength"),
                        strength,
                        "must not be negative",
                    ));
                }
                let rgb = colour * strength * light_scale;
                if !rgb.is_finite() {
                    return Err(c.err(
                        format!("{field}.emission_strength"),
                        strength,
                        "emission * emission_strength * light_scale overflows f32",
                    ));
                }
                rgb
            }
            None if m.emission_strength.is_some() => {
                return Err(c.err(
                    format!("{field}.emission_strength"),
                    m.emission_strength.unwrap_or(0.0),
                    "needs an emission colour",
                ));
            }
            None => Vec3::ZERO,
        };
        material_ids.insert(name.clone(), materials.len() as u32);
        materials.push(Material {
            albedo,
            checker_size,
            albedo2,
            texture,
            emission: emission.into(),
            pad1: 0,
        });
    }
    Ok((materials, material_ids, textures))
}
