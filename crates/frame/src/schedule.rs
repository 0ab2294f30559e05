//! Dispatches: a pass, its iteration and the reservoir slots it reads and writes. The
//! schedule of a frame (`Settings::schedule`) is a list of them, run alike by the GPU and
//! the CPU twin.

use crate::consts::MAX_SPATIAL_ITERATIONS;
use crate::pass::Pass;
use crate::settings::{LightSamplerKind, Settings};

/// The two live reservoir buffers.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Slot {
    A,
    B,
}

impl Slot {
    pub fn other(self) -> Slot {
        match self {
            Slot::A => Slot::B,
            Slot::B => Slot::A,
        }
    }
}

/// One dispatch: a pass, its spatial iteration, and the reservoir slots it reads and writes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Dispatch {
    pub pass: Pass,
    pub iteration: u32,
    pub input: Slot,
    pub output: Slot,
}

/// Milliseconds per pass from the times of a frame's dispatches (spatial iterations
/// summed), in schedule order: the GPU's timestamps and the CPU twin's wall clock alike.
pub fn ms_per_pass(dispatches: impl IntoIterator<Item = (Pass, f64)>) -> Vec<(Pass, f64)> {
    let mut out: Vec<(Pass, f64)> = Vec::new();
    for (pass, ms) in dispatches {
        match out.iter_mut().find(|(p, _)| *p == pass) {
            Some((_, sum)) => *sum += ms,
            None => out.push((pass, ms)),
        }
    }
    out
}

/// Most dispatches in one frame: every pass once, spatial reuse up to its iteration limit.
pub const MAX_DISPATCHES: u32 = Pass::ALL.len() as u32 - 1 + MAX_SPATIAL_ITERATIONS;

impl Settings {
    /// The dispatches of one frame in order.
    pub fn schedule(&self) -> Vec<Dispatch> {
        let d = |pass, iteration, input, output| Dispatch {
            pass,
            iteration,
            input,
            output,
        };
        let mut out = vec![d(Pass::Gbuffer, 0, Slot::A, Slot::A)];
        if matches!(
            self.light_sampler,
            LightSamplerKind::Presampled | LightSamplerKind::Tree
        ) {
            out.push(d(Pass::PresampleLights, 0, Slot::A, Slot::A));
        }
        out.push(d(Pass::InitialRis, 0, Slot::A, Slot::A));
        out.push(d(Pass::Visibility, 0, Slot::A, Slot::A));
        let mut cur = Slot::A;
        if self.temporal {
            out.push(d(Pass::TemporalReuse, 0, cur, cur.other()));
            cur = cur.other();
        }
        if self.spatial {
            for i in 0..self.spatial_iterations {
                out.push(d(Pass::SpatialReuse, i, cur, cur.other()));
                cur = cur.other();
            }
        }
        out.push(d(Pass::Shade, 0, cur, cur));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedule_ping_pongs_and_shades_the_last_written_slot() {
        let s = Settings {
            spatial_iterations: 3,
            light_sampler: LightSamplerKind::Presampled,
            ..Settings::default()
        };
        let d = s.schedule();
        let passes: Vec<&str> = d.iter().map(|d| d.pass.name()).collect();
        assert_eq!(
            passes,
            [
                "gbuffer",
                "presample_lights",
                "initial_ris",
                "visibility",
                "temporal_reuse",
                "spatial_reuse",
                "spatial_reuse",
                "spatial_reuse",
                "shade"
            ]
        );
        for w in d.windows(2) {
            if w[1].pass == Pass::TemporalReuse || w[1].pass == Pass::SpatialReuse {
                assert_eq!(w[1].input, w[0].output, "{:?} reads what came before", w[1]);
                assert_ne!(w[1].input, w[1].output);
            }
        }
        assert_eq!(d.last().unwrap().input, d[d.len() - 2].output);
        let most = Settings {
            spatial_iterations: MAX_SPATIAL_ITERATIONS,
            light_sampler: LightSamplerKind::Presampled,
            ..Settings::default()
        };
        assert_eq!(most.schedule().len() as u32, MAX_DISPATCHES);
    }
}
