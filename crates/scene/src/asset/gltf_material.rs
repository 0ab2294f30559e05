//! glTF materials as the scene's: glTF's metallic-roughness BRDF from its factors, the
//! base colour factor as albedo times its texture (sampled by `gbuffer`), the emissive
//! colour as emission times its texture (looked up where a light is sampled and where
//! the camera sees it), and a warning for every part of the model the renderer leaves out.

use super::notes::Notes;
use super::source::{buffer_path, read_capped};
use crate::format::{MaterialFile, F3};
use crate::texture::{texture_image, TextureImage};
use std::collections::HashMap;
use std::path::Path;

/// Where a glTF file's images are read from: its buffers (already read), files beside
/// it (through what is left of the asset cap) and `data:` URIs; each image is decoded
/// once however many materials use it.
pub(super) struct Images<'a> {
    pub buffers: &'a [Vec<u8>],
    pub dir: &'a Path,
    pub budget: u64,
    decoded: HashMap<usize, Result<TextureImage, String>>,
}

impl<'a> Images<'a> {
    pub fn new(buffers: &'a [Vec<u8>], dir: &'a Path, budget: u64) -> Self {
        Images {
            buffers,
            dir,
            budget,
            decoded: HashMap::new(),
        }
    }

    /// `texture`'s image decoded, with its sampler's wrap modes (glTF's default sampler
    /// repeats; its filters are not read: `gbuffer` filters bilinearly, without mipmaps).
    fn texture(&mut self, texture: &gltf::Texture) -> Result<TextureImage, String> {
        let image = texture.source();
        let k = image.index();
        if !self.decoded.contains_key(&k) {
            let r = self
                .bytes(&image)
                .and_then(|b| texture_image(&b))
                .map_err(|e| format!("image {k}: {e}"));
            self.decoded.insert(k, r);
        }
        let mut t = self.decoded[&k].clone()?;
        let sampler = texture.sampler();
        t.wrap = wrap(sampler.wrap_s()) | wrap(sampler.wrap_t()) << 2;
        Ok(t)
    }

    fn bytes(&mut self, image: &gltf::Image) -> Result<Vec<u8>, String> {
        match image.source() {
            gltf::image::Source::View { view, .. } => {
                let buffer = &self.buffers[view.buffer().index()];
                let end = view.offset().saturating_add(view.length());
                buffer
                    .get(view.offset()..end)
                    .map(<[u8]>::to_vec)
                    .ok_or(format!(
                        "buffer view {} ends at byte {end}, past its buffer",
                        view.index()
                    ))
            }
            gltf::image::Source::Uri { uri, .. } => match buffer_path(self.dir, uri)? {
                Some(file) => {
                    let bytes = read_capped(&file, self.budget)?;
                    self.budget -= (bytes.len() as u64).min(self.budget);
                    Ok(bytes)
                }
                None => gltf::buffer::Data::from_source(gltf::buffer::Source::Uri(uri), None)
                    .map(|d| d.0)
                    .map_err(|e| format!("its data URI: {e}")),
            },
        }
    }
}

/// A glTF wrap mode as `TextureInfo::wrap`'s bits for one axis.
fn wrap(mode: gltf::texture::WrappingMode) -> u32 {
    use gltf::texture::WrappingMode::*;
    match mode {
        ClampToEdge => restir_frame::WRAP_CLAMP,
        MirroredRepeat => restir_frame::WRAP_MIRROR,
        Repeat => restir_frame::WRAP_REPEAT,
    }
}

/// `material 3 'name'`, as warnings name it.
fn name_of(m: &gltf::Material) -> String {
    let k = m.index().map_or("default".to_string(), |k| k.to_string());
    format!("material {k} '{}'", m.name().unwrap_or(""))
}

/// A glTF material as the scene's, warning of what it leaves out.
pub(super) fn material(m: &gltf::Material, images: &mut Images, notes: &mut Notes) -> MaterialFile {
    let at = name_of(m);
    let pbr = m.pbr_metallic_roughness();
    let b = pbr.base_color_factor();
    let base = [b[0], b[1], b[2]];
    let image = pbr.base_color_texture().and_then(|t| {
        images
            .texture(&t.texture())
            .map_err(|e| {
                notes.add_material(
                    "baseColorTexture unreadable",
                    &at,
                    &format!("{e}; its factor alone is used"),
                )
            })
            .ok()
    });
    let e = m.emissive_factor();
    let emission_image = m.emissive_texture().and_then(|t| {
        images
            .texture(&t.texture())
            .map_err(|e| {
                notes.add_material(
                    "emissiveTexture unreadable",
                    &at,
                    &format!("{e}; its factor alone is used"),
                )
            })
            .ok()
    });
    let gloss_image = pbr.metallic_roughness_texture().and_then(|t| {
        images
            .texture(&t.texture())
            .map(|mut image| {
                image.wrap |= restir_frame::TEXTURE_LINEAR;
                image
            })
            .map_err(|e| {
                notes.add_material(
                    "metallicRoughnessTexture unreadable",
                    &at,
                    &format!("{e}; its factors alone are used"),
                )
            })
            .ok()
    });
    left_out(m, &at, notes);
    let f3 = |v: [f32; 3]| F3(v.map(|x| x as f64));
    let emissive = e.iter().any(|&x| x != 0.0);
    let masked = m.alpha_mode() == gltf::material::AlphaMode::Mask;
    if masked && emissive {
        notes.add_material(
            "alphaMode Mask on an emitter",
            &at,
            "ignored: the emitter is opaque (lights are sampled over their whole area)",
        );
    }
    MaterialFile {
        albedo: f3(base.map(|x| x.clamp(0.0, 1.0))),
        checker: None,
        texture: None,
        image,
        alpha_cutoff: (masked && !emissive).then(|| m.alpha_cutoff().unwrap_or(0.5) as f64),
        alpha: Some(b[3] as f64),
        roughness: Some(pbr.roughness_factor() as f64),
        metallic: Some(pbr.metallic_factor() as f64),
        emission: emissive.then(|| f3(e)),
        emission_strength: emissive.then(|| m.emissive_strength().unwrap_or(1.0) as f64),
        emission_texture: None,
        emission_image: emission_image.filter(|_| emissive),
        gloss_image,
    }
}

/// Warns of the parts of `m` the renderer does not model.
fn left_out(m: &gltf::Material, at: &str, notes: &mut Notes) {
    if m.normal_texture().is_some() {
        notes.add_material(
            "normalTexture",
            at,
            "ignored: surfaces are shaded with their vertex normals (or their triangles' own)",
        );
    }
    if m.occlusion_texture().is_some() {
        notes.add_material(
            "occlusionTexture",
            at,
            "ignored: the renderer traces its own shadows",
        );
    }
    if m.alpha_mode() == gltf::material::AlphaMode::Blend {
        notes.add_material(
            "alphaMode Blend",
            at,
            "ignored: the surface is opaque (alphaMode MASK is read)",
        );
    }
}
