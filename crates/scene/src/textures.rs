//! The scene's base-colour, emission and metallic-roughness textures: each distinct image
//! its materials use,
//! once, in the texture list and texel quads that the passes sample (`restir_frame::TextureInfo`,
//! `TexelQuad`). A scene file's `texture` is read here; an asset's comes decoded.

use crate::asset::source::read_capped;
use crate::asset::MAX_ASSET_BYTES;
use crate::error::{Ctx, SceneError};
use crate::format::MaterialFile;
use crate::texture::{texture_image, TextureImage};
use restir_frame::{TexelQuad, TextureInfo};
use std::path::Path;
use std::sync::Arc;

/// Most texels of every texture together (256 MiB of RGBA8 on the GPU).
pub const MAX_TEXELS: u64 = 1 << 26;

#[derive(Default)]
pub(crate) struct Textures {
    pub infos: Vec<TextureInfo>,
    texels: Vec<u32>,
    /// Each texture's texels (by address) and wrap: an image two materials share is
    /// stored once.
    seen: Vec<(*const Vec<u32>, u32)>,
    /// Scene-file textures by path, decoded once.
    files: Vec<(String, TextureImage)>,
}

impl Textures {
    /// 1 + the index of material `m`'s base-colour texture in the list (0: it has none),
    /// the texture read and decoded first where the scene file names it.
    pub fn add(&mut self, c: &Ctx, field: &str, m: &MaterialFile) -> Result<u32, SceneError> {
        let field = format!("{field}.texture");
        self.add_image(c, &field, m.image.as_ref(), m.texture.as_deref())
    }

    /// The same for its emission texture (`emission_texture`, glTF's emissiveTexture).
    pub fn add_emission(
        &mut self,
        c: &Ctx,
        field: &str,
        m: &MaterialFile,
    ) -> Result<u32, SceneError> {
        let field = format!("{field}.emission_texture");
        let (image, file) = (m.emission_image.as_ref(), m.emission_texture.as_deref());
        self.add_image(c, &field, image, file)
    }

    /// The same for its glTF metallicRoughnessTexture (linear).
    pub fn add_gloss(&mut self, c: &Ctx, field: &str, m: &MaterialFile) -> Result<u32, SceneError> {
        let field = format!("{field}.metallicRoughnessTexture");
        self.add_image(c, &field, m.gloss_image.as_ref(), None)
    }

    fn add_image(
        &mut self,
        c: &Ctx,
        field: &str,
        image: Option<&TextureImage>,
        file: Option<&str>,
    ) -> Result<u32, SceneError> {
        let image = match (image, file) {
            (Some(image), _) => image.clone(),
            (None, Some(file)) => self.read(c, field, file)?,
            (None, None) => return Ok(0),
        };
        let key = (Arc::as_ptr(&image.texels), image.wrap);
        if let Some(k) = self.seen.iter().position(|s| *s == key) {
            return Ok(k as u32 + 1);
        }
        let total = self.texels.len() as u64 + image.texels.len() as u64;
        if total > MAX_TEXELS {
            return Err(c.err(
                field,
                file.unwrap_or("(from its asset)"),
                &format!("the scene's textures pass {MAX_TEXELS} texels in all"),
            ));
        }
        self.infos.push(TextureInfo {
            offset: self.texels.len() as u32,
            width: image.width,
            height: image.height,
            wrap: image.wrap,
        });
        self.texels.extend_from_slice(&image.texels);
        self.seen.push(key);
        Ok(self.infos.len() as u32)
    }

    /// The scene file's texture `file`, relative to the scene file.
    fn read(&mut self, c: &Ctx, field: &str, file: &str) -> Result<TextureImage, SceneError> {
        if let Some((_, image)) = self.files.iter().find(|(f, _)| f == file) {
            return Ok(image.clone());
        }
        let path = c.file.parent().unwrap_or(Path::new(".")).join(file);
        let image = read_capped(&path, MAX_ASSET_BYTES)
            .and_then(|bytes| texture_image(&bytes))
            .map_err(|reason| c.err(field, file, &reason))?;
        self.files.push((file.to_string(), image.clone()));
        Ok(image)
    }

    /// The linear luminance of texture k's texel nearest `uv` (wrapped as it repeats:
    /// for a textured emitter's power, where nearest is near enough).
    pub fn luminance_at(&self, k: u32, uv: [f32; 2]) -> f32 {
        let t = &self.infos[k as usize];
        let at = |c: f32, n: u32| (((c - c.floor()) * n as f32) as u32).min(n - 1);
        let (x, y) = (at(uv[0], t.width), at(uv[1], t.height));
        texel_luminance(self.texels[(t.offset + y * t.width + x) as usize])
    }

    /// The largest linear luminance of texture k's texels.
    pub fn brightest(&self, k: u32) -> f32 {
        let t = &self.infos[k as usize];
        let (a, n) = (t.offset as usize, (t.width * t.height) as usize);
        self.texels[a..a + n]
            .iter()
            .map(|&c| texel_luminance(c))
            .fold(0.0, f32::max)
    }

    /// The texels, four to a quad (the last padded with zeros).
    pub fn quads(&self) -> Vec<TexelQuad> {
        self.texels
            .chunks(4)
            .map(|q| {
                let mut texels = [0; 4];
                texels[..q.len()].copy_from_slice(q);
                TexelQuad { texels }
            })
            .collect()
    }
}

/// The linear luminance of an sRGB-encoded RGBA8 texel (R in the low byte).
fn texel_luminance(c: u32) -> f32 {
    let linear = |k: u32| {
        let v = ((c >> (8 * k)) & 0xff) as f32 / 255.0;
        match v <= 0.04045 {
            true => v / 12.92,
            false => ((v + 0.055) / 1.055).powf(2.4),
        }
    };
    (0..3)
        .map(|k| linear(k) * restir_frame::LUMINANCE[k as usize])
        .sum()
}
