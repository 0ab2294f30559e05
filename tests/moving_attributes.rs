//! Vertex attributes under motion: a turning mesh turns its normals, every frame's
//! triangles keep their own attributes in that frame's BVH order, and a large moving
//! textured mesh renders on the GPU.

mod common;
use common::*;
use glam::DVec3;
use restir_frame::*;

/// An orthographic camera looking down -z at the square [-2, 2]^2, 8 x 8 pixels.
const HEAD: &str = "[film]\nwidth = 8\nheight = 8\nexposure = 1.0
[camera]\nprojection = \"orthographic\"\nposition = [0.0, 0.0, 10.0]\nlook_at = [0.0, 0.0, 0.0]
up = [0.0, 1.0, 0.0]\nview_width = 4.0
[materials.m]\nalbedo = [0.5, 0.5, 0.5]
[[lights]]\nposition = [0.0, 0.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\nintensity = 1.0
";

/// A mesh turned by its keys turns its normals: at frame 1 a quarter turn about z.
#[test]
fn a_turning_mesh_turns_its_normals() {
    let text = format!(
        "{HEAD}[animation]\nframes = 2\n[[meshes]]\npositions = [[-1.0, -1.0, 0.0], [1.0, -1.0, 0.0], [0.0, 1.0, 0.0]]
triangles = [[0, 1, 2]]\nnormals = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]\nmaterial = \"m\"
keys = [{{ frame = 0, rotation = [0.0, 0.0, 0.0] }}, {{ frame = 1, rotation = [0.0, 0.0, 90.0] }}]\n"
    );
    let s = scene_from(&text);
    let at = |f: u32| DVec3::from(s.at(f).prim_normals[0].n0.map(f64::from));
    assert!((at(0) - DVec3::X).length() < 1e-6, "{}", at(0));
    assert!((at(1) - DVec3::Y).length() < 1e-6, "{}", at(1));
}

/// In every frame of a scene whose textured mesh moves, each triangle's vertex normals
/// are its own, turned with it: BoxTextured's normals are its faces' normals, so each
/// primitive's (in that frame's BVH order) must lie along its edges' cross product.
#[test]
fn moving_meshes_keep_each_triangles_attributes_with_it() {
    let s = scene("scenes/moving_textured.toml");
    for f in [0, 5, 11] {
        let at = s.at(f);
        // Texture coordinates for both trees (rays test alpha in either), normals for
        // the current one (the G-buffer's).
        assert_eq!(at.prim_uvs.len(), at.primitives.len());
        let current = at.prev_tree.as_ref().map(|t| t.prim_offset as usize);
        assert_eq!(Some(at.prim_normals.len()), current);
        let mut checked = 0;
        for (p, n) in at.primitives.iter().zip(&at.prim_normals) {
            if n.n0 == [0.0; 3] || p.kind != PRIM_TRIANGLE {
                continue;
            }
            let face = DVec3::from(p.u.map(f64::from))
                .cross(DVec3::from(p.v.map(f64::from)))
                .normalize();
            for c in [n.n0, n.n1, n.n2] {
                let c = DVec3::from(c.map(f64::from));
                assert!(c.dot(face).abs() > 0.999, "frame {f}: {c} against {face}");
            }
            checked += 1;
        }
        assert_eq!(checked, 12, "frame {f}: the box's 12 triangles");
    }
}

/// A moving textured mesh of 1,250 triangles renders on the GPU: its texture coordinates
/// for both trees (2,500 entries) take two rows of their texel table, whose every frame's
/// upload must fit the table as created.
#[test]
fn a_large_moving_textured_mesh_renders_on_the_gpu() {
    let dir = tmp("large-moving-textured");
    common::textures::write_png(&dir.join("tex.png"));
    let n = 25;
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let (u, v) = (i as f64 / n as f64, j as f64 / n as f64);
            positions.push(format!("[{:?}, {:?}, 0.0]", 4.0 * u - 2.0, 2.0 - 4.0 * v));
            uvs.push(format!("[{u:?}, {v:?}]"));
        }
    }
    let mut triangles = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let k = j * (n + 1) + i;
            triangles.push(format!("[{k}, {}, {}]", k + 1, k + n + 1));
            triangles.push(format!("[{}, {}, {}]", k + 1, k + n + 2, k + n + 1));
        }
    }
    let text = format!(
        "{}[materials.t]\nalbedo = [0.5, 0.5, 0.5]\ntexture = \"tex.png\"\n[animation]\nframes = 3\n[[meshes]]\npositions = [{}]\ntriangles = [{}]\nuvs = [{}]\nmaterial = \"t\"\nkeys = [{{ frame = 0, translation = [0.0, 0.0, 0.0] }}, {{ frame = 2, translation = [0.5, 0.0, 0.0] }}]\n",
        HEAD,
        positions.join(", "),
        triangles.join(", "),
        uvs.join(", ")
    );
    std::fs::write(dir.join("s.toml"), text).unwrap();
    let scene = dir.join("s.toml");
    let out = dir.join("out");
    let o = restir(&[
        "--scene",
        scene.to_str().unwrap(),
        "--frames",
        "3",
        "--size",
        "32x32",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    std::fs::remove_dir_all(&dir).unwrap();
}
