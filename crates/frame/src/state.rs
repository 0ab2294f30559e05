//! The CPU mirror of every buffer one GPU frame uses, by role (the resource table's
//! frame buffers).

use crate::consts::{LIGHT_TILE_COUNT, LIGHT_TILE_SIZE};
use crate::schedule::Slot;
use crate::shared::{FrameUniforms, GBufferEntry, Light, Reservoir};

/// Which GPU buffer a part of the state mirrors.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// The buffer behind the resource-table row of this name.
    Binding(&'static str),
    /// A reservoir slot (bound as `reservoirs_in` or `reservoirs_out` per dispatch).
    Slot(Slot),
}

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
    pub light_tiles: Vec<Light>,
    /// Each pixel's point-light visibility word (`point_visibility`).
    pub point_visibility: Vec<u32>,
    /// The previous frame's words, copied from `point_visibility` at the start of a frame
    /// whose uniforms say they answer for the previous frame (`keep_previous_words`);
    /// else stale, and unread (`FrameUniforms::previous_words` 0).
    pub point_visibility_previous: Vec<u32>,
    /// The frame whose surfaces the words answer for: the last rendered, where its
    /// lights were points alone (`FrameUniforms::point_targets`).
    pub words_of: Option<u32>,
}

/// The state's buffers with their roles, listed once for `buffers` (`&`) and
/// `buffers_mut` (`&mut`).
macro_rules! by_role {
    ($s:ident, $cast:path, $($r:tt)+) => {
        [
            (Role::Binding("gbuffer_current"), $cast($($r)+ $s.gbuffer_current)),
            (Role::Binding("gbuffer_previous"), $cast($($r)+ $s.gbuffer_previous)),
            (Role::Binding("stored"), $cast($($r)+ $s.stored)),
            (Role::Binding("image"), $cast($($r)+ $s.image)),
            (Role::Binding("light_tiles"), $cast($($r)+ $s.light_tiles)),
            (Role::Binding("point_visibility"), $cast($($r)+ $s.point_visibility)),
            (Role::Binding("point_visibility_previous"), $cast($($r)+ $s.point_visibility_previous)),
            (Role::Slot(Slot::A), $cast($($r)+ $s.a)),
            (Role::Slot(Slot::B), $cast($($r)+ $s.b)),
        ]
    };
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
            light_tiles: vec![Light::default(); (LIGHT_TILE_COUNT * LIGHT_TILE_SIZE) as usize],
            point_visibility: vec![0; n],
            point_visibility_previous: vec![0; n],
            words_of: None,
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
    /// The start of frame `frame` with uniforms `u`, as the renderers start one: the words'
    /// uniforms from the frame the words answer for (`words_kept`, `words_previous`;
    /// `words_of` is taken, for the caller to set after the frame), the G-buffers swapped,
    /// the previous frame's words kept.
    pub fn start_frame(&mut self, u: &mut FrameUniforms, frame: u32) {
        let words_of = self.words_of.take();
        set_words(u, frame, words_of);
        self.begin_frame();
        self.keep_previous_words(u);
    }
    /// Where the words answer for the previous frame (`FrameUniforms::previous_words`),
    /// they become the previous words, for every pixel: the previous frame's surfaces,
    /// which temporal reuse's rays start from, are not this frame's (start of a frame).
    pub fn keep_previous_words(&mut self, u: &FrameUniforms) {
        if u.previous_words == 1 {
            self.point_visibility_previous
                .copy_from_slice(&self.point_visibility);
        }
    }
}

/// Both words' uniforms of frame `frame` (`keep_words`, `previous_words`), for a renderer
/// whose words answer for frame `words_of`: the one place both renderers set them.
pub fn set_words(u: &mut FrameUniforms, frame: u32, words_of: Option<u32>) {
    u.keep_words = words_kept(u, frame, words_of);
    u.previous_words = words_previous(u, frame, words_of);
}

/// `FrameUniforms::keep_words` for frame `frame` of a renderer whose words answer for
/// frame `words_of`: where this frame is still and its lights are the previous frame's
/// (`same_lights`), all points, and the words are the previous frame's. Else (frame 0, a
/// replay, a jump, a frame before without point targets) pass `visibility` starts afresh.
pub fn words_kept(u: &FrameUniforms, frame: u32, words_of: Option<u32>) -> u32 {
    (u.same_lights == 1 && words_previous(u, frame, words_of) == 1) as u32
}

/// `FrameUniforms::previous_words` for frame `frame` of a renderer whose words answer for
/// frame `words_of`: where this frame's lights are points alone and the words are the
/// previous frame's, whatever moved since (they answer for that frame's surfaces, lights
/// and geometry, which temporal reuse's shadow rays from its surfaces see).
pub fn words_previous(u: &FrameUniforms, frame: u32, words_of: Option<u32>) -> u32 {
    let previous = frame.checked_sub(1);
    (u.point_targets != 0 && previous.is_some() && words_of == previous) as u32
}

impl FrameState {
    /// Every buffer as bytes, with what it mirrors: the GPU's state transfer goes
    /// through this list.
    pub fn buffers(&self) -> [(Role, &[u8]); 9] {
        by_role!(self, bytemuck::cast_slice, &)
    }
    /// The same list, writable.
    pub fn buffers_mut(&mut self) -> [(Role, &mut [u8]); 9] {
        by_role!(self, bytemuck::cast_slice_mut, &mut)
    }
    pub fn slot_mut(&mut self, s: Slot) -> &mut Vec<Reservoir> {
        match s {
            Slot::A => &mut self.a,
            Slot::B => &mut self.b,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::resources::*;

    #[test]
    fn the_state_mirrors_every_frame_storage_buffer_at_its_size() {
        let st = FrameState::new(5, 3);
        let sizes = Sizes {
            pixels: 15,
            ..Default::default()
        };
        let bufs = st.buffers();
        // The ray counters are cleared and read by the host around each submission, and
        // the list of pixels that see geometry is the G-buffer's (the twin walks every
        // pixel and skips the others): neither is state of a frame.
        let derived = ["ray_counts", "active_pixels"];
        for r in RESOURCES
            .iter()
            .filter(|r| !r.is_scene() && r.access != Access::Uniform && !derived.contains(&r.name))
        {
            let len = match r.backing {
                Backing::SlotIn | Backing::SlotOut => bufs
                    .iter()
                    .find(|(role, _)| *role == Role::Slot(Slot::A))
                    .map(|(_, b)| b.len()),
                // The G-buffer `gbuffer` writes and the texels the other passes read are
                // one buffer (and its copy).
                Backing::GbufferCurrent => bufs
                    .iter()
                    .find(|(role, _)| *role == Role::Binding("gbuffer_current"))
                    .map(|(_, b)| b.len()),
                _ => bufs
                    .iter()
                    .find(|(role, _)| *role == Role::Binding(r.name))
                    .map(|(_, b)| b.len()),
            };
            let bytes = r.elem_bytes * r.elements(&sizes);
            assert_eq!(len, Some(bytes as usize), "{}", r.name);
        }
    }
}
