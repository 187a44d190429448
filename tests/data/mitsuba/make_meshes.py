#!/usr/bin/env python3
"""Writes the meshes of the Mitsuba test scenes (run once; the outputs are committed).

icosphere.ply: a unit icosphere (radius 1, centred at the origin), 2 subdivisions (320
triangles), ASCII PLY, every triangle with its own three vertices and no normals, so that
Mitsuba, Quasar and a glTF reader all shade it flat (faceted) and the geometry is exact in each.
"""
import math
import os


def icosphere(subdivisions):
    t = (1.0 + math.sqrt(5.0)) / 2.0
    verts = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
             (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    faces = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
             (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
             (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]

    def norm(v):
        n = math.sqrt(sum(c * c for c in v))
        return tuple(c / n for c in v)

    verts = [norm(v) for v in verts]
    for _ in range(subdivisions):
        cache = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                cache[key] = len(verts)
                verts.append(norm(tuple((p + q) / 2 for p, q in zip(verts[a], verts[b]))))
            return cache[key]

        new = []
        for a, b, c in faces:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    return verts, faces


def write_flat_ply(path, verts, faces):
    with open(path, "w") as f:
        f.write("ply\nformat ascii 1.0\ncomment unit icosphere, flat: 3 vertices per face\n")
        f.write(f"element vertex {3 * len(faces)}\nproperty float x\nproperty float y\nproperty float z\n")
        f.write(f"element face {len(faces)}\nproperty list uchar int vertex_indices\nend_header\n")
        for face in faces:
            for i in face:
                f.write("%.7f %.7f %.7f\n" % verts[i])
        for k in range(len(faces)):
            f.write(f"3 {3 * k} {3 * k + 1} {3 * k + 2}\n")


if __name__ == "__main__":
    here = os.path.dirname(os.path.abspath(__file__))
    v, fc = icosphere(2)
    # Outward winding check: the normal of each face points away from the origin.
    for a, b, c in fc:
        pa, pb, pc = v[a], v[b], v[c]
        e1 = [pb[i] - pa[i] for i in range(3)]
        e2 = [pc[i] - pa[i] for i in range(3)]
        n = (e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0])
        assert sum(n[i] * pa[i] for i in range(3)) > 0
    write_flat_ply(os.path.join(here, "icosphere.ply"), v, fc)
