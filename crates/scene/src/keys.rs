//! The scene file's animation checked (every error names the field and the value) and
//! turned into tracks (`animation`).

use crate::animation::*;
use crate::camera::{CameraSpec, Projection};
use crate::error::{Ctx, SceneError};
use crate::format::*;
use crate::limits::MAX_COORD;
use crate::motion::ObjectTracks;
use glam::Vec3;

pub(crate) fn validate_animation(
    c: &Ctx,
    f: &SceneFile,
    camera: &CameraSpec,
    light_scale: f32,
) -> Result<Option<Animation>, SceneError> {
    let Some(a) = &f.animation else {
        return unanimated(c, f).map(|()| None);
    };
    if a.frames < 1 || a.frames > MAX_ANIMATION_FRAMES as i64 {
        return Err(c.err(
            "animation.frames",
            a.frames,
            &format!("must lie between 1 and {MAX_ANIMATION_FRAMES}"),
        ));
    }
    let k = Frames {
        c,
        frames: a.frames as u32,
    };
    let ct = camera_tracks(&k, &f.camera.keys, camera.projection)?;
    let mut lights = Vec::with_capacity(f.lights.len());
    for (i, l) in f.lights.iter().enumerate() {
        lights.push(light_tracks(&k, &format!("lights[{i}]"), l, light_scale)?);
    }
    let objects = object_tracks(&k, f)?;
    let anim = Animation {
        frames: k.frames,
        shuffle_lights: a.shuffle_lights,
        camera: ct,
        light_scale,
        lights,
        moving_objects: object_fields(f).any(|(_, k)| !k.is_empty()),
        objects,
        geometry: Vec::new(),
        object_trees_ms: 0.0,
        emitters: Vec::new(),
    };
    camera_path(c, &anim, camera)?;
    Ok(Some(anim))
}

/// A file without an [animation] table: keys and present ranges would have no frame
/// count to be checked against, so they are refused rather than ignored.
fn unanimated(c: &Ctx, f: &SceneFile) -> Result<(), SceneError> {
    if let Some(field) = object_fields(f).find(|(_, keys)| !keys.is_empty()) {
        return Err(c.err(
            format!("{}.keys", field.0),
            "given",
            "keys need an [animation] table with its frame count",
        ));
    }
    let keyed = f
        .lights
        .iter()
        .position(|l| !l.keys.is_empty() || l.present.is_some());
    let field = match keyed {
        _ if !f.camera.keys.is_empty() => "camera.keys".to_string(),
        Some(i) if f.lights[i].keys.is_empty() => format!("lights[{i}].present"),
        Some(i) => format!("lights[{i}].keys"),
        None => return Ok(()),
    };
    Err(c.err(
        field,
        "given",
        "keys and present need an [animation] table with its frame count",
    ))
}

/// The animation's frame count, against which every key's frame is checked.
struct Frames<'a> {
    c: &'a Ctx<'a>,
    frames: u32,
}

impl Frames<'_> {
    /// Frame `v` checked: in range and, given the frame before it, after that one.
    fn frame(&self, field: String, v: i64, after: Option<u32>) -> Result<u32, SceneError> {
        let frames = self.frames;
        if v < 0 || v >= frames as i64 {
            return Err(self.c.err(
                field,
                v,
                &format!(
                    "must lie in 0..={} (animation.frames = {frames})",
                    frames - 1
                ),
            ));
        }
        if after.is_some_and(|p| v as u32 <= p) {
            return Err(self.c.err(
                field,
                v,
                "keys must come in increasing frame order, each frame once",
            ));
        }
        Ok(v as u32)
    }

    /// The keys of `owner` with their checked frames (in range, increasing, each once).
    fn keyed<'k, K>(
        &self,
        owner: &str,
        keys: &'k [K],
        frame: impl Fn(&K) -> i64,
    ) -> Result<Vec<(usize, &'k K, u32)>, SceneError> {
        let mut last = None;
        let mut out = Vec::with_capacity(keys.len());
        for (k, key) in keys.iter().enumerate() {
            let fr = self.frame(format!("{owner}.keys[{k}].frame"), frame(key), last)?;
            last = Some(fr);
            out.push((k, key, fr));
        }
        Ok(out)
    }
}

fn camera_tracks(
    k: &Frames,
    keys: &[CameraKeyFile],
    projection: Projection,
) -> Result<CameraTracks, SceneError> {
    let c = k.c;
    let mut ct = CameraTracks::default();
    for (n, key, fr) in k.keyed("camera", keys, |k| k.frame)? {
        let field = format!("camera.keys[{n}]");
        let v3 = |name: &str, v: Option<F3>| -> Result<Option<Vec3>, SceneError> {
            v.map(|v| c.vec3(&format!("{field}.{name}"), v, MAX_COORD))
                .transpose()
        };
        if let Some(p) = v3("position", key.position)? {
            ct.position.0.push((fr, p));
        }
        if let Some(p) = v3("look_at", key.look_at)? {
            ct.look_at.0.push((fr, p));
        }
        if let Some(p) = v3("up", key.up)? {
            ct.up.0.push((fr, p));
        }
        view_key(c, &field, key, projection, fr, &mut ct)?;
    }
    Ok(ct)
}

/// A camera key's view width or field of view: only the projection's own, as in the
/// camera table.
fn view_key(
    c: &Ctx,
    field: &str,
    key: &CameraKeyFile,
    projection: Projection,
    fr: u32,
    ct: &mut CameraTracks,
) -> Result<(), SceneError> {
    let ortho = projection == Projection::Orthographic;
    if let Some(w) = key.view_width {
        if !ortho {
            return Err(c.err(
                format!("{field}.view_width"),
                w,
                "only an orthographic camera has view_width",
            ));
        }
        let w = c.positive(&format!("{field}.view_width"), w, MAX_COORD)?;
        ct.view_width.0.push((fr, w));
    }
    if let Some(v) = key.fov_y {
        let name = format!("{field}.fov_y");
        if ortho {
            return Err(c.err(name, v, "only a perspective camera has fov_y"));
        }
        let fov = c.positive(&name, v, 1e30)?;
        if v >= 180.0 {
            return Err(c.err(name, v, "must lie strictly between 0 and 180 degrees"));
        }
        ct.fov_y.0.push((fr, fov));
    }
    Ok(())
}

/// One light's tracks: its keys, then the frames it is present in.
fn light_tracks(
    k: &Frames,
    field: &str,
    l: &LightFile,
    light_scale: f32,
) -> Result<LightTracks, SceneError> {
    let c = k.c;
    let (position, shape) = crate::directional::place(c, field, l)?;
    let mut t = LightTracks {
        position,
        color: c.vec3(&format!("{field}.color"), l.color, 1e30)?,
        intensity: l.intensity as f32,
        tracks_position: Track::default(),
        tracks_color: Track::default(),
        tracks_intensity: Track::default(),
        present: Vec::new(),
        shape,
    };
    for (n, key, fr) in k.keyed(field, &l.keys, |k| k.frame)? {
        light_key(
            c,
            &format!("{field}.keys[{n}]"),
            key,
            fr,
            &mut t,
            light_scale,
        )?;
    }
    if let Some(ranges) = &l.present {
        t.present = present(k, field, ranges)?;
    }
    Ok(t)
}

fn light_key(
    c: &Ctx,
    field: &str,
    key: &LightKeyFile,
    fr: u32,
    t: &mut LightTracks,
    light_scale: f32,
) -> Result<(), SceneError> {
    if let Some(p) = key.position {
        let p = c.vec3(&format!("{field}.position"), p, MAX_COORD)?;
        t.tracks_position.0.push((fr, p));
    }
    if let Some(col) = key.color {
        let v = c.vec3(&format!("{field}.color"), col, 1e30)?;
        if let Some(k) = (0..3).find(|&k| v[k] < 0.0) {
            return Err(c.err(
                format!("{field}.color[{k}]"),
                col[k],
                "must not be negative",
            ));
        }
        t.tracks_color.0.push((fr, v));
    }
    if let Some(v) = key.intensity {
        let name = format!("{field}.intensity");
        let x = c.finite(&name, v, 1e30)?;
        if v < 0.0 {
            return Err(c.err(name, v, "must not be negative"));
        }
        t.tracks_intensity.0.push((fr, x));
    }
    // A key may change colour or intensity alone: the product with the other's latest
    // value is what must stay finite.
    let colour = t.tracks_color.0.last().map_or(t.color, |k| k.1);
    let rgb = colour * t.tracks_intensity.0.last().map_or(t.intensity, |k| k.1) * light_scale;
    if !rgb.is_finite() {
        return Err(c.err(
            field,
            "colour * intensity",
            "colour * intensity * light_scale overflows f32",
        ));
    }
    Ok(())
}

/// A light's `present` ranges: [first, last] frames, in order and not overlapping.
fn present(k: &Frames, field: &str, ranges: &[Vec<i64>]) -> Result<Vec<(u32, u32)>, SceneError> {
    let c = k.c;
    let mut present = Vec::new();
    let mut after: Option<u32> = None;
    for (n, r) in ranges.iter().enumerate() {
        let name = format!("{field}.present[{n}]");
        let &[a, b] = r.as_slice() else {
            return Err(c.err(name, r, "a range is [first, last]: two frame numbers"));
        };
        let a = k.frame(name.clone(), a, after)?;
        let b = k.frame(name.clone(), b, None)?;
        if b < a {
            return Err(c.err(name, r, "the last frame comes before the first"));
        }
        after = Some(b);
        present.push((a, b));
    }
    if present.is_empty() {
        return Err(c.err(
            format!("{field}.present"),
            "[]",
            "a light present in no frame",
        ));
    }
    Ok(present)
}

fn object_tracks(k: &Frames, f: &SceneFile) -> Result<Vec<ObjectTracks>, SceneError> {
    let c = k.c;
    let mut objects = Vec::new();
    for (field, keys, centre) in object_fields(f)
        .zip(centres(f))
        .map(|((n, k), c)| (n, k, c))
    {
        let mut t = ObjectTracks {
            centre,
            ..Default::default()
        };
        for (n, key, fr) in k.keyed(&field, keys, |k| k.frame)? {
            let field = format!("{field}.keys[{n}]");
            if let Some(v) = key.translation {
                let v = c.vec3(&format!("{field}.translation"), v, MAX_COORD)?;
                t.translation.0.push((fr, v));
            }
            if let Some(v) = key.rotation {
                let v = c.vec3(&format!("{field}.rotation"), v, 1e6)?;
                t.rotation.0.push((fr, v));
            }
        }
        objects.push(t);
    }
    Ok(objects)
}

/// The interpolated camera at every frame: keys that are each valid may still bring
/// the position onto look_at, or up along the view, between them.
fn camera_path(c: &Ctx, anim: &Animation, camera: &CameraSpec) -> Result<(), SceneError> {
    for fr in 0..anim.frames {
        let cam = anim.camera_at(camera, fr);
        let forward = cam.look_at - cam.position;
        let at = format!("frame {fr}");
        if !(forward.length_squared() > 0.0 && forward.length_squared().is_finite()) {
            return Err(c.err("camera.keys", at, "the camera's position meets its look_at"));
        }
        if forward.normalize().cross(cam.up).length_squared() < 1e-12 {
            return Err(c.err(
                "camera.keys",
                at,
                "up is zero or parallel to the view direction",
            ));
        }
    }
    Ok(())
}

/// Every file object (spheres, quads, meshes, in that order: an object's number) with
/// its field name and keys.
fn object_fields(f: &SceneFile) -> impl Iterator<Item = (String, &Vec<ObjectKeyFile>)> {
    let s = f
        .spheres
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("spheres[{i}]"), &o.keys));
    let q = f
        .quads
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("quads[{i}]"), &o.keys));
    let m = f
        .meshes
        .iter()
        .enumerate()
        .map(|(i, o)| (format!("meshes[{i}]"), &o.keys));
    s.chain(q).chain(m)
}

/// The centre each object turns about: a sphere's centre, a quad's middle, a mesh's mean
/// vertex (the file's numbers, checked before).
fn centres(f: &SceneFile) -> impl Iterator<Item = Vec3> + '_ {
    let v = |a: &F3| Vec3::new(a[0] as f32, a[1] as f32, a[2] as f32);
    let s = f.spheres.iter().map(move |o| v(&o.center));
    let q = f
        .quads
        .iter()
        .map(move |o| v(&o.origin) + 0.5 * (v(&o.edge_u) + v(&o.edge_v)));
    let m = f
        .meshes
        .iter()
        .map(move |o| o.positions.iter().map(v).sum::<Vec3>() / o.positions.len().max(1) as f32);
    s.chain(q).chain(m)
}
