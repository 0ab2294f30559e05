//! The `restir` program's library: one renderer over both backends, and the statistical
//! unbiasedness check (`restir verify`).

pub mod artefacts;
pub mod render;
pub mod shard;
pub mod sweep;
pub mod verify;
