//! A glTF file rendered by itself (`restir --scene model.glb`): a scene description of one
//! mesh, the file, with its own materials, validated as a scene file is. Once the file is
//! read its film, camera and lights are filled in: the file's camera (`--camera`, else
//! its first; else one framed from the bounds), its point lights, and, where it has
//! neither a point light nor an emitter, a point light at the camera.

use super::gltf_extras::{FileCamera, FileProjection};
use super::Found;
use crate::camera::Projection;
use crate::error::{Ctx, SceneError};
use crate::format::*;
use glam::DVec3;
use restir_frame::LightSamplerKind;
use std::path::Path;

/// The image's height, and its width where the camera gives no aspect ratio.
const HEIGHT: i64 = 600;
const WIDTH: i64 = 800;
/// The framed camera's vertical field of view (degrees) and the direction it looks from,
/// at the bounds' centre: in front (+z, glTF's front), a little right and above (+y is up).
const FRAMED_FOV: f64 = 45.0;
const FRAMED_FROM: DVec3 = DVec3::new(0.6, 0.5, 1.0);

/// The scene description of the glTF file `path`, before the file is read.
pub(crate) fn scene_file(path: &Path, camera: Option<u32>) -> SceneFile {
    let name = path
        .file_name()
        .map_or(String::new(), |n| n.to_string_lossy().into_owned());
    let zero = F3([0.0; 3]);
    SceneFile {
        light_scale: None,
        animation: None,
        film: FilmFile {
            width: WIDTH,
            height: HEIGHT,
            exposure: 1.0,
        },
        // Filled in by `complete` once the file is read.
        camera: CameraFile {
            projection: Projection::Perspective,
            position: zero,
            look_at: zero,
            up: zero,
            view_width: None,
            fov_y: None,
            keys: Vec::new(),
        },
        materials: Default::default(),
        spheres: Vec::new(),
        quads: Vec::new(),
        meshes: vec![MeshFile {
            positions: Vec::new(),
            triangles: Vec::new(),
            uvs: Vec::new(),
            normals: Vec::new(),
            colors: Vec::new(),
            file: Some(name),
            scale: None,
            rotation: None,
            translation: None,
            material: None,
            keys: Vec::new(),
            triangle_materials: Vec::new(),
        }],
        lights: Vec::new(),
        direct: Some(DirectFile { camera }),
    }
}

/// The centre and half diagonal of the placed mesh's bounds.
fn bounds(f: &SceneFile) -> (DVec3, f64) {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = -lo;
    for p in &f.meshes[0].positions {
        lo = lo.min(DVec3::from(p.0));
        hi = hi.max(DVec3::from(p.0));
    }
    ((lo + hi) * 0.5, (hi - lo).length() * 0.5)
}

/// Fills in `f`'s film, camera and lights from the file `a` (its placed mesh is
/// `f.meshes[0]`): what the summary line says of them, and the light sampler to use.
pub(super) fn complete(
    c: &Ctx,
    f: &mut SceneFile,
    d: DirectFile,
    a: &Found,
) -> Result<(String, Option<LightSamplerKind>), SceneError> {
    let (centre, radius) = bounds(f);
    let radius = if radius > 0.0 { radius } else { 1.0 };
    let fail = |reason: String| c.err("", "", &reason);
    let (camera, film, said_camera) = match (d.camera, a.cameras.first()) {
        (Some(k), _) => {
            let cam = a
                .cameras
                .get(k as usize)
                .ok_or_else(|| fail(out_of_range(k, a.cameras.len())))?;
            let (camera, film) = file_camera(cam, centre, radius).map_err(fail)?;
            (camera, film, format!("camera: --camera {k}, {}", cam.name))
        }
        (None, Some(cam)) => {
            let (camera, film) = file_camera(cam, centre, radius).map_err(fail)?;
            let n = a.cameras.len();
            (
                camera,
                film,
                format!("camera: the file's first of {n}, {}", cam.name),
            )
        }
        (None, None) => (
            framed(centre, radius),
            (WIDTH, HEIGHT),
            "camera: framed from the bounds (the file has none)".to_string(),
        ),
    };
    f.film.width = film.0;
    f.film.height = film.1;
    let eye = DVec3::from(camera.position.0);
    f.camera = camera;
    let said_lights = lights(c, f, a, eye, centre, radius)?;
    let sampler = (a.counts.emitters > 0).then_some(LightSamplerKind::Power);
    let said_sampler = match sampler {
        Some(_) => "; light sampler: power, for the emitters (unless --light-sampler is given)",
        None => "",
    };
    Ok((
        format!("{said_camera}; {said_lights}{said_sampler}"),
        sampler,
    ))
}

/// Why `--camera k` names no camera of a file of `n`.
fn out_of_range(k: u32, n: usize) -> String {
    match n {
        0 => format!(
            "--camera {k}: the file has no cameras (leave out --camera to frame one from the bounds)"
        ),
        1 => format!("--camera {k}: the file has 1 camera (--camera 0)"),
        n => format!(
            "--camera {k}: the file has {n} cameras (--camera 0 to {})",
            n - 1
        ),
    }
}

/// The scene camera of a file's camera, and the image size its aspect ratio asks for.
fn file_camera(
    cam: &FileCamera,
    centre: DVec3,
    radius: f64,
) -> Result<(CameraFile, (i64, i64)), String> {
    let w = cam.world;
    let position = w.transform_point3(DVec3::ZERO);
    let forward = w.transform_vector3(DVec3::NEG_Z).normalize();
    let up = w.transform_vector3(DVec3::Y).normalize();
    if !(position.is_finite() && forward.is_finite() && up.is_finite()) {
        return Err(format!(
            "{}: its node's transform is degenerate (a zero scale, or not finite)",
            cam.name
        ));
    }
    // Any point ahead gives the direction; one about as far as the model keeps it exact.
    let ahead = (centre - position).length().max(radius);
    let width = |aspect: f64| match aspect {
        a if a.is_finite() && a > 0.0 => {
            ((HEIGHT as f64 * a).round() as i64).clamp(1, crate::limits::MAX_IMAGE_SIDE as i64)
        }
        _ => WIDTH,
    };
    let (projection, view_width, fov_y, film) = match cam.projection {
        FileProjection::Perspective { yfov, aspect } => {
            if !(yfov > 0.0 && yfov < std::f32::consts::PI) {
                return Err(format!(
                    "{}: yfov {yfov}: must lie strictly between 0 and pi radians",
                    cam.name
                ));
            }
            let film = (aspect.map_or(WIDTH, |a| width(a as f64)), HEIGHT);
            (
                Projection::Perspective,
                None,
                Some((yfov as f64).to_degrees()),
                film,
            )
        }
        FileProjection::Orthographic { xmag, ymag } => {
            let film = (width((xmag / ymag).abs() as f64), HEIGHT);
            (
                Projection::Orthographic,
                Some(2.0 * xmag.abs() as f64),
                None,
                film,
            )
        }
    };
    let camera = CameraFile {
        projection,
        position: F3(position.to_array()),
        look_at: F3((position + forward * ahead).to_array()),
        up: F3(up.to_array()),
        view_width,
        fov_y,
        keys: Vec::new(),
    };
    Ok((camera, film))
}

/// A perspective camera that sees the whole of the bounds, from in front, right and above.
fn framed(centre: DVec3, radius: f64) -> CameraFile {
    let distance = radius / (FRAMED_FOV.to_radians() * 0.5).sin() * 1.05;
    let position = centre + FRAMED_FROM.normalize() * distance;
    CameraFile {
        projection: Projection::Perspective,
        position: F3(position.to_array()),
        look_at: F3(centre.to_array()),
        up: F3([0.0, 1.0, 0.0]),
        view_width: None,
        fov_y: Some(FRAMED_FOV),
        keys: Vec::new(),
    }
}

/// The file's point lights as the scene's, or the default light: what the summary says.
/// KHR_lights_punctual gives a point light's intensity in candela (lm/sr) and an
/// emissive material's radiance as a factor read as nits (cd/m^2); the renderer's units
/// are free but must agree, so 1 cd is taken as one unit of its intensity (its "W/sr")
/// and 1 nit as one unit of radiance: both photometric, with no 683 lm/W between them.
fn lights(
    c: &Ctx,
    f: &mut SceneFile,
    a: &Found,
    eye: DVec3,
    centre: DVec3,
    radius: f64,
) -> Result<String, SceneError> {
    for l in &a.lights {
        let bad = l
            .color
            .iter()
            .chain([&l.intensity])
            .find(|x| !(x.is_finite() && **x >= 0.0));
        if let Some(v) = bad {
            return Err(c.err(
                "",
                "",
                &format!(
                    "{}: colour {:?} and intensity {}: {v} must be a finite number, not negative",
                    l.name, l.color, l.intensity
                ),
            ));
        }
        f.lights.push(LightFile {
            position: match l.direction {
                None => Some(F3(l.position.as_dvec3().to_array())),
                Some(_) => None,
            },
            direction: l.direction,
            color: F3(l.color.map(|x| x as f64)),
            intensity: l.intensity as f64,
            spot: l.spot,
            keys: Vec::new(),
            present: None,
        });
    }
    let points = a.lights.len();
    if points > 0 || a.counts.emitters > 0 {
        let s = if points == 1 { "" } else { "s" };
        return Ok(format!("lights: the file's {points} point, spot and directional light{s} (colour x intensity, 1 cd or 1 lux as 1 unit of intensity)"));
    }
    // A white surface facing it at the bounds' centre has radiance 2 / pi: about a
    // mid-grey at exposure 1.
    let d = (centre - eye).length().max(radius);
    let intensity = 2.0 * d * d;
    f.lights.push(LightFile {
        position: Some(F3(eye.to_array())),
        direction: None,
        color: F3([1.0; 3]),
        intensity,
        spot: None,
        keys: Vec::new(),
        present: None,
    });
    let why = if a.counts.lights > 0 {
        "no point light"
    } else {
        "no light"
    };
    Ok(format!("lights: a point light at the camera, intensity {intensity:.3e} (the file has {why} and no emitters)"))
}

/// Whether `path` names a glTF file, to be rendered by itself.
pub(crate) fn is_gltf(path: &Path) -> bool {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    ext.eq_ignore_ascii_case("gltf") || ext.eq_ignore_ascii_case("glb")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_framed_camera_sees_the_whole_bounds() {
        let cam = framed(DVec3::new(1.0, 2.0, 3.0), 2.0);
        let p = DVec3::from(cam.position.0);
        let d = (p - DVec3::new(1.0, 2.0, 3.0)).length();
        // The bounding sphere fits in half the vertical field of view.
        assert!((2.0 / d).asin().to_degrees() < FRAMED_FOV / 2.0, "{d}");
        assert_eq!(cam.look_at.0, [1.0, 2.0, 3.0]);
    }
}
