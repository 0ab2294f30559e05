//! The wgpu side: one context, pipelines and buffers built from the pass and resource
//! tables of `restir-frame`, timestamp queries per dispatch, device errors as messages.

mod active;
mod context;
mod encode;
mod limits;
pub mod pipelines;
pub mod rays;
mod resources;
mod texels;
pub mod timing;
pub mod transfer;

pub use context::{one_line, GpuContext, INSTALL_HINT, LAVAPIPE_MAX_CANDIDATES};
pub use encode::GpuRenderer;
pub use limits::LimitError;
pub use pipelines::{shader_source, Mode};
pub use timing::{DispatchTime, Timings};
pub use transfer::StateTransfer;

use restir_frame::Pass;

/// The GPU label of a pass: `restir.<name>`.
pub fn label(pass: Pass) -> String {
    format!("restir.{}", pass.name())
}
