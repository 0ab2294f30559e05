//! The scene file (TOML, documented in `docs/scene-format.md`) and its validation.
//! Every error names the file, the field and the value; nothing here panics on input.

use crate::camera::{CameraSpec, Projection};
use crate::error::{Ctx, SceneError};
use crate::format::*;
use crate::model::{Film, Scene};
use glam::Vec3;
use restir_frame::*;
use std::path::Path;

/// Largest coordinate accepted for geometry and lights: obvhs's builders fail on 1e20
/// and squared distances must stay finite in f32.
pub const MAX_COORD: f64 = 1e15;
pub const MAX_IMAGE_SIDE: u32 = 16384;
pub(crate) fn validate(path: &Path, mut f: SceneFile) -> Result<Scene, SceneError> {
    let c = Ctx { file: path };
    crate::asset::resolve(&c, &mut f)?;
    let light_scale = match f.light_scale {
        Some(s) => c.positive("light_scale", s, 1e30)?,
        None => 1.0,
    };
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
    let film = Film {
        width: side("width", f.film.width)?,
        height: side("height", f.film.height)?,
        exposure: c.positive("film.exposure", f.film.exposure, 1e30)?,
    };

    let cam = &f.camera;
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
    let (view_width, fov_y) = match cam.projection {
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
            (c.positive("camera.view_width", w, MAX_COORD)?, 0.0)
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
            (0.0, fov32)
        }
    };
    let camera = CameraSpec {
        projection: cam.projection,
        position,
        look_at,
        up,
        view_width,
        fov_y,
    };

    let (materials, material_ids) = crate::materials::materials(&c, &f, light_scale)?;
    let material = |field: String, name: &str| -> Result<u32, SceneError> {
        material_ids.get(name).copied().ok_or_else(|| {
            let known: Vec<&str> = material_ids.keys().map(|s| s.as_str()).collect();
            c.err(
                field,
                name,
                &format!("no such material (defined: {})", known.join(", ")),
            )
        })
    };

    let mut prims = Vec::new();
    for (i, s) in f.spheres.iter().enumerate() {
        let field = format!("spheres[{i}]");
        let m = material(format!("{field}.material"), &s.material)?;
        if materials[m as usize].emission != [0.0; 3] {
            return Err(c.err(
                format!("{field}.material"),
                &s.material,
                "emissive spheres are not supported (emitters are triangles and quads)",
            ));
        }
        prims.push(Primitive {
            p: c.vec3(&format!("{field}.center"), s.center, MAX_COORD)?
                .into(),
            kind: PRIM_SPHERE,
            u: [0.0; 3],
            material: m,
            v: [0.0; 3],
            radius: c.positive(&format!("{field}.radius"), s.radius, MAX_COORD)?,
        });
    }
    for (i, q) in f.quads.iter().enumerate() {
        let field = format!("quads[{i}]");
        let u = c.vec3(&format!("{field}.edge_u"), q.edge_u, MAX_COORD)?;
        let v = c.vec3(&format!("{field}.edge_v"), q.edge_v, MAX_COORD)?;
        let n = u.cross(v);
        if !(n.length_squared() > 0.0) || !n.length_squared().is_finite() {
            return Err(c.err(
                format!("{field}.edge_v"),
                q.edge_v,
                "edge_u and edge_v must span a parallelogram of non-zero area whose squared area is finite in f32 (below 3e38)",
            ));
        }
        let o = c.vec3(&format!("{field}.origin"), q.origin, MAX_COORD)?;
        for (k, corner) in [o + u, o + v, o + u + v].iter().enumerate() {
            if corner.abs().max_element() as f64 > MAX_COORD {
                return Err(c.err(
                    format!("{field}.edge_u"),
                    q.edge_u,
                    &format!("corner {k} lies beyond {MAX_COORD:e}"),
                ));
            }
        }
        prims.push(Primitive {
            p: o.into(),
            kind: PRIM_QUAD,
            u: u.into(),
            material: material(format!("{field}.material"), &q.material)?,
            v: v.into(),
            radius: 0.0,
        });
    }

    for (i, m) in f.meshes.iter().enumerate() {
        let field = format!("meshes[{i}]");
        let given = match &m.material {
            Some(name) => Some(material(format!("{field}.material"), name)?),
            None if m.triangle_materials.is_empty() => {
                return Err(c.err(
                    format!("{field}.material"),
                    "missing",
                    "a mesh needs a material (a glTF file's own are used when it has none)",
                ))
            }
            None => None,
        };
        let mut positions = Vec::with_capacity(m.positions.len());
        for (k, p) in m.positions.iter().enumerate() {
            positions.push(c.vec3(&format!("{field}.positions[{k}]"), *p, MAX_COORD)?);
        }
        for (t, tri) in m.triangles.iter().enumerate() {
            let mut v = [Vec3::ZERO; 3];
            for (k, &idx) in tri.iter().enumerate() {
                if idx < 0 || idx as usize >= positions.len() {
                    return Err(c.err(
                        format!("{field}.triangles[{t}][{k}]"),
                        idx,
                        &format!("no such vertex (the mesh has {})", positions.len()),
                    ));
                }
                v[k] = positions[idx as usize];
            }
            let material = match given {
                Some(id) => id,
                None => material(format!("{field}.file"), &m.triangle_materials[t])?,
            };
            // Zero-area triangles are kept: they are never hit (docs/numerics.md).
            prims.push(Primitive {
                p: v[0].into(),
                kind: PRIM_TRIANGLE,
                u: (v[1] - v[0]).into(),
                material,
                v: (v[2] - v[0]).into(),
                radius: 0.0,
            });
        }
    }

    let mut lights = Vec::new();
    for (i, l) in f.lights.iter().enumerate() {
        let field = format!("lights[{i}]");
        let position = c.vec3(&format!("{field}.position"), l.position, MAX_COORD)?;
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
            emission: rgb.into(),
            ..Light::default()
        });
    }

    if let Some((first, count)) = crate::bvh::crowded(&prims) {
        let n = (f.spheres.len(), f.quads.len());
        let field = if first < n.0 {
            format!("spheres[{first}]")
        } else if first < n.0 + n.1 {
            format!("quads[{}]", first - n.0)
        } else {
            let mut t = first - n.0 - n.1;
            let mut m = 0;
            while t >= f.meshes[m].triangles.len() {
                t -= f.meshes[m].triangles.len();
                m += 1;
            }
            format!("meshes[{m}].triangles[{t}]")
        };
        return Err(c.err(
            field,
            count,
            &format!(
                "{count} primitives share this one's bounding box; a BVH cannot separate them (at most {} may)",
                crate::bvh::MAX_COINCIDENT
            ),
        ));
    }
    let emitter_bright = crate::emitters::brightest_triangles(&prims, &materials);
    let mut animation = crate::keys::validate_animation(&c, &f, &camera, light_scale)?;
    let geometry = crate::motion::scene_geometry(&c, &f, prims, &materials, animation.as_mut())?;
    if let Some(a) = animation.as_mut() {
        if !a.moving_objects {
            a.emitters = geometry.emitters.clone();
        }
    }
    let (max_nodes, max_prims) = match &animation {
        Some(a) if a.moving_objects => (
            2 * a
                .geometry
                .iter()
                .map(|g| g.bvh.nodes.len())
                .max()
                .unwrap_or(0),
            2 * geometry.primitives.len(),
        ),
        _ => (geometry.bvh.nodes.len(), geometry.primitives.len()),
    };
    let points = lights.len();
    lights.extend_from_slice(&geometry.emitters);
    let power = crate::emitters::light_power(&lights);
    // The bound must hold at every frame: each light at the largest colour and intensity
    // of its keys.
    let bound_power: Vec<f64> = match &animation {
        None => power[..points].to_vec(),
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
        .enumerate()
        .map(|(i, &b)| (format!("lights[{i}].intensity"), f.lights[i].intensity, b))
        .collect();
    for ((name, m), &b) in f.materials.iter().zip(&emitter_bright) {
        if b > 0.0 {
            let strength = m.emission_strength.unwrap_or(1.0);
            bright.push((format!("materials.{name}.emission_strength"), strength, b));
        }
    }
    let floor = match &animation {
        None => crate::emitters::falloff_floor(&lights, &camera),
        Some(a) => (0..a.frames)
            .map(|f| crate::emitters::falloff_floor(&a.lights(f).0, &a.camera_at(&camera, f)))
            .fold(f64::INFINITY, f64::min),
    };
    crate::emitters::weights_stay_finite(&c, &bright, lights.len(), floor)?;
    let (light_table, pmf) = crate::lights::alias_table(&power);
    let mut lights = lights;
    for (l, p) in lights.iter_mut().zip(pmf) {
        l.pmf = p;
    }
    let n = lights.len();
    let scene = Scene {
        path: path.to_path_buf(),
        film,
        camera,
        materials,
        primitives: geometry.primitives,
        prim_objects: geometry.objects,
        objects: crate::motion::motions(&geometry.poses, &geometry.poses),
        prev_tree: None,
        max_nodes,
        max_prims,
        prev_lights: lights.clone(),
        lights,
        light_table,
        bvh: geometry.bvh,
        frame: 0,
        prev_camera: camera,
        light_links: (0..n.max(1) as u32)
            .map(|k| LightLink {
                to_current: if (k as usize) < n { k } else { NO_LIGHT },
                to_previous: if (k as usize) < n { k } else { NO_LIGHT },
            })
            .collect(),
        moved: Vec::new(),
        max_lights: n,
        base_camera: camera,
        animation: animation.map(std::sync::Arc::new),
    };
    Ok(match scene.animation {
        Some(_) => scene.at(0).into_owned(),
        None => scene,
    })
}
