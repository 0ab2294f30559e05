"""A glTF 2.0 file's triangles, texture coordinates and materials, read here for
convert.py without restir's code (an independent reading, as the rest of the converter
is): the default scene's nodes (matrix or translation, rotation, scale) down from its
roots, triangle-list primitives (indexed or not), POSITION, NORMAL (through the node's
inverse transpose), COLOR_0 and the TEXCOORD set the base colour texture names (else the
emissive or metallic-roughness texture's), and each material's baseColorFactor, baseColorTexture and
emissiveTexture and metallicRoughnessTexture (their image files and samplers' wrap modes),
emissiveFactor and KHR_materials_emissive_strength.

Refused, naming the element: strips, fans, points and lines, non-float attributes
(KHR_mesh_quantization), images that are not files beside the glTF.
"""

import base64
import json
import os
import struct

import numpy as np

COMPONENTS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}
DTYPES = {5120: "<i1", 5121: "<u1", 5122: "<i2", 5123: "<u2", 5125: "<u4", 5126: "<f4"}
# glTF's sampler wrap modes, by their GL enums; absent: repeat.
WRAPS = {33071: "clamp", 33648: "mirror", 10497: "repeat"}


class GltfError(Exception):
    pass


def _load(path):
    """(document, its buffers' bytes)."""
    raw = open(path, "rb").read()
    chunk = None
    if raw[:4] == b"glTF":
        n = struct.unpack_from("<I", raw, 12)[0]
        doc = json.loads(raw[20:20 + n])
        if len(raw) > 28 + n:
            chunk = raw[28 + n:28 + n + struct.unpack_from("<I", raw, 20 + n)[0]]
    else:
        doc = json.loads(raw)
    buffers = []
    for k, b in enumerate(doc.get("buffers", [])):
        uri = b.get("uri")
        if uri is None:
            buffers.append(chunk)
        elif uri.startswith("data:"):
            buffers.append(base64.b64decode(uri.split(",", 1)[1]))
        else:
            buffers.append(open(os.path.join(os.path.dirname(path), uri), "rb").read())
    return doc, buffers


def _accessor(doc, buffers, k):
    a = doc["accessors"][k]
    if "sparse" in a or "bufferView" not in a:
        raise GltfError(f"accessor {k}: sparse or view-less accessors are not converted")
    v = doc["bufferViews"][a["bufferView"]]
    dt = np.dtype(DTYPES[a["componentType"]])
    n = COMPONENTS[a["type"]]
    stride = v.get("byteStride", dt.itemsize * n)
    start = v.get("byteOffset", 0) + a.get("byteOffset", 0)
    data = buffers[v["buffer"]]
    rows = [np.frombuffer(data, dt, n, start + i * stride) for i in range(a["count"])]
    return np.array(rows).reshape(a["count"], n)


def _local(node):
    """A node's 4x4 transform."""
    if "matrix" in node:
        return np.array(node["matrix"], float).reshape(4, 4).T
    x, y, z, w = node.get("rotation", [0, 0, 0, 1])
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    m = np.eye(4)
    m[:3, :3] = r * np.array(node.get("scale", [1, 1, 1]), float)
    m[:3, 3] = node.get("translation", [0, 0, 0])
    return m


MIN_ROUGHNESS = 0.05  # restir_frame::MIN_ROUGHNESS


def gloss(roughness, metallic, default_roughness, default_metallic):
    """A material's (roughness, metallic) as restir takes them (roughness raised to
    MIN_ROUGHNESS), or None (Lambertian) where neither is given."""
    if roughness is None and metallic is None:
        return None
    r = default_roughness if roughness is None else float(roughness)
    return max(r, MIN_ROUGHNESS), default_metallic if metallic is None else float(metallic)


def _texture(doc, path, k, info):
    """Texture info `info` of material k (a baseColorTexture or emissiveTexture) as
    convert.py's texture dict: its image file, its sampler's wrap modes, its TEXCOORD set."""
    t = doc["textures"][info["index"]]
    image = doc["images"][t["source"]]
    if "uri" not in image or image["uri"].startswith("data:"):
        raise GltfError(f"material {k}: only image files beside the glTF are converted")
    s = doc.get("samplers", [{}])[t["sampler"]] if "sampler" in t else {}
    return {"file": os.path.join(os.path.dirname(os.path.abspath(path)), image["uri"]),
            "wrap": (WRAPS[s.get("wrapS", 10497)], WRAPS[s.get("wrapT", 10497)]),
            "set": info.get("texCoord", 0)}


def _material(doc, path, k):
    """Material k (None: glTF's default, white) as convert.py's material dict."""
    m = doc["materials"][k] if k is not None else {}
    pbr = m.get("pbrMetallicRoughness", {})
    strength = m.get("extensions", {}).get("KHR_materials_emissive_strength", {})
    emission = np.array(m.get("emissiveFactor", [0, 0, 0]), float) * strength.get("emissiveStrength", 1.0)
    texture = _texture(doc, path, k, pbr["baseColorTexture"]) if "baseColorTexture" in pbr else None
    glow = _texture(doc, path, k, m["emissiveTexture"]) if "emissiveTexture" in m else None
    mr = pbr.get("metallicRoughnessTexture")
    mr = _texture(doc, path, k, mr) if mr is not None else None
    factor = pbr.get("baseColorFactor", [1, 1, 1, 1])
    return {"albedo": np.clip(np.array(factor[:3], float), 0, 1),
            "checker": None, "texture": texture, "emission": emission if emission.any() else None,
            "emission_texture": glow if emission.any() else None, "gloss_texture": mr,
            "alpha_cutoff": m.get("alphaCutoff", 0.5) if m.get("alphaMode") == "MASK" else None,
            "alpha": float(factor[3]),
            # Every glTF material is glossy (restir's glTF default material is Lambertian).
            "gloss": None if k is None else gloss(pbr.get("roughnessFactor", 1.0), pbr.get("metallicFactor", 1.0), 1.0, 1.0)}


def read(path):
    """(positions, triangles, per-vertex uvs and normals (zeros where none) and colours
    (white where none; None if no primitive has them), per-triangle material index (None:
    the default), materials by index) of the default scene, placed by its nodes."""
    doc, buffers = _load(path)
    scene = doc["scenes"][doc.get("scene", 0)]
    pos, uvs, nrm, col, tris, mats = [], [], [], [], [], []
    coloured = False
    stack = [(n, np.eye(4)) for n in scene["nodes"]]
    while stack:
        k, parent = stack.pop()
        node = doc["nodes"][k]
        m = parent @ _local(node)
        stack += [(c, m) for c in node.get("children", [])]
        for j, p in enumerate(doc["meshes"][node["mesh"]]["primitives"] if "mesh" in node else []):
            at = f"node {k} primitive {j}"
            if p.get("mode", 4) != 4:
                raise GltfError(f"{at}: mode {p['mode']}: only triangle lists are converted")
            mat = _material(doc, path, p.get("material"))
            x = _accessor(doc, buffers, p["attributes"]["POSITION"])
            if x.dtype != np.float32:
                raise GltfError(f"{at}: quantized positions are not converted")
            n = len(x)
            uv = np.zeros((n, 2))
            tex = mat["texture"] or mat["emission_texture"] or mat["gloss_texture"]
            if tex is not None and f"TEXCOORD_{tex['set']}" in p["attributes"]:
                uv = _accessor(doc, buffers, p["attributes"][f"TEXCOORD_{tex['set']}"])
                if uv.dtype != np.float32:
                    raise GltfError(f"{at}: quantized texture coordinates are not converted")
            nv = np.zeros((n, 3))
            if "NORMAL" in p["attributes"]:
                nv = _accessor(doc, buffers, p["attributes"]["NORMAL"]).astype(float) @ np.linalg.inv(m[:3, :3])
            cv = np.ones((n, 3))
            if "COLOR_0" in p["attributes"]:
                raw = _accessor(doc, buffers, p["attributes"]["COLOR_0"])
                scale = {np.dtype("<u1"): 255.0, np.dtype("<u2"): 65535.0}.get(raw.dtype, 1.0)
                cv, coloured = np.clip(raw[:, :3].astype(float) / scale, 0, 1), True
            idx = _accessor(doc, buffers, p["indices"]).reshape(-1) if "indices" in p else np.arange(n)
            t = idx.reshape(-1, 3).astype(np.int64) + len(pos)
            if np.linalg.det(m[:3, :3]) < 0:
                t = t[:, [0, 2, 1]]
            pos += list(x.astype(float) @ m[:3, :3].T + m[:3, 3])
            uvs += list(uv.astype(float))
            nrm += list(nv)
            col += list(cv)
            tris += list(t)
            mats += [p.get("material")] * len(t)
    materials = {k: _material(doc, path, k) for k in set(mats)}
    return (np.array(pos), np.array(tris, np.int64).reshape(-1, 3), np.array(uvs),
            np.array(nrm).reshape(-1, 3), np.array(col) if coloured else None, mats, materials)
