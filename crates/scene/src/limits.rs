//! Bounds on the scene file's numbers that several steps of validation share. Kept in a
//! file of its own, using nothing, so that every step can name them without reaching up
//! to the validation that calls it.

/// Largest coordinate accepted for geometry and lights: obvhs's builders fail on 1e20
/// and squared distances must stay finite in f32.
pub const MAX_COORD: f64 = 1e15;
/// Largest image side (pixels) a film or `--size` may give.
pub const MAX_IMAGE_SIDE: u32 = 16384;
