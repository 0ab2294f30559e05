//! GPU time per dispatch from timestamp queries: two per dispatch, resolved and read
//! back after each submission.

use restir_frame::{Pass, MAX_DISPATCHES};

/// Two timestamps per dispatch, for the longest schedule a frame can have.
pub const MAX_QUERIES: u32 = 2 * MAX_DISPATCHES;

/// GPU time of one dispatch.
#[derive(Clone, Debug)]
pub struct DispatchTime {
    pub pass: Pass,
    pub iteration: u32,
    pub ms: f64,
}

/// Timings of one run of dispatches; `total_ms` spans the first start to the last end.
/// `rays`: the rays each pass traced (`restir_gpu::rays`), whether or not the adapter
/// has timestamps.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub dispatches: Vec<DispatchTime>,
    pub total_ms: Option<f64>,
    pub rays: Vec<(Pass, u64)>,
}

impl Timings {
    /// Milliseconds per pass name (spatial iterations summed).
    pub fn per_pass(&self) -> Vec<(Pass, f64)> {
        restir_frame::ms_per_pass(self.dispatches.iter().map(|d| (d.pass, d.ms)))
    }
}

/// The query set and the buffers its results travel through.
pub struct Queries {
    pub set: wgpu::QuerySet,
    pub resolve: wgpu::Buffer,
    pub readback: wgpu::Buffer,
}

impl Queries {
    pub fn new(device: &wgpu::Device) -> Queries {
        let size = MAX_QUERIES as u64 * 8;
        let buffer = |label, usage| {
            device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Queries {
            set: device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("restir.timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: MAX_QUERIES,
            }),
            resolve: buffer(
                "restir.timestamps.resolve",
                wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            ),
            readback: buffer(
                "restir.timestamps.readback",
                wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            ),
        }
    }

    /// The timestamp writes of dispatch `k`.
    pub fn writes(&self, k: usize) -> wgpu::ComputePassTimestampWrites<'_> {
        wgpu::ComputePassTimestampWrites {
            query_set: &self.set,
            beginning_of_pass_write_index: Some(2 * k as u32),
            end_of_pass_write_index: Some(2 * k as u32 + 1),
        }
    }

    /// Resolves the first `count` queries into the readback buffer.
    pub fn resolve(&self, enc: &mut wgpu::CommandEncoder, count: u32) {
        enc.resolve_query_set(&self.set, 0..count, &self.resolve, 0);
        enc.copy_buffer_to_buffer(&self.resolve, 0, &self.readback, 0, count as u64 * 8);
    }
}

/// Timings from the raw ticks of `dispatches` (two per dispatch); `period_ns` is the
/// queue's timestamp period.
pub fn timings(ticks: &[u64], period_ns: f64, dispatches: &[restir_frame::Dispatch]) -> Timings {
    let ms = |a: u64, b: u64| b.saturating_sub(a) as f64 * period_ns * 1e-6;
    Timings {
        dispatches: dispatches
            .iter()
            .enumerate()
            .map(|(k, d)| DispatchTime {
                pass: d.pass,
                iteration: d.iteration,
                ms: ms(ticks[2 * k], ticks[2 * k + 1]),
            })
            .collect(),
        total_ms: Some(ms(ticks[0], ticks[2 * dispatches.len() - 1])),
        rays: Vec::new(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use restir_frame::{Dispatch, Slot};

    #[test]
    fn ticks_become_milliseconds_per_dispatch_and_pass() {
        let d = |pass, iteration| Dispatch {
            pass,
            iteration,
            input: Slot::A,
            output: Slot::B,
        };
        let ds = [
            d(Pass::Gbuffer, 0),
            d(Pass::SpatialReuse, 0),
            d(Pass::SpatialReuse, 1),
        ];
        // Period 2 ns: 1e6 ticks are 2 ms.
        let t = timings(
            &[0, 1_000_000, 1_000_000, 1_500_000, 2_000_000, 4_000_000],
            2.0,
            &ds,
        );
        let ms: Vec<f64> = t.dispatches.iter().map(|d| d.ms).collect();
        assert_eq!(ms, [2.0, 1.0, 4.0]);
        assert_eq!(t.total_ms, Some(8.0));
        assert_eq!(
            t.per_pass(),
            [(Pass::Gbuffer, 2.0), (Pass::SpatialReuse, 5.0)]
        );
    }
}
