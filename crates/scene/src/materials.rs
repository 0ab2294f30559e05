//! The scene file's materials: Lambertian albedo or glTF's metallic-roughness BRDF, an
//! optional checker or texture, and emission.

use crate::error::{Ctx, SceneError};
use crate::format::{MaterialFile, SceneFile};
use crate::limits::MAX_COORD;
use crate::textures::Textures;
use glam::Vec3;
use restir_frame::Material;
use std::collections::BTreeMap;

/// `Material::alpha_cutoff` of `m`: 0 (opaque) without `alpha_cutoff`; else the cutoff
/// over the material's own alpha, the threshold on its texture's (2 where its alpha is 0:
/// never a surface).
fn alpha_cutoff(c: &Ctx, field: &str, m: &MaterialFile) -> Result<f32, SceneError> {
    let alpha = m.alpha.unwrap_or(1.0);
    if !(0.0..=1.0).contains(&alpha) {
        return Err(c.err(format!("{field}.alpha"), alpha, "must lie in [0, 1]"));
    }
    let Some(cutoff) = m.alpha_cutoff else {
        return Ok(0.0);
    };
    if !(0.0..=1.0).contains(&cutoff) {
        return Err(c.err(
            format!("{field}.alpha_cutoff"),
            cutoff,
            "must lie in [0, 1]",
        ));
    }
    if cutoff == 0.0 {
        // glTF's cutoff 0: every alpha reaches it.
        return Ok(0.0);
    }
    if m.emission.is_some() {
        return Err(c.err(
            format!("{field}.alpha_cutoff"),
            cutoff,
            "an emissive material cannot be alpha-masked (lights are sampled over their whole area)",
        ));
    }
    Ok(if alpha > 0.0 {
        (cutoff / alpha).min(2.0) as f32
    } else {
        2.0
    })
}

/// `Material::{roughness, metallic}` of `m`: (0, 0), Lambertian, without either; else
/// glTF's BRDF (roughness default 1, metallic 0), roughness at least `MIN_ROUGHNESS`.
fn gloss(c: &Ctx, field: &str, m: &MaterialFile) -> Result<(f32, f32), SceneError> {
    if m.roughness.is_none() && m.metallic.is_none() {
        return Ok((0.0, 0.0));
    }
    let unit = |name: &str, v: Option<f64>, default: f64| {
        let v = v.unwrap_or(default);
        match (0.0..=1.0).contains(&v) {
            true => Ok(v as f32),
            false => Err(c.err(format!("{field}.{name}"), v, "must lie in [0, 1]")),
        }
    };
    let roughness = unit("roughness", m.roughness, 1.0)?;
    let metallic = unit("metallic", m.metallic, 0.0)?;
    Ok((roughness.max(restir_frame::MIN_ROUGHNESS), metallic))
}

/// `Material::emission` of `m`: its colour times its strength and the scene's
/// `light_scale` (zero without `emission`).
fn emission(c: &Ctx, field: &str, m: &MaterialFile, light_scale: f32) -> Result<Vec3, SceneError> {
    match m.emission {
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
            Ok(rgb)
        }
        None if m.emission_strength.is_some() => Err(c.err(
            format!("{field}.emission_strength"),
            m.emission_strength.unwrap_or(0.0),
            "needs an emission colour",
        )),
        None => Ok(Vec3::ZERO),
    }
}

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
        let emission_texture = textures.add_emission(c, &field, m)?;
        let gloss_texture = textures.add_gloss(c, &field, m)?;
        if emission_texture != 0 && m.emission.is_none() {
            return Err(c.err(
                format!("{field}.emission_texture"),
                m.emission_texture.as_deref().unwrap_or("(from its asset)"),
                "needs an emission colour (which the texture multiplies)",
            ));
        }
        let alpha_cutoff = alpha_cutoff(c, &field, m)?;
        let (roughness, metallic) = gloss(c, &field, m)?;
        let albedo = c.albedo(&format!("{field}.albedo"), m.albedo)?;
        let (albedo2, checker_size) = match &m.checker {
            Some(ch) => (
                c.albedo(&format!("{field}.checker.albedo"), ch.albedo)?,
                c.positive(&format!("{field}.checker.size"), ch.size, MAX_COORD)?,
            ),
            None => (albedo, 0.0),
        };
        let emission = emission(c, &field, m, light_scale)?;
        material_ids.insert(name.clone(), materials.len() as u32);
        materials.push(Material {
            albedo,
            checker_size,
            albedo2,
            texture,
            emission: emission.into(),
            alpha_cutoff,
            roughness,
            metallic,
            emission_texture,
            gloss_texture,
        });
    }
    Ok((materials, material_ids, textures))
}
