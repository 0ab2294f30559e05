//! `rgba32uint` textures of [`Access::Texels`](restir_frame::resources::Access::Texels)
//! rows: created, written from the host and, for the G-buffers, copied from the buffer the
//! `gbuffer` pass writes.

use crate::GpuContext;
use restir_frame::resources::TEXEL_ROW;

/// Bytes of a texture row.
const ROW: usize = 16 * TEXEL_ROW as usize;

/// A texture of `rows` rows of [`TEXEL_ROW`] texels.
pub fn texture(device: &wgpu::Device, label: &str, rows: u64) -> wgpu::Texture {
    device.create_texture(&wgpu::TextureDescriptor {
        label: Some(label),
        size: wgpu::Extent3d {
            width: TEXEL_ROW as u32,
            height: rows as u32,
            depth_or_array_layers: 1,
        },
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::Rgba32Uint,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    })
}

/// Where a copy of `bytes` (whole texels) lands in the first rows of a texture: its whole
/// rows, then what is left of the last one, as (first row, byte offset, width, height).
fn pieces(bytes: usize) -> [(usize, usize, usize, usize); 2] {
    let full = bytes / ROW;
    [
        (0, 0, TEXEL_ROW as usize, full),
        (full, full * ROW, (bytes - full * ROW) / 16, 1),
    ]
}

fn at(t: &wgpu::Texture, row: usize) -> wgpu::TexelCopyTextureInfo<'_> {
    wgpu::TexelCopyTextureInfo {
        origin: wgpu::Origin3d {
            x: 0,
            y: row as u32,
            z: 0,
        },
        ..t.as_image_copy()
    }
}

fn extent(width: usize, height: usize) -> wgpu::Extent3d {
    wgpu::Extent3d {
        width: width as u32,
        height: height as u32,
        depth_or_array_layers: 1,
    }
}

fn layout(offset: usize) -> wgpu::TexelCopyBufferLayout {
    wgpu::TexelCopyBufferLayout {
        offset: offset as u64,
        bytes_per_row: Some(ROW as u32),
        rows_per_image: None,
    }
}

/// Writes `data` (whole texels) into the first rows of texture `t`, without copying it.
pub fn write(ctx: &GpuContext, t: &wgpu::Texture, data: &[u8]) {
    for (row, offset, width, height) in pieces(data.len()) {
        if width * height > 0 {
            let end = offset + ROW * (height - 1) + 16 * width;
            ctx.queue.write_texture(
                at(t, row),
                &data[offset..end],
                layout(0),
                extent(width, height),
            );
        }
    }
}

/// Records a copy of the first `bytes` of buffer `b` (whole texels) into texture `t`.
pub fn copy(enc: &mut wgpu::CommandEncoder, b: &wgpu::Buffer, t: &wgpu::Texture, bytes: u64) {
    for (row, offset, width, height) in pieces(bytes as usize) {
        if width * height > 0 {
            enc.copy_buffer_to_texture(
                wgpu::TexelCopyBufferInfo {
                    buffer: b,
                    layout: layout(offset),
                },
                at(t, row),
                extent(width, height),
            );
        }
    }
}
