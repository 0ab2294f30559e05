//! The list of pixels that see geometry (`active_pixels`): pass `gbuffer` writes it, each pass
//! after it runs one thread per entry in an indirect dispatch of the list's workgroups
//! (lavapipe runs the masked rest of a pass for a pixel that returns at once: the bunny's
//! sky pixels cost its passes 0.12-0.77 of a pixel that sees geometry, docs/results.md).

use restir_frame::{GBufferEntry, ACTIVE_HEADER, ACTIVE_WORKGROUP};

/// The header of an empty list: no workgroups yet (`gbuffer` adds one every
/// `ACTIVE_WORKGROUP` entries), one in y and z, length 0.
const EMPTY: [u32; ACTIVE_HEADER as usize] = [0, 1, 1, 0];

/// The indirect dispatch's own buffer, a copy of the list's header (the dispatch reads its
/// first three words): a buffer bound as writable storage cannot also hold a dispatch's
/// arguments (wgpu's usage rule).
pub fn args_buffer(device: &wgpu::Device) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("restir.active_pixels.dispatch"),
        size: 16,
        usage: wgpu::BufferUsages::INDIRECT | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

/// After the list is written: its header into the dispatch's buffer.
pub fn copy_args(enc: &mut wgpu::CommandEncoder, list: &wgpu::Buffer, args: &wgpu::Buffer) {
    enc.copy_buffer_to_buffer(list, 0, args, 0, 16);
}

/// Before a `gbuffer` dispatch: an empty list, its entries zero (a thread past the list's
/// end reads 0, no pixel).
pub fn reset(queue: &wgpu::Queue, enc: &mut wgpu::CommandEncoder, list: &wgpu::Buffer) {
    queue.write_buffer(list, 0, bytemuck::cast_slice(&EMPTY));
    enc.clear_buffer(list, 4 * ACTIVE_HEADER as u64, None);
}

/// The list of a G-buffer written from the host (a state uploaded for a pass run alone),
/// in pixel order.
pub fn from_gbuffer(gbuffer: &[GBufferEntry]) -> Vec<u32> {
    let entries: Vec<u32> = (0..gbuffer.len() as u32)
        .filter(|&i| gbuffer[i as usize].hit != 0)
        .map(|i| i + 1)
        .collect();
    let n = entries.len() as u32;
    let mut words = vec![n.div_ceil(ACTIVE_WORKGROUP), 1, 1, n];
    words.extend(entries);
    words.resize(ACTIVE_HEADER as usize + gbuffer.len(), 0);
    words
}
