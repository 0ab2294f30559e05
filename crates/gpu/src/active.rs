//! The list of pixels that see geometry (`active_pixels`): pass `gbuffer` writes it, each pass
//! after it runs one thread per entry in an indirect dispatch of the list's workgroups
//! (lavapipe runs the masked rest of a pass for a pixel that returns at once: the bunny's
//! sky pixels cost its passes 0.12-0.77 of a pixel that sees geometry, docs/results.md).

use restir_frame::{GBufferEntry, ACTIVE_HEADER, ACTIVE_ROW, ACTIVE_WORKGROUP};

/// The header of an empty list: no workgroups yet (`gbuffer` adds one every
/// `ACTIVE_WORKGROUP` entries, in rows of `ACTIVE_ROW`), one row, one in z, length 0.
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
    let mut words = header(n).to_vec();
    words.extend(entries);
    words.resize(ACTIVE_HEADER as usize + gbuffer.len(), 0);
    words
}

/// The header `gbuffer` leaves for a list of `n` entries: workgroups in rows of
/// `ACTIVE_ROW` (x, y; one in z) and the length.
pub fn header(n: u32) -> [u32; ACTIVE_HEADER as usize] {
    let groups = n.div_ceil(ACTIVE_WORKGROUP);
    [
        groups.min(ACTIVE_ROW),
        groups.div_ceil(ACTIVE_ROW).max(1),
        1,
        n,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `gbuffer`'s maxima (`list_active`) give `header`, whose dispatch covers every entry
    /// within the per-dimension limit, for lists from empty to 4K's 8.3M entries (130,000
    /// workgroups, two rows). Lavapipe never takes a second row: its 128 MiB storage
    /// bindings hold G-buffers of at most 2.1M pixels, 32,768 workgroups.
    #[test]
    fn the_dispatch_covers_the_list_in_rows() {
        for n in [0u32, 1, 63, 64, 65, 64 * 65535, 64 * 65535 + 1, 3840 * 2160] {
            let mut shader = EMPTY;
            for k in 0..n.div_ceil(ACTIVE_WORKGROUP) {
                shader[0] = shader[0].max((k + 1).min(ACTIVE_ROW));
                shader[1] = shader[1].max(k / ACTIVE_ROW + 1);
            }
            shader[3] = n;
            let h = header(n);
            assert_eq!(h, shader, "{n} entries");
            let threads = h[0] as u64 * h[1] as u64 * ACTIVE_WORKGROUP as u64;
            assert!(threads >= n as u64, "{n} entries, {threads} threads");
            assert!(h[0] <= ACTIVE_ROW && h[1] <= ACTIVE_ROW, "{h:?}");
        }
    }
}
