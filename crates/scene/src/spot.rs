//! Spot lights: a point light whose intensity falls off with the angle from its axis,
//! as KHR_lights_punctual recommends: full within `inner_angle`, zero past `outer_angle`,
//! between them the square of a ramp in the cosine (restir_frame::Light's `edge1`,
//! `edge2`; `spot_falloff` in shaders/shared/geometry.wgsl).

use crate::error::{Ctx, SceneError};
use crate::format::SpotFile;

/// KHR_lights_punctual's floor on cos(inner) - cos(outer), which keeps the ramp finite.
const MIN_COS_SPAN: f64 = 1e-3;

/// A light's spot as `Light::edge1` (the axis, a unit vector the light shines along) and
/// `Light::edge2` (scale, offset, 0: the falloff is clamp(cos * scale + offset, 0, 1)^2);
/// zeros for a plain point light.
pub(crate) fn spot_fields(
    c: &Ctx,
    field: &str,
    spot: &Option<SpotFile>,
) -> Result<([f32; 3], [f32; 3]), SceneError> {
    let Some(s) = spot else {
        return Ok(([0.0; 3], [0.0; 3]));
    };
    c.vec3(&format!("{field}.spot.direction"), s.direction, 1e30)?;
    // Normalised in f64: an f32 length of a direction past 1e19 overflows.
    let axis = glam::DVec3::from(s.direction.0).normalize_or_zero();
    if axis == glam::DVec3::ZERO {
        return Err(c.err(
            format!("{field}.spot.direction"),
            s.direction,
            "must not be zero",
        ));
    }
    let outer = s.outer_angle;
    if !(outer > 0.0 && outer <= 90.0) {
        return Err(c.err(
            format!("{field}.spot.outer_angle"),
            outer,
            "degrees in (0, 90]",
        ));
    }
    let inner = s.inner_angle.unwrap_or(0.0);
    if !(inner >= 0.0 && inner < outer) {
        return Err(c.err(
            format!("{field}.spot.inner_angle"),
            inner,
            "degrees in [0, outer_angle)",
        ));
    }
    let (ci, co) = (inner.to_radians().cos(), outer.to_radians().cos());
    let scale = 1.0 / (ci - co).max(MIN_COS_SPAN);
    let offset = -co * scale;
    Ok((
        axis.as_vec3().to_array(),
        [scale as f32, offset as f32, 0.0],
    ))
}
