#!/usr/bin/env python3
"""Convert a restir scene (TOML, docs/scene-format.md) to a Mitsuba 3 scene.

Usage:
    scripts/mitsuba/convert.py SCENE.toml [--size WxH] [--frame F] [--spp N]
                               [--mesh-dir DIR] > scene.xml

Writes Mitsuba 3 XML to standard output; the triangle geometry goes to binary PLY files
in --mesh-dir (default out/mitsuba/meshes/<scene name>), named in the XML by absolute
path. From Python, `convert.mitsuba_dict(path, ...)` gives the same scene as a dict for
`mi.load_dict` (to_world as 4x4 row-major lists: pass it through `for_load_dict`).

What is converted, and how (each as restir computes it, crates/scene/src):
  * spheres: the `sphere` shape; quads (origin, edge_u, edge_v) as two triangles
    (o, o+u, o+u+v), (o, o+u+v, o+v), facing u x v; inline meshes (positions,
    triangles) and Wavefront OBJ meshes (`file` = *.obj, read here: every face, fan-
    triangulated as tobj does, placed by scale, then rotation x, y, z, then
    translation; without a `material`, its `mtllib` materials' `Kd` and `Ke`, named
    FILE#INDEX as restir names them). All triangle geometry of one material goes into one PLY mesh, with
    face normals, or with vertex normals where a mesh brings them (`normals`, OBJ `vn`,
    glTF NORMAL), which restir interpolates too; it also keeps them on the triangle's
    seen side and within MIN_SHADING_COS = 0.1 of its normal, Mitsuba does not: the two
    differ where a mesh's normals lean that far.
  * materials: Lambertian, both sides (`twosided` + `diffuse`, as restir's quads and
    triangles face the viewer), or glossy (`twosided` + `gltf_pbr`, the Python BSDF of
    gltf_bsdf.py: glTF's metallic-roughness BRDF); a `checker` as Mitsuba's `checkerboard` texture on
    per-triangle uvs (u, v) = (a |edge_u|, b |edge_v|) / (2 size), which puts color0
    (the material's `albedo`) where floor(a|u|/s) + floor(b|v|/s) is even, as
    restir_cpu::geometry::checker_albedo does. Checkers on spheres (restir's 3-D
    world-axis checker) have no Mitsuba counterpart: refused.
  * emission: a one-sided `area` emitter of radiance emission * emission_strength *
    light_scale on the side edge_u x edge_v faces (counter-clockwise vertices); with an
    emission texture, its radiance a bitmap of the texels decoded times the emission.
  * point lights: `point` emitters of intensity color * intensity * light_scale (W/sr,
    which is what Mitsuba's point `intensity` is).
  * camera: `perspective` (fov_y, fov_axis y) or `orthographic` (view_width; the height
    follows the aspect, as in restir), from position, look_at and up.
  * integrator: `direct` (direct illumination only: one emitter sample and one BSDF
    sample, combined by MIS), `independent` sampler, `hdrfilm` with a box filter.
    Mitsuba jitters each sample over the pixel's area; restir shoots one ray through
    each pixel centre. scripts/mitsuba/compare.py therefore renders through
    pixel-centre rays itself (render_centres); a plain `mitsuba scene.xml` averages
    over the pixel (differs from restir on edges only).
  * animation (`[animation]`): --frame F evaluates the scene at frame F as restir does
    (crates/scene/src/animation.rs, track.rs, motion.rs): camera position and look_at
    on Catmull-Rom Hermite curves, up / fov_y / view_width and light position, colour,
    intensity linear, `present` ranges, object translation and rotation (about the
    object's centre) linear; past the last frame it holds.

  * textures: a material's `texture`, or a glTF file's baseColorTexture (glTF meshes
    are read by scripts/mitsuba/gltf.py: their nodes, TEXCOORD and materials), as
    Mitsuba's `bitmap` (bilinear, its wrap mode) of a linear PFM image written here:
    the texels decoded from sRGB and times the albedo, which is what restir filters
    (crates/cpu/src/gbuffer.rs, texture_colour); quads at their own parameters, mesh
    triangles at their vertices' uvs.

Refused, with a message naming the field: checker materials on spheres, keys on a mesh
read from a file (its turning centre is the mean of tobj's vertex list), a texture
whose two axes wrap differently where that matters, and what gltf.py refuses.
"""

import argparse
import math
import os
import sys
import tomllib

import numpy as np

sys.dont_write_bytecode = True
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import gltf  # noqa: E402


class ConvertError(Exception):
    """A scene this converter cannot translate faithfully; the message names the field."""


# ---------------------------------------------------------------------------------------
# Tracks (crates/scene/src/track.rs)


def _segment(keys, f, base, mix):
    if not keys:
        return base
    for i, (kf, _) in enumerate(keys):
        if kf > f:
            if i == 0:
                return keys[0][1]
            (f0, a), (f1, b) = keys[i - 1], keys[i]
            return mix(a, b, (f - f0) / (f1 - f0))
    return keys[-1][1]


def track_linear(keys, f, base):
    return _segment(keys, f, base, lambda a, b, t: a + (b - a) * t)


def track_smooth(keys, f, base):
    """Cubic Hermite with Catmull-Rom tangents (Track::smooth)."""
    if not keys:
        return base
    i = next((j for j, (kf, _) in enumerate(keys) if kf > f), None)
    if i is None:
        return keys[-1][1]
    if i == 0:
        return keys[0][1]

    def tangent(j):
        a, b = max(j - 1, 0), min(j + 1, len(keys) - 1)
        return (keys[b][1] - keys[a][1]) / float(keys[b][0] - keys[a][0])

    (f0, p0), (f1, p1) = keys[i - 1], keys[i]
    h = float(f1 - f0)
    m0, m1 = tangent(i - 1) * h, tangent(i) * h
    t = (f - f0) / h
    t2, t3 = t * t, t * t * t
    return (p0 * (2 * t3 - 3 * t2 + 1) + m0 * (t3 - 2 * t2 + t) + p1 * (-2 * t3 + 3 * t2)
            + m1 * (t3 - t2))


def _keys(table, name):
    """(frame, value) of every key of `table` that gives `name`, in file order."""
    out = []
    for k in table.get("keys", []):
        if name in k:
            v = k[name]
            out.append((int(k["frame"]), np.array(v, float) if isinstance(v, list) else float(v)))
    return out


def rotation_matrix(deg):
    """Rotation about x, then y, then z (Mat3::from_rotation_z * y * x), degrees."""
    rx, ry, rz = np.radians(np.asarray(deg, float))
    cx, sx, cy, sy, cz, sz = math.cos(rx), math.sin(rx), math.cos(ry), math.sin(ry), math.cos(rz), math.sin(rz)
    x = np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]])
    y = np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]])
    z = np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]])
    return z @ y @ x


# ---------------------------------------------------------------------------------------
# Reading the scene


def _obj(path, field):
    """Every face of an OBJ file, fan-triangulated (tobj's triangulate), as positions,
    triangles, each triangle's corners' `vn` normals (zeros where a corner names none)
    and the vertices' colours (`v x y z r g b`; None if no vertex has one); positions are
    the file's `v` lines (unreferenced ones are harmless)."""
    verts, tris, normals, corners, colours, texcoords, corner_uvs = [], [], [], [], [], [], []
    libraries, names, current = [], [], None
    try:
        text = open(path, "rb").read().decode("utf-8", "replace")
    except OSError as e:
        raise ConvertError(f"{field}.file: cannot read {path}: {e}")
    for n, line in enumerate(text.splitlines(), 1):
        w = line.split()
        if not w:
            continue
        if w[0] == "v":
            verts.append([float(x) for x in w[1:4]])
            colours.append([float(x) for x in w[4:7]] if len(w) >= 7 else [1.0] * 3)
        elif w[0] == "vn":
            normals.append([float(x) for x in w[1:4]])
        elif w[0] == "vt":
            # An OBJ's v runs up from the image's bottom row, as restir flips it.
            texcoords.append([float(w[1]), 1.0 - float(w[2]) if len(w) > 2 else 1.0])
        elif w[0] == "mtllib":
            libraries += w[1:]
        elif w[0] == "usemtl":
            current = w[1] if len(w) > 1 else None
        elif w[0] == "f":
            idx, nrm, tuv = [], [], []
            for t in w[1:]:
                parts = t.split("/")
                i = int(parts[0])
                idx.append(i - 1 if i > 0 else len(verts) + i)
                q = int(parts[1]) if len(parts) > 1 and parts[1] else 0
                tuv.append(texcoords[q - 1 if q > 0 else len(texcoords) + q] if q else [0.0, 0.0])
                j = int(parts[2]) if len(parts) > 2 and parts[2] else 0
                nrm.append(normals[j - 1 if j > 0 else len(normals) + j] if j else [0.0] * 3)
            if len(idx) < 3:
                raise ConvertError(f"{field}.file: {path}: line {n}: a face of {len(idx)} vertices")
            for k in range(1, len(idx) - 1):
                tris.append([idx[0], idx[k], idx[k + 1]])
                corners.append([nrm[0], nrm[k], nrm[k + 1]])
                corner_uvs.append([tuv[0], tuv[k], tuv[k + 1]])
                names.append(current)
        elif w[0] in ("l", "p"):
            raise ConvertError(f"{field}.file: {path}: line {n}: `{w[0]}` is not rendered by restir")
    coloured = any(len(line.split()) >= 7 and line.split()[0] == "v" for line in text.splitlines())
    return (np.array(verts, float).reshape(-1, 3), np.array(tris, np.int64).reshape(-1, 3),
            np.array(corners, float).reshape(-1, 3, 3) if normals else None,
            np.clip(np.array(colours, float), 0, 1) if coloured else None,
            np.array(corner_uvs, float).reshape(-1, 3, 2) if texcoords else None,
            (libraries, names))


def _mtl(obj_path, libraries):
    """The materials of an OBJ's `mtllib` files, in their order (as tobj lists them and
    restir names them FILE#INDEX): name -> (index, convert.py's material dict of `Kd`,
    default 0.8, and `Ke`). Textures in them are refused."""
    out = {}
    for lib in libraries:
        try:
            text = open(os.path.join(os.path.dirname(obj_path), lib)).read()
        except OSError as e:
            raise ConvertError(f"{obj_path}: mtllib {lib}: {e}")
        for line in text.splitlines():
            w = line.split()
            if not w:
                continue
            if w[0] == "newmtl":
                m = {"albedo": np.full(3, 0.8), "checker": None, "texture": None, "emission": None,
                     "alpha_cutoff": None, "alpha": 1.0, "gloss": None}
                out[w[1]] = (len(out), m)
            elif w[0] == "Kd":
                m["albedo"] = np.clip(np.array([float(x) for x in w[1:4]]), 0, 1)
            elif w[0] == "Ke":
                e = np.array([float(x) for x in w[1:4]])
                m["emission"] = e if e.any() else None
            elif w[0].startswith("map_"):
                raise ConvertError(f"{obj_path}: {lib}: {w[0]} is not converted")
    return out


def _placed(m, field, scene_dir, materials):
    """A mesh's positions, triangles, per-vertex uvs (or None), per-triangle corner
    normals (or None) and per-triangle material names: inline, or read from its OBJ or
    glTF file and placed (a glTF file's materials added to `materials` as FILE#K, as
    restir names them)."""
    if "file" not in m:
        pos = np.array(m.get("positions", []), float).reshape(-1, 3)
        tri = np.array(m.get("triangles", []), np.int64).reshape(-1, 3)
        uvs = np.array(m["uvs"], float).reshape(-1, 2) if "uvs" in m else None
        nrm = np.array(m["normals"], float).reshape(-1, 3)[tri] if "normals" in m else None
        col = np.array(m["colors"], float).reshape(-1, 3) if "colors" in m else None
        return pos, tri, uvs, nrm, col, [m.get("material")] * len(tri)
    file = m["file"]
    ext = os.path.splitext(file)[1].lower()
    if m.get("keys"):
        raise ConvertError(
            f"{field}.keys: keys on a mesh read from a file are not supported (restir turns it "
            "about the mean of tobj's vertex list)")
    if ext in (".gltf", ".glb"):
        try:
            pos, tri, uvs, nrm, col, mats, own = gltf.read(os.path.join(scene_dir, file))
            nrm = nrm[tri] if nrm.any() else None
        except (gltf.GltfError, OSError, KeyError, ValueError) as e:
            raise ConvertError(f"{field}.file = {file!r}: {e}")
        name = lambda k: f"{file}#{'default' if k is None else k}"  # noqa: E731
        for k, mat in own.items():
            materials.setdefault(name(k), mat)
        names = [m["material"]] * len(tri) if "material" in m else [name(k) for k in mats]
    elif ext == ".obj":
        # Texture coordinates per triangle corner (3-D), not per vertex.
        path = os.path.join(scene_dir, file)
        pos, tri, nrm, col, uvs, (libraries, used) = _obj(path, field)
        names = [m.get("material")] * len(tri)
        if "material" not in m:
            own = _mtl(path, libraries)
            for k, mat in own.values():
                materials.setdefault(f"{file}#{k}", mat)
            materials.setdefault(f"{file}#default", gltf._material(None, None, None))
            names = [f"{file}#{own[u][0]}" if u in own else f"{file}#default" for u in used]
    else:
        raise ConvertError(f"{field}.file = {file!r}: unknown asset type")
    s = float(m.get("scale", 1.0))
    r = rotation_matrix(m.get("rotation", [0, 0, 0]))
    t = np.array(m.get("translation", [0, 0, 0]), float)
    # A uniform scale leaves a normal's direction; the rotation turns it.
    return pos @ (r * s).T + t, tri, uvs, None if nrm is None else nrm @ r.T, col, names


def _corner_normals(n):
    """A triangle's corner normals, normalised, as restir takes them (crates/scene/src/
    primitives.rs, mesh_normals): None (flat) where it has none or one is zero."""
    if n is None:
        return None
    length = np.linalg.norm(n, axis=1)
    return None if (length == 0).any() else n / length[:, None]


def _pose(obj, centre, frame):
    """(rotation, translation) of a file object at `frame` (ObjectTracks::pose)."""
    t = track_linear(_keys(obj, "translation"), frame, np.zeros(3))
    r = rotation_matrix(track_linear(_keys(obj, "rotation"), frame, np.zeros(3)))
    # x -> centre + t + R (x - centre)
    return r, centre + t - r @ centre


def read_scene(path, frame=None):
    """The scene at `frame` (None: frame 0 of an animation) in plain arrays."""
    with open(path, "rb") as fh:
        try:
            f = tomllib.load(fh)
        except tomllib.TOMLDecodeError as e:
            raise ConvertError(f"not a TOML file: {e}")
    scene_dir = os.path.dirname(os.path.abspath(path))
    anim = f.get("animation")
    if anim is None:
        if frame not in (None, 0):
            raise ConvertError(f"--frame {frame}: the scene has no [animation]")
        fr = 0
    else:
        fr = min(int(frame or 0), int(anim["frames"]) - 1)
    light_scale = float(f.get("light_scale", 1.0))
    cam = f["camera"]
    cam_out = {
        "projection": cam["projection"],
        "position": track_smooth(_keys(cam, "position"), fr, np.array(cam["position"], float)),
        "look_at": track_smooth(_keys(cam, "look_at"), fr, np.array(cam["look_at"], float)),
        "up": track_linear(_keys(cam, "up"), fr, np.array(cam["up"], float)),
    }
    if cam["projection"] == "perspective":
        cam_out["fov_y"] = track_linear(_keys(cam, "fov_y"), fr, float(cam["fov_y"]))
    else:
        cam_out["view_width"] = track_linear(_keys(cam, "view_width"), fr, float(cam["view_width"]))

    materials = {}
    for name, m in f.get("materials", {}).items():
        e = m.get("emission")
        emission = None
        if e is not None:
            emission = np.array(e, float) * float(m.get("emission_strength", 1.0)) * light_scale
            if not emission.any():
                emission = None
        ch = m.get("checker")
        tex = m.get("texture")
        glow = m.get("emission_texture")
        materials[name] = {
            "albedo": np.array(m["albedo"], float),
            "checker": None if ch is None else (np.array(ch["albedo"], float), float(ch["size"])),
            "texture": None if tex is None else {"file": os.path.join(scene_dir, tex),
                                                 "wrap": ("repeat", "repeat")},
            "alpha_cutoff": m.get("alpha_cutoff"), "alpha": float(m.get("alpha", 1.0)),
            "emission": emission,
            "emission_texture": None if glow is None else {"file": os.path.join(scene_dir, glow),
                                                           "wrap": ("repeat", "repeat")},
            "gloss": gltf.gloss(m.get("roughness"), m.get("metallic"), 1.0, 0.0),
        }

    spheres = []
    for i, s in enumerate(f.get("spheres", [])):
        c = np.array(s["center"], float)
        if materials[s["material"]]["checker"] is not None:
            raise ConvertError(
                f"spheres[{i}].material = {s['material']!r}: a checker on a sphere (restir's "
                "world-axis 3-D checker) has no Mitsuba texture here")
        # Rotation is about the centre: only the translation moves a sphere.
        r, t = _pose(s, c, fr)
        spheres.append({"center": r @ c + t, "radius": float(s["radius"]), "material": s["material"]})

    # Triangles: (material, p, u, v) per triangle, plus each object's pose.
    tris = []
    for i, q in enumerate(f.get("quads", [])):
        o, u, v = (np.array(q[k], float) for k in ("origin", "edge_u", "edge_v"))
        r, t = _pose(q, o + 0.5 * (u + v), fr)
        o, u, v = r @ o + t, r @ u, r @ v
        tris.append((q["material"], o, u, v, True, None, None, None))
    for i, m in enumerate(f.get("meshes", [])):
        field = f"meshes[{i}]"
        pos, tri, uvs, nrm, col, names = _placed(m, field, scene_dir, materials)
        if len(tri) and (tri.min() < 0 or tri.max() >= len(pos)):
            raise ConvertError(f"{field}.triangles: an index past the end of positions")
        if None in names:
            raise ConvertError(f"{field}.material: missing")
        centre = pos.mean(axis=0) if len(pos) else np.zeros(3)
        r, t = _pose(m, centre, fr)
        pos = pos @ r.T + t
        for k, ((a, b, c), name) in enumerate(zip(tri, names)):
            uv = None if uvs is None else (uvs[k] if uvs.ndim == 3 else uvs[[a, b, c]])
            tris.append((name, pos[a], pos[b] - pos[a], pos[c] - pos[a], False, uv,
                         _corner_normals(None if nrm is None else nrm[k] @ r.T),
                         None if col is None else col[[a, b, c]]))

    lights = []
    for i, l in enumerate(f.get("lights", [])):
        present = l.get("present")
        if present and not any(a <= fr <= b for a, b in present):
            continue
        col = track_linear(_keys(l, "color"), fr, np.array(l["color"], float))
        inten = track_linear(_keys(l, "intensity"), fr, float(l["intensity"]))
        rgb = col * inten * light_scale
        if "direction" in l:
            # A directional light (restir_scene's directional.rs): its irradiance along a
            # direction, as Mitsuba's `directional` takes it.
            if rgb.any():
                lights.append({"direction": np.array(l["direction"], float), "irradiance": rgb})
            continue
        p = track_linear(_keys(l, "position"), fr, np.array(l["position"], float))
        sp = l.get("spot")
        spot = None if sp is None else (np.array(sp["direction"], float), float(sp["outer_angle"]),
                                        float(sp.get("inner_angle", 0.0)))
        if rgb.any():
            lights.append({"position": p, "intensity": rgb, "spot": spot})

    film = f["film"]
    return {
        "path": path, "frame": fr, "animated": anim is not None,
        "size": (int(film["width"]), int(film["height"])), "exposure": float(film["exposure"]),
        "camera": cam_out, "materials": materials, "spheres": spheres,
        "triangles": tris, "lights": lights,
    }


# ---------------------------------------------------------------------------------------
# Mitsuba scene


def look_at_matrix(origin, target, up):
    """Mitsuba's Transform4f.look_at: columns (left, up', dir, origin)."""
    d = target - origin
    d = d / np.linalg.norm(d)
    left = np.cross(up, d)
    left = left / np.linalg.norm(left)
    new_up = np.cross(d, left)
    m = np.eye(4)
    m[:3, 0], m[:3, 1], m[:3, 2], m[:3, 3] = left, new_up, d, origin
    return m


def write_ply(path, positions, faces, uvs=None, normals=None, colours=None):
    """Binary little-endian PLY: float x y z [nx ny nz] [u v] [r g b], faces as uchar-int
    lists (Mitsuba reads r g b as the mesh attribute `vertex_color`)."""
    positions = np.asarray(positions, "<f4")
    faces = np.asarray(faces, "<i4")
    head = ["ply", "format binary_little_endian 1.0", f"element vertex {len(positions)}",
            "property float x", "property float y", "property float z"]
    if normals is not None:
        head += ["property float nx", "property float ny", "property float nz"]
    if uvs is not None:
        head += ["property float u", "property float v"]
    if colours is not None:
        head += ["property float r", "property float g", "property float b"]
    head += [f"element face {len(faces)}", "property list uchar int vertex_indices", "end_header"]
    vert = np.hstack([positions] + [np.asarray(x, "<f4") for x in (normals, uvs, colours) if x is not None])
    face = np.zeros(len(faces), dtype=[("n", "u1"), ("i", "<i4", 3)])
    face["n"], face["i"] = 3, faces
    tmp = path + ".tmp"
    with open(tmp, "wb") as fh:
        fh.write(("\n".join(head) + "\n").encode())
        fh.write(np.ascontiguousarray(vert, "<f4").tobytes())
        fh.write(face.tobytes())
    os.replace(tmp, path)


def _rgb(v):
    return {"type": "rgb", "value": [float(x) for x in v]}


def _bsdf(m, texture=None, gloss=None):
    """`texture`: the material's bitmap (`_texture`), which already holds its albedo.
    Glossy materials: glTF's BRDF (`gltf_pbr`, gltf_bsdf.py); `gloss`: a bitmap of their
    roughness (green) and metallic (blue) per texel (`_gloss_texture`)."""
    if texture is not None:
        refl = texture
    elif m["checker"] is None:
        refl = _rgb(m["albedo"])
    else:
        refl = {"type": "checkerboard", "color0": _rgb(m["albedo"]), "color1": _rgb(m["checker"][0])}
    if m.get("gloss") is not None:
        r, metal = m["gloss"]
        inner = {"type": "gltf_pbr", "base_color": refl, "roughness": float(r), "metallic": float(metal)}
        if gloss is not None:
            inner["gloss"] = gloss
    else:
        inner = {"type": "diffuse", "reflectance": refl}
    return {"type": "twosided", "material": inner}


def write_pfm(path, img):
    """A linear float RGB image (rows from the top) as PFM, whose rows run from the bottom."""
    h, w, _ = img.shape
    tmp = path + ".tmp"
    with open(tmp, "wb") as fh:
        fh.write(f"PF\n{w} {h}\n-1.0\n".encode())
        fh.write(np.ascontiguousarray(img[::-1], "<f4").tobytes())
    os.replace(tmp, path)


def _texture(m, uv, file, key="texture", scale="albedo"):
    """Material m's texture (`key`: or its emission texture) as a bitmap of its texels
    decoded from sRGB times its albedo (`scale`: or emission; written to `file`), with the
    one wrap mode Mitsuba takes for both axes: the axes' own where they agree, else the
    one whose difference cannot show (clamp and mirror agree on coordinates in [0, 1])."""
    from PIL import Image
    t = m[key]
    c = np.asarray(Image.open(t["file"]).convert("RGB"), float) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)
    write_pfm(file, lin * m[scale])
    ws, wt = t["wrap"]
    if ws != wt:
        inside = lambda a: bool(((uv[:, a] >= 0) & (uv[:, a] <= 1)).all())  # noqa: E731
        soft = {ws, wt} == {"clamp", "mirror"}
        if not soft or not (inside(0) or inside(1)):
            raise ConvertError(f"{t['file']}: wrap modes {ws} and {wt}: Mitsuba takes one for both axes")
        ws = ws if inside(1) else wt
    return {"type": "bitmap", "filename": file, "raw": True, "filter_type": "bilinear", "wrap_mode": ws}


def _gloss_texture(m, file):
    """A glossy material's metallicRoughnessTexture as restir reads it: its texels as they
    are (linear), green times the roughness, blue times the metallic, written to `file`
    as a bitmap Mitsuba does not decode."""
    from PIL import Image
    t = m["gloss_texture"]
    c = np.asarray(Image.open(t["file"]).convert("RGB"), float) / 255.0
    r, metal = m["gloss"]
    out = np.zeros_like(c)
    out[..., 1] = c[..., 1] * r  # held at MIN_ROUGHNESS after filtering, by the BSDF
    out[..., 2] = c[..., 2] * metal
    write_pfm(file, out)
    return {"type": "bitmap", "filename": file, "raw": True, "filter_type": "bilinear",
            "wrap_mode": t["wrap"][0]}


def _material_mesh(m, items):
    """One material's triangles as (positions, faces, uvs or None, normals or None,
    colours or None), each triangle with vertices of its own. uvs: a checker's
    (a |u|, b |v|) / (2 s), or a texture's coordinates (a quad's own parameters); normals
    where any triangle has vertex normals (the others' their face's); colours, times the
    albedo, where any has vertex colours (the others' white)."""
    checker = m["checker"]
    smooth = any(t[6] is not None for t in items)
    coloured = any(t[7] is not None for t in items)
    pos, uv, nrm, col = [], [], [], []
    for _, o, u, v, quad, tuv, tn, tc in items:
        if checker is not None:
            lu, lv = np.linalg.norm(u) / (2 * checker[1]), np.linalg.norm(v) / (2 * checker[1])
        else:
            lu, lv = 1.0, 1.0
        if quad:
            pos += [o, o + u, o + u + v, o, o + u + v, o + v]
            uv += [(0, 0), (lu, 0), (lu, lv), (0, 0), (lu, lv), (0, lv)]
        else:
            pos += [o, o + u, o + v]
            if checker is None and tuv is not None:
                uv += list(tuv)
            else:
                uv += [(0, 0), (lu, 0), (0, lv)] if checker is not None else list(np.zeros((3, 2)))
        face = np.cross(u, v)
        face = face / np.linalg.norm(face) if np.linalg.norm(face) > 0 else np.array([0, 0, 1.0])
        nrm += list(tn) if tn is not None else [face] * (6 if quad else 3)
        col += list(tc) if tc is not None else [np.ones(3)] * (6 if quad else 3)
    n = len(pos)
    textured = checker is not None or any(m.get(k) is not None for k in ("texture", "emission_texture", "gloss_texture"))
    return (np.array(pos), np.arange(n).reshape(-1, 3), np.array(uv, float) if textured else None,
            np.array(nrm, float) if smooth else None,
            np.array(col, float) * m["albedo"] if coloured else None)


def _wrap_index(i, n, mode):
    """A texel index wrapped as restir_cpu::textures::wrap_index does."""
    if mode == "clamp":
        return np.clip(i, 0, n - 1)
    if mode == "mirror":
        k = np.mod(i, 2 * n)
        return np.where(k >= n, 2 * n - 1 - k, k)
    return np.mod(i, n)


def _alpha(t, u, v):
    """The texture's alpha, filtered bilinearly, at (u, v) in [0, 1]."""
    from PIL import Image
    a = np.asarray(Image.open(t["file"]).convert("RGBA"), float)[:, :, 3] / 255.0
    h, w = a.shape
    x, y = u * w - 0.5, v * h - 0.5
    x0, y0 = np.floor(x), np.floor(y)
    fx, fy = x - x0, y - y0
    xs = [_wrap_index(x0.astype(int) + k, w, t["wrap"][0]) for k in (0, 1)]
    ys = [_wrap_index(y0.astype(int) + k, h, t["wrap"][1]) for k in (0, 1)]
    top = a[ys[0], xs[0]] * (1 - fx) + a[ys[0], xs[1]] * fx
    bottom = a[ys[1], xs[0]] * (1 - fx) + a[ys[1], xs[1]] * fx
    return top * (1 - fy) + bottom * fy


def _masked_quads(m, items, name, cells_per_texel=8):
    """An alpha-masked material's quads as geometry: each one's parameter square cut into
    cells of 1/8 texel, those whose centre's alpha times the material's reaches the
    cutoff kept (Mitsuba's shadow rays do not see through a mask BSDF's holes; cut so,
    both kinds of ray do), with their own texture coordinates."""
    from PIL import Image
    t = m["texture"]
    if t is None or any(not quad for _, _, _, _, quad, *_ in items):
        raise ConvertError(f"materials.{name}: alpha masks are converted on textured quads only")
    w, h = Image.open(t["file"]).size
    nu, nv = w * cells_per_texel, h * cells_per_texel
    cu, cv = np.meshgrid((np.arange(nu) + 0.5) / nu, (np.arange(nv) + 0.5) / nv)
    keep = np.argwhere(m["alpha"] * _alpha(t, cu, cv) >= m["alpha_cutoff"])
    pos, uv = [], []
    for _, o, u, v, _, _, _, _ in items:
        for j, i in keep:
            a0, a1, b0, b1 = i / nu, (i + 1) / nu, j / nv, (j + 1) / nv
            corners = [(a0, b0), (a1, b0), (a1, b1), (a0, b0), (a1, b1), (a0, b1)]
            pos += [o + a * u + b * v for a, b in corners]
            uv += corners
    n = len(pos)
    return np.array(pos), np.arange(n).reshape(-1, 3), np.array(uv, float), None, None


def mitsuba_dict(path, size=None, frame=None, spp=64, mesh_dir=None, scene=None):
    """The scene as a Mitsuba 3 dict (to_world as 4x4 lists; see for_load_dict)."""
    sc = scene or read_scene(path, frame)
    w, h = size or sc["size"]
    stem = os.path.splitext(os.path.basename(path))[0]
    mesh_dir = os.path.abspath(mesh_dir or os.path.join("out", "mitsuba", "meshes", stem))
    os.makedirs(mesh_dir, exist_ok=True)
    cam = sc["camera"]
    world = look_at_matrix(cam["position"], cam["look_at"], cam["up"])
    # Scene extent, for the clip planes.
    pts = [cam["position"]] + [s["center"] for s in sc["spheres"]] + [t[1] for t in sc["triangles"]]
    pts += [l["position"] for l in sc["lights"] if "position" in l]
    extent = max(1e-6, float(np.max(np.abs(np.array(pts) - cam["position"]))) * 4 + 1.0)
    sensor = {
        "type": "perspective" if cam["projection"] == "perspective" else "orthographic",
        "near_clip": extent * 1e-7, "far_clip": extent * 10,
        "sampler": {"type": "independent", "sample_count": int(spp)},
        "film": {"type": "hdrfilm", "width": int(w), "height": int(h), "pixel_format": "rgb",
                 "rfilter": {"type": "box"}},
    }
    if cam["projection"] == "perspective":
        sensor["fov"], sensor["fov_axis"] = float(cam["fov_y"]), "y"
    else:
        half = cam["view_width"] / 2
        world = world @ np.diag([half, half, 1.0, 1.0])
    sensor["to_world"] = world.tolist()
    d = {"type": "scene", "integrator": {"type": "direct"}, "sensor": sensor}
    for k, s in enumerate(sc["spheres"]):
        m = sc["materials"][s["material"]]
        d[f"sphere_{k}"] = {"type": "sphere", "center": [float(x) for x in s["center"]],
                            "radius": s["radius"], "bsdf": _bsdf(m)}
    by_mat = {}
    for t in sc["triangles"]:
        by_mat.setdefault(t[0], []).append(t)
    for k, (name, items) in enumerate(sorted(by_mat.items())):
        m = sc["materials"][name]
        if m.get("alpha_cutoff") is not None:
            pos, faces, uv, nrm, col = _masked_quads(m, items, name)
        else:
            pos, faces, uv, nrm, col = _material_mesh(m, items)
        safe = "".join(c if c.isalnum() else "_" for c in name)
        file = os.path.join(mesh_dir, f"{k:03d}_{safe}.ply")
        write_ply(file, pos, faces, uv, nrm, col)
        if col is not None and (m["checker"] is not None or m.get("texture") is not None):
            raise ConvertError(f"materials.{name}: vertex colours with a checker or texture are not converted")
        tex = None if m.get("texture") is None else _texture(m, uv, file[:-4] + ".pfm")
        if col is not None:
            tex = {"type": "mesh_attribute", "name": "vertex_color"}
        gloss = None if m.get("gloss_texture") is None else _gloss_texture(m, file[:-4] + "_gloss.pfm")
        shape = {"type": "ply", "filename": file, "face_normals": nrm is None, "bsdf": _bsdf(m, tex, gloss)}
        if m.get("emission_texture") is not None:
            _textured_emitters(d, f"mesh_{k:03d}_{safe}", shape, m, (pos, faces, uv, nrm, col), file)
            continue
        if m["emission"] is not None:
            shape["emitter"] = {"type": "area", "radiance": _rgb(m["emission"])}
        d[f"mesh_{k:03d}_{safe}"] = shape
    for k, l in enumerate(sc["lights"]):
        if "direction" in l:
            d[f"light_{k}"] = {"type": "directional", "direction": [float(x) for x in l["direction"]],
                               "irradiance": _rgb(l["irradiance"])}
            continue
        if l.get("spot") is not None:
            d[f"light_{k}"] = _spot(l, os.path.join(mesh_dir, f"spot_{k}.pfm"))
            continue
        d[f"light_{k}"] = {"type": "point", "position": [float(x) for x in l["position"]],
                           "intensity": _rgb(l["intensity"])}
    return d


def _textured_emitters(d, name, shape, m, mesh, file):
    """A material with an emission texture as one shape a triangle, each an `area` emitter
    whose radiance is the texture's bitmap times the emission: Mitsuba samples a
    textured emitter's points through its uv map, which must be one-to-one on a shape
    (ClearCoatTest's labels have front and back faces on the same coordinates: as one
    shape they gave 0.94 of the light of the same emitters untextured, white)."""
    pos, faces, uv, nrm, col = mesh
    glow = _texture(m, uv, file[:-4] + "_emission.pfm", "emission_texture", "emission")
    for t, f in enumerate(faces):
        part = f"{file[:-4]}_{t:05d}.ply"
        write_ply(part, pos[f], np.arange(3).reshape(1, 3), uv[f], None if nrm is None else nrm[f],
                  None if col is None else col[f])
        d[f"{name}_{t:05d}"] = dict(shape, filename=part, emitter={"type": "area", "radiance": glow})


def spot_falloff(cos_theta, outer, inner):
    """KHR_lights_punctual's recommended falloff, as crates/scene/src/spot.rs sets it up."""
    ci, co = math.cos(math.radians(inner)), math.cos(math.radians(outer))
    scale = 1.0 / max(ci - co, 1e-3)
    return np.clip(cos_theta * scale - co * scale, 0.0, 1.0) ** 2


def _spot(l, file, res=1024):
    """A spot light as Mitsuba's `spot` with no falloff of its own (beam width at its
    cutoff) and a projected texture that is restir's falloff: Mitsuba looks the texture
    up at uv = 0.5 + 0.5 (x, y) / (z tan(cutoff)) of the local direction (x, y, z)."""
    axis, outer, inner = l["spot"]
    t = math.tan(math.radians(outer))
    c = (np.arange(res) + 0.5) / res * 2.0 - 1.0
    r2 = (c[None, :] ** 2 + c[:, None] ** 2) * t * t
    f = spot_falloff(1.0 / np.sqrt(1.0 + r2), outer, inner)
    write_pfm(file, np.repeat(f[:, :, None], 3, axis=2))
    pos = np.asarray(l["position"], float)
    up = np.array([0.0, 0.0, 1.0]) if abs(axis[2]) < 0.9 * np.linalg.norm(axis) else np.array([1.0, 0.0, 0.0])
    return {"type": "spot", "intensity": _rgb(l["intensity"]), "cutoff_angle": outer,
            "beam_width": outer * (1 - 1e-6),
            "texture": {"type": "bitmap", "filename": file, "raw": True, "filter_type": "bilinear",
                        "wrap_mode": "clamp"},
            "to_world": look_at_matrix(pos, pos + axis, up).tolist()}


def for_load_dict(d, mi):
    """Turns the 4x4 `to_world` lists into mi.ScalarTransform4f, in place."""
    for k, v in d.items():
        if isinstance(v, dict):
            for_load_dict(v, mi)
        elif k == "to_world":
            d[k] = mi.ScalarTransform4f(v)
    return d


def to_xml(d):
    """Mitsuba 3 XML (version 3.0.0) of a dict from mitsuba_dict."""
    out = ['<?xml version="1.0" encoding="utf-8"?>', '<scene version="3.0.0">']

    def fmt(x):
        return repr(float(x))

    def emit(name, v, ind):
        pad = "    " * ind
        nm = f' name="{name}"' if name else ""
        if isinstance(v, dict) and v.get("type") == "rgb":
            out.append(f'{pad}<rgb{nm} value="{", ".join(fmt(x) for x in v["value"])}"/>')
        elif isinstance(v, dict):
            tag = {"scene": "scene", "perspective": "sensor", "orthographic": "sensor",
                   "independent": "sampler", "hdrfilm": "film", "box": "rfilter",
                   "direct": "integrator", "twosided": "bsdf", "diffuse": "bsdf", "gltf_pbr": "bsdf",
                   "checkerboard": "texture", "bitmap": "texture", "mesh_attribute": "texture", "area": "emitter", "point": "emitter", "spot": "emitter", "directional": "emitter",
                   "sphere": "shape", "ply": "shape"}[v["type"]]
            out.append(f'{pad}<{tag} type="{v["type"]}"{nm if tag == "texture" else ""}>')
            for k, x in v.items():
                if k != "type":
                    emit(k, x, ind + 1)
            out.append(f"{pad}</{tag}>")
        elif name == "to_world":
            flat = " ".join(fmt(x) for row in v for x in row)
            out.append(f'{pad}<transform{nm}><matrix value="{flat}"/></transform>')
        elif isinstance(v, bool):
            out.append(f'{pad}<boolean{nm} value="{str(v).lower()}"/>')
        elif isinstance(v, int):
            out.append(f'{pad}<integer{nm} value="{v}"/>')
        elif isinstance(v, float):
            out.append(f'{pad}<float{nm} value="{fmt(v)}"/>')
        elif isinstance(v, str):
            out.append(f'{pad}<string{nm} value="{v}"/>')
        elif isinstance(v, list):
            out.append(f'{pad}<point{nm} x="{fmt(v[0])}" y="{fmt(v[1])}" z="{fmt(v[2])}"/>')
        else:
            raise TypeError(f"{name}: {v!r}")

    for k, v in d.items():
        if k != "type":
            emit(None, v, 1)
    out.append("</scene>")
    return "\n".join(out) + "\n"


def parse_size(s):
    try:
        w, h = (int(x) for x in s.lower().split("x"))
        assert w > 0 and h > 0
        return w, h
    except (ValueError, AssertionError):
        raise argparse.ArgumentTypeError(f"--size {s!r}: expected WxH, e.g. 128x128")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scene")
    ap.add_argument("--size", type=parse_size, help="image size WxH (default: the scene's film)")
    ap.add_argument("--frame", type=int, help="frame of an animated scene (default 0)")
    ap.add_argument("--spp", type=int, default=64, help="samples per pixel in the XML (default 64)")
    ap.add_argument("--mesh-dir", help="where the PLY meshes go (default out/mitsuba/meshes/NAME)")
    a = ap.parse_args(argv)
    try:
        d = mitsuba_dict(a.scene, a.size, a.frame, a.spp, a.mesh_dir)
    except (ConvertError, OSError, KeyError) as e:
        sys.exit(f"convert.py: {a.scene}: {e}")
    sys.stdout.write(to_xml(d))


if __name__ == "__main__":
    main()
