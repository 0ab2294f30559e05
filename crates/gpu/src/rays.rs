//! The passes' ray counts (`ray_counts`, to which each WGSL thread adds the rays it traced
//! as it ends, `count_rays` in traversal.wgsl): cleared before a submission, copied out
//! after it and summed per pass, report.json's rays per pixel.

use restir_frame::{Dispatch, Pass, RAY_COUNT_SPREAD};

/// Bytes of the counters: `RAY_COUNT_SPREAD` lines of 16 words for each pass, the first
/// word of each the count.
pub const BYTES: u64 = (Pass::ALL.len() as u32 * RAY_COUNT_SPREAD * 64) as u64;

pub struct RayCounts {
    pub readback: wgpu::Buffer,
}

impl RayCounts {
    pub fn new(device: &wgpu::Device) -> RayCounts {
        RayCounts {
            readback: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("restir.ray_counts.readback"),
                size: BYTES,
                usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
        }
    }

    /// After the dispatches: the counters into the readback buffer.
    pub fn copy(&self, enc: &mut wgpu::CommandEncoder, counters: &wgpu::Buffer) {
        enc.copy_buffer_to_buffer(counters, 0, &self.readback, 0, BYTES);
    }
}

/// Rays per pass of `dispatches` (spatial iterations together, schedule order) from the
/// counters' words. Pass `gbuffer` traces `primary` (one ray a pixel, none without
/// geometry) and counts none: an add a thread cost lavapipe 1.07x its time there.
pub fn per_pass(words: &[u32], dispatches: &[Dispatch], primary: u64) -> Vec<(Pass, u64)> {
    let mut out: Vec<(Pass, u64)> = Vec::new();
    for d in dispatches {
        if d.pass == Pass::Gbuffer {
            out.push((d.pass, primary));
        } else if out.iter().all(|(p, _)| *p != d.pass) {
            let k = (d.pass as u32 * RAY_COUNT_SPREAD * 16) as usize;
            let rays = words[k..k + 16 * RAY_COUNT_SPREAD as usize]
                .iter()
                .map(|&w| w as u64)
                .sum();
            out.push((d.pass, rays));
        }
    }
    out
}
