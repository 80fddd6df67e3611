#!/usr/bin/env python3
"""Writes boxes.gltf (a self-contained glTF 2.0 scene, its buffer a data: URI) and, with --glb, boxes.glb.

A white floor, a red plastic box on the left with a smaller copy of it on top (one mesh, two nodes), a rough gold
box on the right turned 30 degrees, a small emissive quad facing down above them (KHR_materials_emissive_strength),
a warm point light on the left (KHR_lights_punctual) and a perspective camera looking down at the boxes.
Run from this folder: python3 make_boxes.py [--glb]."""
import base64, json, math, struct, sys

bin_ = bytearray()
views, accessors = [], []


def add(data, fmt, count, type_, ctype, minmax=None):
    while len(bin_) % 4:
        bin_.append(0)
    views.append({"buffer": 0, "byteOffset": len(bin_), "byteLength": len(data) * struct.calcsize(fmt)})
    bin_.extend(struct.pack("<%d%s" % (len(data), fmt), *data))
    a = {"bufferView": len(views) - 1, "componentType": ctype, "count": count, "type": type_}
    if minmax:
        a["min"], a["max"] = minmax
    accessors.append(a)
    return len(accessors) - 1


# Unit cube [-0.5, 0.5]^3, 4 vertices per face with the face's normal, counter-clockwise from outside.
pos, nrm, idx = [], [], []
for axis in range(3):
    for sign in (1, -1):
        n = [0, 0, 0]
        n[axis] = sign
        u, v = [0, 0, 0], [0, 0, 0]
        u[(axis + 1) % 3] = 1
        v[(axis + 2) % 3] = 1
        if sign < 0:
            u, v = v, u
        base = len(pos) // 3
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            pos += [0.5 * n[i] + 0.5 * a * u[i] + 0.5 * b * v[i] for i in range(3)]
            nrm += n
        idx += [base, base + 1, base + 2, base, base + 2, base + 3]
cube_pos = add(pos, "f", 24, "VEC3", 5126, ([-0.5] * 3, [0.5] * 3))
cube_nrm = add(nrm, "f", 24, "VEC3", 5126)
cube_idx = add(idx, "H", 36, "SCALAR", 5123)

# Floor: 10 x 10 in y = 0, facing +y. Light quad: 1 x 1, facing -y (counter-clockwise seen from below).
floor_pos = add([-5, 0, -5, -5, 0, 5, 5, 0, 5, 5, 0, -5], "f", 4, "VEC3", 5126, ([-5, 0, -5], [5, 0, 5]))
quad_pos = add([-0.5, 0, -0.5, 0.5, 0, -0.5, 0.5, 0, 0.5, -0.5, 0, 0.5], "f", 4, "VEC3", 5126,
               ([-0.5, 0, -0.5], [0.5, 0, 0.5]))
quad_idx = add([0, 1, 2, 0, 2, 3], "H", 6, "SCALAR", 5123)


def prim(p, i, m, n=None):
    attrs = {"POSITION": p}
    if n is not None:
        attrs["NORMAL"] = n
    return {"primitives": [{"attributes": attrs, "indices": i, "material": m}]}


def quat(axis, degrees):
    s = math.sin(math.radians(degrees) / 2)
    return [axis[0] * s, axis[1] * s, axis[2] * s, math.cos(math.radians(degrees) / 2)]


pitch = -math.degrees(math.atan2(2.0, 6.0))  # camera at (0, 2.5, 6) looking at (0, 0.5, 0)
doc = {
    "asset": {"version": "2.0", "generator": "raylab scenes/gltf/make_boxes.py"},
    "extensionsUsed": ["KHR_lights_punctual", "KHR_materials_emissive_strength"],
    "extensions": {"KHR_lights_punctual": {"lights": [
        {"name": "warm", "type": "point", "color": [1.0, 0.85, 0.7], "intensity": 12.0}]}},
    "materials": [
        {"name": "floor", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": 0.0,
                                                   "roughnessFactor": 0.8}, "doubleSided": True},
        {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.1, 0.08, 1], "metallicFactor": 0.0,
                                                 "roughnessFactor": 0.3}},
        {"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.77, 0.34, 1], "metallicFactor": 1.0,
                                                  "roughnessFactor": 0.4}},
        {"name": "lamp", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0.0},
         "emissiveFactor": [1.0, 0.95, 0.9],
         "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 8.0}}},
    ],
    "meshes": [
        dict(name="floor", **prim(floor_pos, quad_idx, 0)),
        dict(name="red box", **prim(cube_pos, cube_idx, 1, cube_nrm)),
        dict(name="gold box", **prim(cube_pos, cube_idx, 2, cube_nrm)),
        dict(name="lamp", **prim(quad_pos, quad_idx, 3)),
    ],
    "cameras": [{"type": "perspective", "perspective": {"yfov": 0.7, "aspectRatio": 1.0, "znear": 0.1}}],
    "nodes": [
        {"name": "floor", "mesh": 0},
        {"name": "red box", "mesh": 1, "translation": [-1.2, 0.5, 0], "children": [4]},
        {"name": "gold box", "mesh": 2, "translation": [1.2, 0.75, -0.5], "rotation": quat((0, 1, 0), 30),
         "scale": [1.5, 1.5, 1.5]},
        {"name": "lamp", "mesh": 3, "translation": [0, 3, 0]},
        {"name": "small red box", "mesh": 1, "translation": [0, 0.75, 0], "scale": [0.5, 0.5, 0.5],
         "rotation": quat((0, 1, 0), 45)},
        {"name": "light", "translation": [-2.5, 2.5, 2], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "camera", "camera": 0, "translation": [0, 2.5, 6], "rotation": quat((1, 0, 0), pitch)},
    ],
    "scenes": [{"nodes": [0, 1, 2, 3, 5, 6]}],
    "scene": 0,
    "bufferViews": views,
    "accessors": accessors,
}

if "--glb" in sys.argv:
    d = dict(doc, buffers=[{"byteLength": len(bin_)}])
    js = json.dumps(d).encode()
    js += b" " * (-len(js) % 4)
    b = bytes(bin_) + b"\0" * (-len(bin_) % 4)
    out = b"glTF" + struct.pack("<II", 2, 12 + 8 + len(js) + 8 + len(b))
    out += struct.pack("<II", len(js), 0x4E4F534A) + js + struct.pack("<II", len(b), 0x004E4942) + b
    open("boxes.glb", "wb").write(out)
doc["buffers"] = [{"byteLength": len(bin_),
                   "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(bin_)).decode()}]
with open("boxes.gltf", "w") as f:
    json.dump(doc, f, indent=1)
    f.write("\n")
