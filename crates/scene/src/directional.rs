//! Where a light of the file is and what shape it has: a point light, a spot light
//! (`spot`), or a directional light (a `direction` for its `position`; KHR_lights_punctual's
//! `directional`): an irradiance E (colour x intensity, 1 lux as 1 unit) that arrives
//! along one direction everywhere, without falloff.
//!
//! A directional light is a `restir_frame::Light` whose `area` is negative, so that it
//! needs no texel of its own: its `position` is the point `DIRECTIONAL_DISTANCE` away
//! toward the light, where shadow rays end (every scene lies within `MAX_COORD`, a
//! thousandth of it; a shadow ray's direction strays from the light's by at most the
//! hit's distance from the origin over it), and `unshadowed` leaves out the 1 / d^2
//! falloff for it. -area is its cross-section pi R^2 over the scene's bounding sphere of
//! radius R and `edge1` that sphere's centre (`aim`): the power samplers weigh it as the
//! flux the scene intercepts, E pi R^2 over 4 pi (`emitters::light_power`), and the light
//! tree keeps it in a box at the scene's centre (`light_tree`).

use crate::animation::{Animation, Shape};
use crate::camera::CameraSpec;
use crate::error::{Ctx, SceneError};
use crate::format::LightFile;
use crate::limits::MAX_COORD;
use glam::{DVec3, Vec3};
use restir_frame::{Light, Primitive, PRIM_SPHERE, PRIM_TRIANGLE};

/// How far toward a directional light its point is.
pub const DIRECTIONAL_DISTANCE: f64 = 1e18;

/// Light `field` of the file: its position and shape. A directional light's `area` is -1
/// until `aim` knows the scene's bounds.
pub(crate) fn place(c: &Ctx, field: &str, l: &LightFile) -> Result<(Vec3, Shape), SceneError> {
    match (l.position, l.direction) {
        (Some(p), None) => {
            let position = c.vec3(&format!("{field}.position"), p, MAX_COORD)?;
            let (edge1, edge2) = crate::spot::spot_fields(c, field, &l.spot)?;
            let shape = Shape {
                area: 0.0,
                edge1,
                edge2,
            };
            Ok((position, shape))
        }
        (None, Some(d)) => directional(c, field, l, d.0),
        (Some(_), Some(d)) => Err(c.err(
            format!("{field}.direction"),
            d,
            "a light has a position (a point or spot light) or a direction (a directional light), not both",
        )),
        (None, None) => Err(c.err(
            field,
            "",
            "needs a position (a point or spot light) or a direction (a directional light)",
        )),
    }
}

fn directional(
    c: &Ctx,
    field: &str,
    l: &LightFile,
    d: [f64; 3],
) -> Result<(Vec3, Shape), SceneError> {
    if let Some(s) = l.spot {
        return Err(c.err(
            format!("{field}.spot"),
            s.direction,
            "a directional light has no cone",
        ));
    }
    if let Some(k) = l.keys.first() {
        return Err(c.err(
            format!("{field}.keys[0]"),
            k.frame,
            "a directional light cannot be animated (no scene needs it yet)",
        ));
    }
    c.vec3(&format!("{field}.direction"), d, 1e30)?;
    // In f64: an f32 length of a direction past 1e19 overflows.
    let along = DVec3::from(d).normalize_or_zero();
    if along == DVec3::ZERO {
        return Err(c.err(format!("{field}.direction"), d, "must not be zero"));
    }
    let shape = Shape {
        area: -1.0,
        ..Shape::default()
    };
    Ok(((-along * DIRECTIONAL_DISTANCE).as_vec3(), shape))
}

/// The weight bound's floor (`emitters::falloff_floor` over every frame, a directional
/// light's far point above it), and each of the file's directional lights (`lights[..points]`)
/// aimed (`aim`) in the list and in the animation's tracks.
pub(crate) fn aim_all(
    lights: &mut [Light],
    points: usize,
    animation: Option<&mut Animation>,
    (camera, prims): (&CameraSpec, &[Primitive]),
) -> f64 {
    let floor = match &animation {
        None => crate::emitters::falloff_floor(lights, camera),
        Some(a) => a.falloff_floor(camera),
    }
    .max(1e-30);
    let sphere = bounding_sphere(prims, 2.0 * floor);
    for l in &mut lights[..points] {
        aim(&mut l.area, &mut l.edge1, sphere);
    }
    for t in animation.map_or(&mut [][..], |a| &mut a.lights[..]) {
        aim(&mut t.shape.area, &mut t.shape.edge1, sphere);
    }
    floor
}

/// A directional light's (`area` < 0) cross-section and centre (`Light::area`, `edge1`)
/// from the scene's `bounding_sphere`.
fn aim(area: &mut f32, edge1: &mut [f32; 3], (centre, radius): (DVec3, f64)) {
    if *area < 0.0 {
        *area = -(std::f64::consts::PI * radius * radius) as f32;
        *edge1 = centre.as_vec3().to_array();
    }
}

/// The centre and radius of a sphere around every primitive (the first frame's, when
/// objects move: a directional light's power is a sampling weight, not its light), the
/// radius at least `least` and 1e-15 (so that pi R^2 stays a normal f32), and 1 without
/// any primitive: a light must keep a positive power to be sampled at all.
/// `file::validate` gives twice the weight bound's floor as `least`, which keeps a
/// directional light's own weight under the power sampler, 4 P / (pi R^2) for the total
/// power P, within the bound (`emitters::weights_stay_finite`).
fn bounding_sphere(prims: &[Primitive], least: f64) -> (DVec3, f64) {
    if prims.is_empty() {
        return (DVec3::ZERO, 1.0f64.max(least));
    }
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for p in prims {
        let at = Vec3::from(p.p).as_dvec3();
        let (u, v) = (Vec3::from(p.u).as_dvec3(), Vec3::from(p.v).as_dvec3());
        let corners = match p.kind {
            PRIM_SPHERE => {
                let r = DVec3::splat(p.radius as f64);
                vec![at - r, at + r]
            }
            PRIM_TRIANGLE => vec![at, at + u, at + v],
            _ => vec![at, at + u, at + v, at + u + v],
        };
        for q in corners {
            (lo, hi) = (lo.min(q), hi.max(q));
        }
    }
    let radius = 0.5 * (hi - lo).length();
    ((lo + hi) * 0.5, radius.max(least).max(1e-15))
}
