//! The CPU twin of every GPU pass, plus the exact reference integrator.

pub mod geom;
pub mod passes;
pub mod reference;

pub use passes::{render_frame, run_dispatch};
pub use reference::reference;
