//! The scene's base-colour textures: each distinct image its materials use, once, in
//! the texture list and texel quads that `gbuffer` samples (`restir_frame::TextureInfo`,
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
    /// 1 + the index of material `m`'s texture in the list (0: it has none), the texture
    /// read and decoded first where the scene file names it.
    pub fn add(&mut self, c: &Ctx, field: &str, m: &MaterialFile) -> Result<u32, SceneError> {
        let image = match (&m.image, &m.texture) {
            (Some(image), _) => image.clone(),
            (None, Some(file)) => self.read(c, &format!("{field}.texture"), file)?,
            (None, None) => return Ok(0),
        };
        let key = (Arc::as_ptr(&image.texels), image.wrap);
        if let Some(k) = self.seen.iter().position(|s| *s == key) {
            return Ok(k as u32 + 1);
        }
        let total = self.texels.len() as u64 + image.texels.len() as u64;
        if total > MAX_TEXELS {
            return Err(c.err(
                format!("{field}.texture"),
                m.texture.as_deref().unwrap_or("(from its asset)"),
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
