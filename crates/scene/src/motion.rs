//! Rigid objects that move: each object's pose per frame, and each frame's primitives and
//! BVH (the objects' trees built once and joined per frame at load: `bvh::two_level`),
//! with the previous frame's beside them so that temporal reuse can trace the previous
//! frame's shadow rays exactly.

use crate::attributes::Attributes;
use crate::bvh::two_level::ObjectTrees;
use crate::bvh::Bvh;
use crate::track::Track;
use glam::{Affine3A, Mat3, Vec3};
use restir_frame::{
    EmitterTexture, Light, Material, MovedBox, ObjectMotion, PrimColors, PrimNormals, PrimObject,
    PrimUv, Primitive, PRIM_SPHERE,
};

/// Most primitives times frames an animation with moving objects may hold: every frame's
/// BVH and primitives are made at load and kept (about 112 bytes a primitive a frame: 470 MB at 2^22).
pub const MAX_MOVING_PRIMITIVE_FRAMES: u64 = 1 << 22;

/// A file object's keys: translation, and rotation about its centre (degrees about x,
/// then y, then z), relative to the file's geometry.
#[derive(Debug, Clone, Default)]
pub struct ObjectTracks {
    pub centre: Vec3,
    pub translation: Track<Vec3>,
    pub rotation: Track<Vec3>,
}

impl ObjectTracks {
    pub fn pose(&self, f: u32) -> Affine3A {
        let t = self.translation.linear(f, Vec3::ZERO);
        let r = self.rotation.linear(f, Vec3::ZERO) * (std::f32::consts::PI / 180.0);
        let rot =
            Mat3::from_rotation_z(r.z) * Mat3::from_rotation_y(r.y) * Mat3::from_rotation_x(r.x);
        Affine3A::from_translation(self.centre + t)
            * Affine3A::from_mat3(rot)
            * Affine3A::from_translation(-self.centre)
    }
}

/// One frame's geometry: primitives and their objects in BVH leaf order, the BVH, and
/// each object's pose.
#[derive(Clone)]
pub struct FrameGeometry {
    pub bvh: Bvh,
    pub primitives: Vec<Primitive>,
    pub objects: Vec<PrimObject>,
    /// Their texture coordinates, vertex normals and colours, in leaf order (each none
    /// where the scene has none of it).
    pub uvs: Vec<PrimUv>,
    pub normals: Vec<PrimNormals>,
    pub colors: Vec<PrimColors>,
    pub poses: Vec<Affine3A>,
    /// The emissive triangles, in file order (`emitters::emitters`): their light ids stay
    /// the same from frame to frame, as do the textured ones' entries.
    pub emitters: Vec<Light>,
    pub emitter_textures: Vec<EmitterTexture>,
    /// How long `bvh` took (ms): obvhs's build of a still scene, or with moving objects
    /// the frame's posing, refits and join (`bvh::two_level`).
    pub build_ms: f64,
}

/// Builds the BVH of `prims` (file order; `object[i]` is primitive i's object, `a` their
/// vertex attributes if there are any) and returns the primitives, their objects and
/// attributes in leaf order.
pub fn build(
    prims: Vec<Primitive>,
    object: &[u32],
    a: &Attributes,
    poses: Vec<Affine3A>,
    materials: &[Material],
) -> Result<FrameGeometry, String> {
    let t = std::time::Instant::now();
    let (bvh, _) = Bvh::build(prims.clone())?;
    let build_ms = t.elapsed().as_secs_f64() * 1e3;
    Ok(assemble(bvh, &prims, object, a, poses, materials, build_ms))
}

/// One frame's geometry around its BVH `bvh` over `prims` (file order).
fn assemble(
    bvh: Bvh,
    prims: &[Primitive],
    object: &[u32],
    a: &Attributes,
    poses: Vec<Affine3A>,
    materials: &[Material],
    build_ms: f64,
) -> FrameGeometry {
    let (emitters, emitter_textures) = crate::emitters::emitters(prims, materials, &a.uvs);
    let leaves = bvh
        .wide
        .as_ref()
        .map_or(&[][..], |b| &b.primitive_indices[..]);
    // A list in leaf order, empty where the scene has none of it.
    fn leaf_order<T: Copy>(leaves: &[u32], list: &[T]) -> Vec<T> {
        leaves
            .iter()
            .filter_map(|&i| list.get(i as usize))
            .copied()
            .collect()
    }
    let objects: Vec<u32> = leaf_order(leaves, object);
    FrameGeometry {
        primitives: leaf_order(leaves, prims),
        objects: objects
            .into_iter()
            .map(|object| PrimObject { object })
            .collect(),
        uvs: leaf_order(leaves, &a.uvs),
        normals: leaf_order(leaves, &a.normals),
        colors: leaf_order(leaves, &a.colors),
        bvh,
        poses,
        emitters,
        emitter_textures,
        build_ms,
    }
}

/// Every frame's geometry: the objects' trees built once (`ObjectTrees`, at frame 0's
/// poses, in `trees_ms`), each frame's BVH those trees refitted and joined.
pub fn animation_geometry(
    base: &[Primitive],
    object: &[u32],
    a: &Attributes,
    tracks: &[ObjectTracks],
    frames: u32,
    materials: &[Material],
    trees_ms: &mut f64,
) -> Result<Vec<FrameGeometry>, String> {
    let t = std::time::Instant::now();
    let moves: Vec<bool> = tracks
        .iter()
        .map(|k| (1..frames).any(|f| k.pose(f) != k.pose(0)))
        .collect();
    // The animation's bounds, so that one pad holds for every frame's boxes.
    let bounds: Vec<_> = (0..frames)
        .map(|f| frame_bounds(&posed_primitives(base, object, &poses(tracks, f))))
        .collect();
    let first_bounds = bounds.first().copied().unwrap_or(frame_bounds(&[]));
    let all = bounds
        .iter()
        .fold(first_bounds, |(lo, hi), b| (lo.min(b.0), hi.max(b.1)));
    let first = posed_primitives(base, object, &poses(tracks, 0));
    let trees = ObjectTrees::build(&first, object, &moves, crate::bvh::scale_pad(all));
    *trees_ms = t.elapsed().as_secs_f64() * 1e3;
    (0..frames)
        .map(|f| {
            let t = std::time::Instant::now();
            let (poses, prims, moved) = posed(base, object, a, tracks, f);
            let bvh = trees
                .frame(&prims, bounds[f as usize])
                .map_err(|e| format!("frame {f}: {e}"))?;
            let ms = t.elapsed().as_secs_f64() * 1e3;
            Ok(assemble(bvh, &prims, object, &moved, poses, materials, ms))
        })
        .collect()
}

/// The union of `prims`' corners (zero without primitives, as `Bvh::bounds`).
fn frame_bounds(prims: &[Primitive]) -> (glam::Vec3A, glam::Vec3A) {
    match prims.is_empty() {
        true => (glam::Vec3A::ZERO, glam::Vec3A::ZERO),
        false => crate::bvh::corner_bounds(prims),
    }
}

/// Frame f's poses, primitives (file order) and attributes: every file primitive moved by
/// its object's pose.
fn posed(
    base: &[Primitive],
    object: &[u32],
    a: &Attributes,
    tracks: &[ObjectTracks],
    f: u32,
) -> (Vec<Affine3A>, Vec<Primitive>, Attributes) {
    let poses = poses(tracks, f);
    let prims = posed_primitives(base, object, &poses);
    // A pose is rigid: it turns normals as it turns edges.
    let normals = a
        .normals
        .iter()
        .zip(object)
        .map(|(n, &o)| {
            let m = &poses[o as usize];
            let turn = |v: [f32; 3]| m.transform_vector3(Vec3::from(v)).into();
            PrimNormals {
                n0: turn(n.n0),
                n1: turn(n.n1),
                n2: turn(n.n2),
                ..*n
            }
        })
        .collect();
    let moved = Attributes {
        normals,
        ..a.clone()
    };
    (poses, prims, moved)
}

fn poses(tracks: &[ObjectTracks], f: u32) -> Vec<Affine3A> {
    tracks.iter().map(|t| t.pose(f)).collect()
}

/// Every file primitive moved by its object's pose.
fn posed_primitives(base: &[Primitive], object: &[u32], poses: &[Affine3A]) -> Vec<Primitive> {
    base.iter()
        .zip(object)
        .map(|(p, &o)| {
            let m = &poses[o as usize];
            let mut q = *p;
            q.p = m.transform_point3(Vec3::from(p.p)).into();
            if p.kind != PRIM_SPHERE {
                q.u = m.transform_vector3(Vec3::from(p.u)).into();
                q.v = m.transform_vector3(Vec3::from(p.v)).into();
            }
            q
        })
        .collect()
}

/// previous pose * current pose^-1, per object: where a point of the object was.
pub fn motions(current: &[Affine3A], previous: &[Affine3A]) -> Vec<ObjectMotion> {
    current
        .iter()
        .zip(previous)
        .map(|(c, p)| {
            let m = glam::Mat4::from(*p * c.inverse());
            ObjectMotion {
                row0: m.row(0).into(),
                row1: m.row(1).into(),
                row2: m.row(2).into(),
            }
        })
        .collect()
}

/// More moved objects than this share one box (their union), so that the temporal pass's
/// test stays a short loop.
pub const MAX_MOVED_BOXES: usize = 64;

/// The bounds, around both poses, of each object whose pose differs between frames `prev`
/// and `cur`: a shadow ray that meets none of them (widened by the ray's offset, at the
/// test), between a surface and a light that are where they were, sees what it saw.
pub fn moved_bounds(cur: &FrameGeometry, prev: &FrameGeometry) -> Vec<MovedBox> {
    let moved: Vec<bool> = cur
        .poses
        .iter()
        .zip(&prev.poses)
        .map(|(a, b)| a != b)
        .collect();
    let mut boxes: Vec<Option<obvhs::aabb::Aabb>> = vec![None; moved.len()];
    for g in [cur, prev] {
        for (p, o) in g.primitives.iter().zip(&g.objects) {
            let o = o.object as usize;
            if moved[o] {
                let b = crate::bvh::primitive_aabb(p);
                boxes[o] = Some(boxes[o].map_or(b, |a| a.union(&b)));
            }
        }
    }
    let mut boxes: Vec<_> = boxes.into_iter().flatten().collect();
    if boxes.len() > MAX_MOVED_BOXES {
        let all = boxes.iter().fold(boxes[0], |a, b| a.union(b));
        boxes = vec![all];
    }
    boxes
        .iter()
        .map(|b| MovedBox {
            min: Vec3::from(b.min).into(),
            max: Vec3::from(b.max).into(),
            ..Default::default()
        })
        .collect()
}

/// Where point x of an object with motion m was in the previous frame.
pub fn object_motion_apply(m: &ObjectMotion, x: Vec3) -> Vec3 {
    let h = x.extend(1.0);
    Vec3::new(
        glam::Vec4::from(m.row0).dot(h),
        glam::Vec4::from(m.row1).dot(h),
        glam::Vec4::from(m.row2).dot(h),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn poses_turn_about_the_centre_and_motions_undo_them() {
        let t = ObjectTracks {
            centre: Vec3::new(1.0, 0.0, 0.0),
            translation: Track(vec![(0, Vec3::ZERO), (4, Vec3::new(0.0, 4.0, 0.0))]),
            rotation: Track(vec![(0, Vec3::ZERO), (4, Vec3::new(0.0, 0.0, 90.0))]),
        };
        // The centre only translates; a point one unit off it turns with the rotation.
        assert!(
            (t.pose(4).transform_point3(Vec3::new(1.0, 0.0, 0.0)) - Vec3::new(1.0, 4.0, 0.0))
                .length()
                < 1e-5
        );
        assert!(
            (t.pose(4).transform_point3(Vec3::new(2.0, 0.0, 0.0)) - Vec3::new(1.0, 5.0, 0.0))
                .length()
                < 1e-5
        );
        let (cur, prev) = (t.pose(3), t.pose(2));
        let m = motions(&[cur], &[prev]);
        let x0 = Vec3::new(2.5, -1.0, 0.3);
        let back = object_motion_apply(&m[0], cur.transform_point3(x0));
        assert!((back - prev.transform_point3(x0)).length() < 1e-5);
    }
}
