//! The scene file (TOML, documented in `docs/scene-format.md`) and its validation.
//! Every error names the file, the field and the value; nothing here panics on input.
//! Validation runs in steps, one part of the file each; their order decides which error
//! a file with several faults reports first, so it is part of the format.

use crate::animation::Animation;
use crate::camera::{CameraSpec, Projection};
use crate::error::{Ctx, SceneError};
use crate::format::*;
use crate::model::{Film, Scene};
use crate::motion::FrameGeometry;
use crate::primitives::Materials;
use restir_frame::*;
use std::path::Path;

pub use crate::limits::{MAX_COORD, MAX_IMAGE_SIDE};

pub(crate) fn validate(path: &Path, mut f: SceneFile) -> Result<Scene, SceneError> {
    let c = Ctx { file: path };
    let assets = crate::asset::resolve(&c, &mut f)?;
    let light_scale = match f.light_scale {
        Some(s) => c.positive("light_scale", s, 1e30)?,
        None => 1.0,
    };
    let film = film(&c, &f.film)?;
    let camera = camera(&c, &f.camera)?;
    let (materials, ids, textures) = crate::materials::materials(&c, &f, light_scale)?;
    let named = Materials {
        c: &c,
        list: &materials,
        ids: &ids,
    };
    let (prims, attributes) = crate::primitives::primitives(&f, &named)?;
    let mut lights = point_lights(&c, &f, light_scale)?;
    crate::primitives::separable(&c, &f, &prims)?;
    let emitter_bright = crate::emitters::brightest_triangles(&prims, &materials);
    let mut animation = crate::keys::validate_animation(&c, &f, &camera, light_scale)?;
    let mut geometry = crate::primitives::scene_geometry(
        &c,
        &f,
        prims,
        &attributes,
        &materials,
        animation.as_mut(),
    )?;
    if let Some(a) = animation.as_mut() {
        if !a.moving_objects {
            a.emitters = geometry.emitters.clone();
        }
    }
    crate::emitters::texture_means(&mut geometry.emitter_textures, &textures);
    let points = lights.len();
    lights.extend_from_slice(&geometry.emitters);
    let at = (&camera, &geometry.primitives[..]);
    let floor = crate::directional::aim_all(&mut lights, points, animation.as_mut(), at);
    let power = crate::emitters::light_power(&lights, &geometry.emitter_textures);
    let bright = brightest(
        &f,
        (&lights[..points], floor),
        animation.as_ref(),
        light_scale,
        &emitter_bright,
    );
    // A textured emitter's power is its mean's share of its emission: its weights up to
    // 1 / MEAN_FLOOR more than an untextured light's.
    let reflect = crate::emitters::reflect_max(&materials)
        * match geometry.emitter_textures.is_empty() {
            true => 1.0,
            false => 1.0 / crate::emitters::MEAN_FLOOR as f64,
        };
    crate::emitters::weights_stay_finite(&c, &bright, lights.len(), floor, reflect)?;
    let (light_table, pmf) = crate::lights::alias_table(&power);
    for (l, p) in lights.iter_mut().zip(pmf) {
        l.pmf = p;
    }
    let scene = assemble(
        path,
        Parts {
            film,
            camera,
            materials,
            textures,
            geometry,
            lights,
            light_table,
            animation,
            assets,
        },
    );
    Ok(match scene.animation {
        Some(_) => scene.at(0).into_owned(),
        None => scene,
    })
}

fn film(c: &Ctx, film: &FilmFile) -> Result<Film, SceneError> {
    let side = |name: &str, v: i64| -> Result<u32, SceneError> {
        if v < 1 || v > MAX_IMAGE_SIDE as i64 {
            return Err(c.err(
                format!("film.{name}"),
                v,
                &format!("image side must be between 1 and {MAX_IMAGE_SIDE}"),
            ));
        }
        Ok(v as u32)
    };
    Ok(Film {
        width: side("width", film.width)?,
        height: side("height", film.height)?,
        exposure: c.positive("film.exposure", film.exposure, 1e30)?,
    })
}

fn camera(c: &Ctx, cam: &CameraFile) -> Result<CameraSpec, SceneError> {
    let position = c.vec3("camera.position", cam.position, MAX_COORD)?;
    let look_at = c.vec3("camera.look_at", cam.look_at, MAX_COORD)?;
    let up = c.vec3("camera.up", cam.up, MAX_COORD)?;
    let forward = look_at - position;
    if forward.length_squared() == 0.0 || !forward.length_squared().is_finite() {
        return Err(c.err(
            "camera.look_at",
            cam.look_at,
            "must differ from camera.position",
        ));
    }
    if forward.normalize().cross(up).length_squared() < 1e-12 {
        return Err(c.err(
            "camera.up",
            cam.up,
            "must not be zero or parallel to the view direction",
        ));
    }
    let (view_width, fov_y) = view(c, cam)?;
    Ok(CameraSpec {
        projection: cam.projection,
        position,
        look_at,
        up,
        view_width,
        fov_y,
    })
}

/// (view width, vertical field of view): each projection needs its own and refuses the
/// other's, which would otherwise be silently ignored.
fn view(c: &Ctx, cam: &CameraFile) -> Result<(f32, f32), SceneError> {
    match cam.projection {
        Projection::Orthographic => {
            if let Some(v) = cam.fov_y {
                return Err(c.err("camera.fov_y", v, "only a perspective camera has fov_y"));
            }
            let Some(w) = cam.view_width else {
                return Err(c.err(
                    "camera.view_width",
                    "missing",
                    "an orthographic camera needs view_width",
                ));
            };
            Ok((c.positive("camera.view_width", w, MAX_COORD)?, 0.0))
        }
        Projection::Perspective => {
            if let Some(v) = cam.view_width {
                return Err(c.err(
                    "camera.view_width",
                    v,
                    "only an orthographic camera has view_width",
                ));
            }
            let Some(fov) = cam.fov_y else {
                return Err(c.err(
                    "camera.fov_y",
                    "missing",
                    "a perspective camera needs fov_y (degrees)",
                ));
            };
            let fov32 = c.positive("camera.fov_y", fov, 1e30)?;
            if fov >= 180.0 {
                return Err(c.err(
                    "camera.fov_y",
                    fov,
                    "must lie strictly between 0 and 180 degrees",
                ));
            }
            Ok((0.0, fov32))
        }
    }
}

/// The file's point lights at frame 0 (pmfs unset).
fn point_lights(c: &Ctx, f: &SceneFile, light_scale: f32) -> Result<Vec<Light>, SceneError> {
    let mut lights = Vec::new();
    for (i, l) in f.lights.iter().enumerate() {
        let field = format!("lights[{i}]");
        let (position, shape) = crate::directional::place(c, &field, l)?;
        let color = c.vec3(&format!("{field}.color"), l.color, 1e30)?;
        for (k, ch) in l.color.iter().enumerate() {
            if *ch < 0.0 {
                return Err(c.err(format!("{field}.color[{k}]"), ch, "must not be negative"));
            }
        }
        let intensity = c.finite(&format!("{field}.intensity"), l.intensity, 1e30)?;
        if l.intensity < 0.0 {
            return Err(c.err(
                format!("{field}.intensity"),
                l.intensity,
                "must not be negative",
            ));
        }
        let rgb = color * intensity * light_scale;
        if !rgb.is_finite() {
            return Err(c.err(
                format!("{field}.intensity"),
                l.intensity,
                "colour * intensity * light_scale overflows f32",
            ));
        }
        lights.push(Light {
            position: position.into(),
            area: shape.area,
            emission: rgb.into(),
            edge1: shape.edge1,
            edge2: shape.edge2,
            ..Light::default()
        });
    }
    Ok(lights)
}

/// (field, its value, luminance) of each light of the file and emissive material, for
/// `emitters::weights_stay_finite`. The bound must hold at every frame: an animated light
/// counts at the largest colour and intensity of its keys. A directional light of
/// irradiance E counts as E max(floor^2, R^2 / 4): no less than a point light held at
/// `floor` (its target is at most E, without falloff) nor than its power E R^2 / 4 (which
/// the power sampler's pmf of every light divides by; `emitters::weights_stay_finite`).
fn brightest(
    f: &SceneFile,
    (points, floor): (&[Light], f64),
    animation: Option<&Animation>,
    light_scale: f32,
    emitter_bright: &[f64],
) -> Vec<(String, f64, f64)> {
    // As `emitters::light_power` takes a point light's.
    let luminance =
        |e: [f32; 3]| -> f64 { e.iter().zip(LUMINANCE).map(|(c, k)| (c * k) as f64).sum() };
    let bound_power: Vec<f64> = match animation {
        None => points.iter().map(|l| luminance(l.emission)).collect(),
        Some(a) => a
            .lights
            .iter()
            .map(|t| {
                let i = t
                    .tracks_intensity
                    .0
                    .iter()
                    .fold(t.intensity, |m, k| m.max(k.1));
                let col = t.tracks_color.0.iter().fold(t.color, |m, k| m.max(k.1));
                (col * i * light_scale).dot(glam::Vec3::from(LUMINANCE)) as f64
            })
            .collect(),
    };
    let mut bright: Vec<(String, f64, f64)> = bound_power
        .iter()
        .zip(points)
        .enumerate()
        .map(|(i, (&b, l))| {
            // -area = pi R^2 (`directional::aim`).
            let r2 = -l.area as f64 / std::f64::consts::PI;
            let b = match l.area < 0.0 {
                true => b * (floor * floor).max(r2 / 4.0),
                false => b,
            };
            let l = &f.lights[i];
            let (field, value) = culprit(
                &format!("lights[{i}]"),
                ("color", *l.color),
                ("intensity", Some(l.intensity)),
            );
            (field, value, b)
        })
        .collect();
    for ((name, m), &b) in f.materials.iter().zip(emitter_bright) {
        if b > 0.0 {
            let colour = m.emission.map_or([0.0; 3], |e| e.0);
            let strength = ("emission_strength", m.emission_strength);
            let (field, value) =
                culprit(&format!("materials.{name}"), ("emission", colour), strength);
            bright.push((field, value, b));
        }
    }
    bright
}

/// Which field a refusal of a too bright light names, with its value as written: of a
/// colour and the factor that multiplies it, the factor where it is given and at least
/// every channel, else the colour's largest channel, by its index (`emission = [1e30, 1,
/// 1]` is `emission[0]` = 1e30, not the `emission_strength` it does not give). The
/// brightness is linear in either, so the "at most" of the refusal holds for that value.
fn culprit(table: &str, colour: (&str, [f64; 3]), factor: (&str, Option<f64>)) -> (String, f64) {
    let c = colour.1;
    let k = (0..3).fold(0, |k, j| if c[j] > c[k] { j } else { k });
    match factor.1 {
        Some(s) if s >= c[k] => (format!("{table}.{}", factor.0), s),
        _ => (format!("{table}.{}[{k}]", colour.0), c[k]),
    }
}

/// What the steps of `validate` gathered.
struct Parts {
    film: Film,
    camera: CameraSpec,
    materials: Vec<Material>,
    textures: crate::textures::Textures,
    geometry: FrameGeometry,
    /// Every light with its pmf: the point lights, then the emissive triangles.
    lights: Vec<Light>,
    light_table: Vec<AliasEntry>,
    animation: Option<Animation>,
    assets: crate::asset::Resolved,
}

/// The scene at frame 0 as if it were still (its own previous frame); `Scene::at(0)`
/// then gives an animation its real frame 0.
fn assemble(path: &Path, p: Parts) -> Scene {
    // Buffers hold both trees when objects move, so size them for the largest frame.
    let (max_nodes, max_prims) = match &p.animation {
        Some(a) if a.moving_objects => (
            2 * a
                .geometry
                .iter()
                .map(|g| g.bvh.nodes.len())
                .max()
                .unwrap_or(0),
            2 * p.geometry.primitives.len(),
        ),
        _ => (p.geometry.bvh.nodes.len(), p.geometry.primitives.len()),
    };
    let n = p.lights.len();
    let alpha_mask = p.materials.iter().any(|m| m.alpha_cutoff > 0.0);
    let glossy = p.materials.iter().any(|m| m.roughness > 0.0);
    Scene {
        path: path.to_path_buf(),
        film: p.film,
        camera: p.camera,
        materials: p.materials,
        textures: p.textures.infos.clone(),
        texel_quads: p.textures.quads(),
        prim_uvs: p.geometry.uvs,
        prim_normals: p.geometry.normals,
        prim_colors: p.geometry.colors,
        alpha_mask,
        glossy,
        emitter_textures: p.geometry.emitter_textures.clone(),
        primitives: p.geometry.primitives,
        prim_objects: p.geometry.objects,
        objects: crate::motion::motions(&p.geometry.poses, &p.geometry.poses),
        prev_tree: None,
        max_nodes,
        max_prims,
        prev_lights: p.lights.clone(),
        light_tree: crate::light_tree::build(&p.lights, &p.geometry.emitter_textures),
        lights: p.lights,
        light_table: p.light_table,
        bvh: p.geometry.bvh,
        frame: 0,
        prev_camera: p.camera,
        light_links: (0..n.max(1) as u32)
            .map(|k| LightLink {
                to_current: if (k as usize) < n { k } else { NO_LIGHT },
                to_previous: if (k as usize) < n { k } else { NO_LIGHT },
            })
            .collect(),
        moved: Vec::new(),
        max_lights: n,
        base_camera: p.camera,
        animation: p.animation.map(std::sync::Arc::new),
        notes: p.assets.notes,
        light_sampler: p.assets.light_sampler,
    }
}
