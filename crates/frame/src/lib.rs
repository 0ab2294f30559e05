//! The frame contract that the WGSL passes and their CPU twin share (docs/design.md):
//! the passes and the pass table, the resource table (every binding), the settings and
//! the per-frame schedule, the structs and constants mirrored in WGSL, the CPU mirror of
//! the frame's buffers and the counter-based RNG.

pub mod consts;
pub mod pass;
pub mod resources;
pub mod rng;
pub mod schedule;
pub mod settings;
pub mod shared;
pub mod state;

pub use consts::*;
pub use pass::{Grid, Pass, PassInfo, PASS_TABLE};
pub use schedule::{ms_per_pass, Dispatch, Slot, MAX_DISPATCHES};
pub use settings::{
    default_motion_candidates, default_temporal_cap, history_cap, light_tile_entries, tree_tiles,
    Defect, LightSamplerKind, Mis, PointRis, Settings, DEFECTS, MOTION_CANDIDATES_FACTOR,
    MOTION_TEMPORAL_CAP, SPATIAL_TEMPORAL_CAP, STILL_TEMPORAL_CAP,
};
pub use shared::*;
pub use state::{set_words, words_kept, words_previous, FrameState, Role};
