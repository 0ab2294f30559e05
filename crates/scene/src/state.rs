//! The CPU mirror of every buffer one GPU frame uses, by role (see `pipeline`).

use crate::pipeline::Slot;
use crate::shared::{GBufferEntry, PointLight, Reservoir, LIGHT_TILE_COUNT, LIGHT_TILE_SIZE};

/// The CPU copy of every buffer the GPU frame uses, by role.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameState {
    pub width: u32,
    pub height: u32,
    pub gbuffer_current: Vec<GBufferEntry>,
    pub gbuffer_previous: Vec<GBufferEntry>,
    /// The reservoirs shading kept for the next frame's temporal reuse.
    pub stored: Vec<Reservoir>,
    pub a: Vec<Reservoir>,
    pub b: Vec<Reservoir>,
    /// Linear HDR radiance, RGBA.
    pub image: Vec<[f32; 4]>,
    /// This frame's light tiles (`presample_lights`), tile after tile.
    pub light_tiles: Vec<PointLight>,
}

impl FrameState {
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width * height) as usize;
        FrameState {
            width,
            height,
            gbuffer_current: vec![GBufferEntry::default(); n],
            gbuffer_previous: vec![GBufferEntry::default(); n],
            stored: vec![Reservoir::EMPTY; n],
            a: vec![Reservoir::EMPTY; n],
            b: vec![Reservoir::EMPTY; n],
            image: vec![[0.0; 4]; n],
            light_tiles: vec![PointLight::default(); (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as usize],
        }
    }
    pub fn slot(&self, s: Slot) -> &[Reservoir] {
        match s {
            Slot::A => &self.a,
            Slot::B => &self.b,
        }
    }
    /// The G-buffer just written becomes the previous one (start of every frame).
    pub fn begin_frame(&mut self) {
        std::mem::swap(&mut self.gbuffer_current, &mut self.gbuffer_previous);
    }
}

impl FrameState {
    pub fn slot_mut(&mut self, s: Slot) -> &mut Vec<Reservoir> {
        match s {
            Slot::A => &mut self.a,
            Slot::B => &mut self.b,
        }
    }
}
