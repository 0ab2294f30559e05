//! One module per command.

pub mod gen_many_lights;
pub mod render;
pub mod sweep;
pub mod verify;
