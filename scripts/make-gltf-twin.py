#!/usr/bin/python3
"""Writes tests/data/gltf/twin.gltf + twin.bin: tests/data/mitsuba/twin.xml as glTF 2.0.

Run once from the repository root (the outputs are committed) with Debian's python3 and
python3-numpy:  /usr/bin/python3 scripts/make-gltf-twin.py

The shapes of twin.xml are transcribed below (Mitsuba's to_world transforms, in
their order: the first listed applies first) and kept in glTF as node matrices
over unit meshes, so the import exercises node transforms: Mitsuba's
rectangle ([-1, 1]^2 in z = 0, facing +z), cube ([-1, 1]^3) and the faceted
icosphere of tests/data/mitsuba/icosphere.ply (no NORMAL attribute: glTF's
flat shading). Mitsuba, glTF and Quasar are all right-handed with +y up here;
the Mitsuba camera (lookat) becomes a glTF camera node whose -z is the view
direction and +y the up vector (the image's right is view x up in all
three). Materials: Mitsuba's one-sided diffuse = glTF metallic 0 with
KHR_materials_specular specularFactor 0, doubleSided false; roughplastic
(GGX alpha 0.25, int_ior 1.5) = metallic 0, roughness 0.5, KHR_materials_ior
1.5; the area emitter (radiance 12) = emissiveFactor 1 x emissiveStrength 12.
"""
import json
import math
import os
import struct

import numpy as np

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "data", "gltf")


def rotate(axis, deg):
    a = np.asarray(axis, float)
    a /= np.linalg.norm(a)
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    x, y, z = a
    r = np.array([[c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s],
                  [y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s],
                  [z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)]])
    m = np.eye(4)
    m[:3, :3] = r
    return m


def translate(v):
    m = np.eye(4)
    m[:3, 3] = v
    return m


def scale(s):
    return np.diag([s, s, s, 1.0])


def chain(*ms):  # the first applies first
    out = np.eye(4)
    for m in ms:
        out = m @ out
    return out


def read_ply(path):
    with open(path) as f:
        lines = f.read().split("\n")
    nv = nf = 0
    i = 0
    while lines[i] != "end_header":
        w = lines[i].split()
        if w[:2] == ["element", "vertex"]:
            nv = int(w[2])
        if w[:2] == ["element", "face"]:
            nf = int(w[2])
        i += 1
    i += 1
    v = np.array([[float(x) for x in lines[i + k].split()[:3]] for k in range(nv)], np.float32)
    f = np.array([[int(x) for x in lines[i + nv + k].split()[1:4]] for k in range(nf)], np.uint32)
    return v, f


class Writer:
    def __init__(self):
        self.bin = bytearray()
        self.views, self.accessors = [], []

    def add(self, arr, typ, comp, target=None):
        arr = np.ascontiguousarray(arr)
        while len(self.bin) % 4:
            self.bin += b"\0"
        view = {"buffer": 0, "byteOffset": len(self.bin), "byteLength": arr.nbytes}
        if target:
            view["target"] = target
        self.bin += arr.tobytes()
        self.views.append(view)
        acc = {"bufferView": len(self.views) - 1, "componentType": comp, "count": int(arr.shape[0]), "type": typ}
        if typ == "VEC3" and comp == 5126:
            acc["min"] = [float(x) for x in arr.min(axis=0)]
            acc["max"] = [float(x) for x in arr.max(axis=0)]
        self.accessors.append(acc)
        return len(self.accessors) - 1


w = Writer()
# Mitsuba's rectangle: [-1, 1]^2, z = 0, facing +z, two triangles.
rect_p = w.add(np.array([[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], np.float32), "VEC3", 5126, 34962)
rect_n = w.add(np.array([[0, 0, 1]] * 4, np.float32), "VEC3", 5126, 34962)
rect_i = w.add(np.array([0, 1, 2, 0, 2, 3], np.uint16), "SCALAR", 5123, 34963)
# The cube [-1, 1]^3: 24 vertices, face normals, wound outward.
cube_p, cube_n, cube_i = [], [], []
for axis in range(3):
    for sign in (-1.0, 1.0):
        n = np.zeros(3)
        n[axis] = sign
        u = np.zeros(3)
        u[(axis + 1) % 3] = 1
        v = np.cross(n, u)
        base = len(cube_p)
        for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
            cube_p.append(n + a * u + b * v)
            cube_n.append(n)
        cube_i += [base, base + 1, base + 2, base, base + 2, base + 3]
cube_p = w.add(np.array(cube_p, np.float32), "VEC3", 5126, 34962)
cube_n = w.add(np.array(cube_n, np.float32), "VEC3", 5126, 34962)
cube_i = w.add(np.array(cube_i, np.uint16), "SCALAR", 5123, 34963)
# The icosphere: its 960 vertices and 320 faces, no normals (flat).
iv, ifc = read_ply(os.path.join(ROOT, "tests", "data", "mitsuba", "icosphere.ply"))
ico_p = w.add(iv, "VEC3", 5126, 34962)
ico_i = w.add(ifc.reshape(-1), "SCALAR", 5125, 34963)

lambert = {"KHR_materials_specular": {"specularFactor": 0.0}}
materials = [
    {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.7, 0.7, 1], "metallicFactor": 0}, "extensions": lambert},
    {"name": "red", "pbrMetallicRoughness": {"baseColorFactor": [0.7, 0.15, 0.1, 1], "metallicFactor": 0}, "extensions": lambert},
    {"name": "green", "pbrMetallicRoughness": {"baseColorFactor": [0.15, 0.6, 0.15, 1], "metallicFactor": 0}, "extensions": lambert},
    {"name": "cube_white", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.75, 0.6, 1], "metallicFactor": 0}, "extensions": lambert},
    {"name": "blue_plastic", "pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.2, 0.6, 1], "metallicFactor": 0, "roughnessFactor": 0.5},
     "extensions": {"KHR_materials_ior": {"ior": 1.5}}},
    {"name": "lamp", "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
     "emissiveFactor": [1, 1, 1], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 12.0}, **lambert}},
]
mat = {m["name"]: i for i, m in enumerate(materials)}
meshes = []


def mesh(name, pos, idx, material, nrm=None):
    attrs = {"POSITION": pos}
    if nrm is not None:
        attrs["NORMAL"] = nrm
    meshes.append({"name": name, "primitives": [{"attributes": attrs, "indices": idx, "material": mat[material], "mode": 4}]})
    return len(meshes) - 1


def node(name, mesh_index, m):
    return {"name": name, "mesh": mesh_index, "matrix": [float(x) for x in m.T.reshape(-1)]}  # column-major


rect = {k: mesh("rectangle_" + k, rect_p, rect_i, k, rect_n) for k in ("white", "red", "green", "lamp")}
nodes = [
    node("floor", rect["white"], chain(rotate([1, 0, 0], -90))),
    node("ceiling", rect["white"], chain(rotate([1, 0, 0], 90), translate([0, 2, 0]))),
    node("back", rect["white"], chain(rotate([0, 1, 0], 180), translate([0, 1, 1]))),
    node("front", rect["white"], chain(translate([0, 1, -1]))),
    node("left_red", rect["red"], chain(rotate([0, 1, 0], -90), translate([1, 1, 0]))),
    node("right_green", rect["green"], chain(rotate([0, 1, 0], 90), translate([-1, 1, 0]))),
    node("icosphere", mesh("icosphere", ico_p, ico_i, "blue_plastic"), chain(scale(0.35), translate([0.4, 0.35, 0.35]))),
    node("cube", mesh("cube", cube_p, cube_i, "cube_white", cube_n),
         chain(scale(0.25), rotate([0, 1, 0], 30), translate([-0.4, 0.25, 0.4]))),
    node("lamp", rect["lamp"], chain(scale(0.25), rotate([1, 0, 0], 90), translate([0, 1.98, 0]))),
]
# The camera: Mitsuba's lookat origin (0, 1.1, -0.95), target (0, 0.6, 0.5), up +y.
origin, target, up = np.array([0, 1.1, -0.95]), np.array([0, 0.6, 0.5]), np.array([0.0, 1, 0])
d = (target - origin) / np.linalg.norm(target - origin)
right = np.cross(d, up)
right /= np.linalg.norm(right)
true_up = np.cross(right, d)
cam = np.eye(4)
cam[:3, 0], cam[:3, 1], cam[:3, 2], cam[:3, 3] = right, true_up, -d, origin
nodes.append({"name": "camera", "camera": 0, "matrix": [float(x) for x in cam.T.reshape(-1)]})

gltf = {
    "asset": {"version": "2.0", "generator": "scripts/make-gltf-twin.py (from tests/data/mitsuba/twin.xml)"},
    "extensionsUsed": ["KHR_materials_specular", "KHR_materials_ior", "KHR_materials_emissive_strength"],
    "scene": 0,
    "scenes": [{"nodes": list(range(len(nodes)))}],
    "nodes": nodes,
    "meshes": meshes,
    "materials": [dict(m, doubleSided=False) for m in materials],
    "cameras": [{"name": "camera", "type": "perspective",
                 "perspective": {"yfov": math.radians(60), "aspectRatio": 64 / 48, "znear": 0.01}}],
    "buffers": [{"uri": "twin.bin", "byteLength": len(w.bin)}],
    "bufferViews": w.views,
    "accessors": w.accessors,
}
os.makedirs(OUT, exist_ok=True)
with open(os.path.join(OUT, "twin.bin"), "wb") as f:
    f.write(w.bin)
with open(os.path.join(OUT, "twin.gltf"), "w") as f:
    json.dump(gltf, f, indent=1)
    f.write("\n")
print("wrote", os.path.join(OUT, "twin.gltf"), "and twin.bin,", len(w.bin), "bytes")
