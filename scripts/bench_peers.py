#!/usr/bin/env python3
"""Mitsuba 3's side of scripts/bench-peers.sh (Quasar against Mitsuba at equal wall-clock time).

  bench_peers.py scene SCENE.json OUTDIR
      writes OUTDIR/scene.xml (Mitsuba 3 XML) and one PLY per object: the scene as Mitsuba
      renders it. Only what both renderers define identically is accepted (quads, inline meshes,
      diffuse and rough conductors, area emission, a pinhole camera); anything else stops with
      the file and JSON pointer. Quasar's materials scatter on both sides unless "two_sided" is
      false, Mitsuba's on the front only: each BSDF is wrapped in Mitsuba's `twosided`.
      Quasar's max_depth counts scattering events, Mitsuba's path segments: Mitsuba's is one more
      (host/scene/import_mitsuba.cpp reads it the other way).
  bench_peers.py render SCENE.xml (--time T | --spp N) --out IMG.exr [--chunk N] [--seed S]
      renders with Mitsuba's own integrator (the XML's `path`) for T seconds of wall-clock time,
      counted from before the scene is loaded, so that the JIT compile is inside the budget, in
      calls of N spp (mi.render keeps every sample of a call in memory), and stops by Quasar's
      rule (host/render/stop_policy.cpp: no new call once t + last call / 2 >= T). Prints one
      JSON record: spp, seconds, the JIT's code generation + LLVM compile time (from Dr.Jit's
      kernel history) and how many kernels came from its disk cache. With --spp N instead: exactly N
      spp (a multiple of the chunk), whatever the time (the equal-spp comparison of bench-peers.sh).
  bench_peers.py same-scene SCENE.json IMPORTED.json
      stops unless IMPORTED.json (`quasar import` of the written XML) is SCENE.json again: camera,
      depth, each object's triangles, material and emission.
  bench_peers.py average A.exr B.exr OUT.exr
      the pixel mean of two images (the reference's two halves).

Run by scripts/bench-peers.sh, which sets up the venv and the LLVM back end.
"""
import argparse
import json
import os
import struct
import sys
import time


def fail(where, msg):
    sys.exit(f"bench_peers: {where}: {msg}")


def fmt(v, where):
    """Three numbers as Mitsuba's "x, y, z"; anything else (a texture, a wrong length) stops."""
    if not (isinstance(v, list) and len(v) == 3 and
            all(isinstance(x, (int, float)) and not isinstance(x, bool) for x in v)):
        fail(where, f"three numbers expected (the Mitsuba writer takes no textures), not {json.dumps(v)}")
    return ", ".join(repr(float(x)) for x in v)


def write_ply(path, verts, tris):
    with open(path, "wb") as f:
        f.write(("ply\nformat binary_little_endian 1.0\n"
                 f"element vertex {len(verts)}\nproperty float x\nproperty float y\nproperty float z\n"
                 f"element face {len(tris)}\nproperty list uchar int vertex_indices\nend_header\n").encode())
        for v in verts:
            f.write(struct.pack("<3f", *v))
        for t in tris:
            f.write(struct.pack("<B3i", 3, *t))


def convert_scene(path, outdir):
    """Quasar scene JSON -> Mitsuba 3 XML (+ PLY meshes) in outdir."""
    with open(path) as f:
        try:
            sc = json.load(f)
        except json.JSONDecodeError as e:
            fail(f"{path}:{e.lineno}", f"not valid JSON: {e.msg}")
    os.makedirs(outdir, exist_ok=True)
    known_top = {"description", "camera", "materials", "objects", "render"}
    for k in sc:
        if k not in known_top:
            fail(f"{path}: /{k}", "not supported by the Mitsuba writer of the benchmark")

    cam = sc.get("camera")
    if cam is None:
        fail(f"{path}: /camera", "missing")
    for k in cam:
        if k not in {"position", "look_at", "up", "fov", "resolution"}:
            fail(f"{path}: /camera/{k}", "not supported by the Mitsuba writer of the benchmark")
    for k in ("position", "look_at"):
        if k not in cam:
            fail(f"{path}: /camera/{k}", "missing")
    origin = fmt(cam["position"], f"{path}: /camera/position")
    target = fmt(cam["look_at"], f"{path}: /camera/look_at")
    up = fmt(cam.get("up", [0, 1, 0]), f"{path}: /camera/up")
    fov = cam.get("fov", 45)
    if not isinstance(fov, (int, float)) or not 0 < fov < 180:
        fail(f"{path}: /camera/fov", "a number of degrees in (0, 180) expected")
    res = cam.get("resolution", [512, 512])
    if not (isinstance(res, list) and len(res) == 2 and all(isinstance(x, int) and x > 0 for x in res)):
        fail(f"{path}: /camera/resolution", "[width, height] expected")
    w, h = res
    xml = ['<?xml version="1.0" encoding="utf-8"?>',
           f"<!-- Written by scripts/bench_peers.py from {os.path.basename(path)} for scripts/bench-peers.sh. -->",
           '<scene version="3.0.0">']
    render = sc.get("render", {})
    for k in render:
        if k not in {"spp", "max_depth"}:
            fail(f"{path}: /render/{k}", "not supported by the Mitsuba writer of the benchmark")
    qdepth = render.get("max_depth", 0)
    mdepth = -1 if not qdepth else qdepth + 1
    xml += ['  <integrator type="path">', f'    <integer name="max_depth" value="{mdepth}"/>', "  </integrator>"]
    xml += ['  <sensor type="perspective">',
            '    <string name="fov_axis" value="y"/>',  # Quasar's fov is vertical
            f'    <float name="fov" value="{float(fov)!r}"/>',
            '    <transform name="to_world">',
            f'      <lookat origin="{origin}" target="{target}" up="{up}"/>',
            "    </transform>",
            '    <sampler type="independent"><integer name="sample_count" value="16"/></sampler>',
            '    <film type="hdrfilm">',
            f'      <integer name="width" value="{int(w)}"/>',
            f'      <integer name="height" value="{int(h)}"/>',
            '      <string name="pixel_format" value="rgb"/>',
            '      <rfilter type="box"/>',  # Quasar averages the samples of each pixel
            "    </film>",
            "  </sensor>"]

    for name, m in sc.get("materials", {}).items():
        where = f"{path}: /materials/{name}"
        keys = set(m) - {"two_sided"}
        if keys == {"diffuse"}:
            inner = f'<bsdf type="diffuse"><rgb name="reflectance" value="{fmt(m["diffuse"], f"{where}/diffuse")}"/></bsdf>'
        elif keys == {"conductor"}:
            c = m["conductor"]
            for k in c:
                if k not in {"eta", "k", "alpha"}:
                    fail(f"{where}/conductor/{k}", "not supported by the Mitsuba writer (eta, k, alpha)")
            if "eta" not in c or "k" not in c:
                fail(f"{where}/conductor", "eta and k are required by the Mitsuba writer")
            alpha = c.get("alpha", 0)
            if not isinstance(alpha, (int, float)) or not 0 <= alpha <= 1:
                fail(f"{where}/conductor/alpha", "a number in [0, 1] expected")
            alpha = float(alpha)
            props = f'<rgb name="eta" value="{fmt(c["eta"], f"{where}/conductor/eta")}"/><rgb name="k" value="{fmt(c["k"], f"{where}/conductor/k")}"/>'
            if alpha > 0:
                inner = (f'<bsdf type="roughconductor"><string name="distribution" value="ggx"/>'
                         f'<float name="alpha" value="{alpha!r}"/>{props}</bsdf>')
            else:
                inner = f'<bsdf type="conductor">{props}</bsdf>'
        else:
            fail(where, f"material {sorted(keys)} not supported by the Mitsuba writer (diffuse, conductor)")
        if m.get("two_sided", True):
            xml.append(f'  <bsdf type="twosided" id="mat_{name}">{inner}</bsdf>')
        else:
            xml.append("  " + inner.replace("<bsdf ", f'<bsdf id="mat_{name}" ', 1))

    for i, o in enumerate(sc.get("objects", [])):
        where = f"{path}: /objects/{i}"
        for k in o:
            if k not in {"name", "shape", "vertices", "indices", "material", "emission"}:
                fail(f"{where}/{k}", "not supported by the Mitsuba writer of the benchmark")
        shape = o.get("shape")
        if shape == "quad":
            verts = o.get("vertices")
            if verts is None or len(verts) != 4:
                fail(f"{where}/vertices", "the Mitsuba writer takes quads given by 4 vertices")
            tris = [[0, 1, 2], [0, 2, 3]]  # as Quasar splits them (docs/scene-format.md)
        elif shape == "mesh":
            verts, tris = o.get("vertices"), o.get("indices")
            if verts is None or tris is None:
                fail(where, "the Mitsuba writer takes meshes with inline vertices and indices")
            if any(not isinstance(t, list) or len(t) != 3 for t in tris) or \
                    any(not isinstance(j, int) or not (0 <= j < len(verts)) for t in tris for j in t):
                fail(f"{where}/indices", "triangles of valid vertex indices expected")
        else:
            fail(f"{where}/shape", f'"{shape}" not supported by the Mitsuba writer (quad, mesh)')
        for j, v in enumerate(verts):
            fmt(v, f"{where}/vertices/{j}")
        mat = o.get("material")
        if mat not in sc.get("materials", {}):
            fail(f"{where}/material", f'unknown material "{mat}"')
        ply = f"obj{i}.ply"
        write_ply(os.path.join(outdir, ply), verts, tris)
        xml += [f'  <shape type="ply" id="{o.get("name", "obj%d" % i)}">',
                f'    <string name="filename" value="{ply}"/>',
                '    <boolean name="face_normals" value="true"/>',
                f'    <ref id="mat_{mat}"/>']
        if "emission" in o:
            e = o["emission"]
            if set(e) != {"radiance"}:
                fail(f"{where}/emission", "the Mitsuba writer takes {\"radiance\": [r, g, b]} only")
            # Both emit from the front, the side the winding's normal points to.
            xml.append(f'    <emitter type="area"><rgb name="radiance" value="{fmt(e["radiance"], f"{where}/emission/radiance")}"/></emitter>')
        xml.append("  </shape>")
    xml.append("</scene>")
    out = os.path.join(outdir, "scene.xml")
    with open(out, "w") as f:
        f.write("\n".join(xml) + "\n")
    print(out)


def canonical(path, sc):
    """A scene as what the renderers see: camera, depth, and per object its triangles (world
    positions), material and emission; materials by value, names dropped."""
    cam = sc["camera"]
    pos = [float(x) for x in cam["position"]]
    d = [float(b) - a for a, b in zip(pos, cam["look_at"])]
    n = sum(x * x for x in d) ** 0.5
    out = {"camera": pos + [x / n for x in d] + [float(x) for x in cam.get("up", [0, 1, 0])] +
           [float(cam.get("fov", 45))] + [float(x) for x in cam.get("resolution", [512, 512])],
           "max_depth": sc.get("render", {}).get("max_depth", 0), "objects": []}
    mats = sc.get("materials", {})
    for i, o in enumerate(sc.get("objects", [])):
        if o.get("shape") == "quad":
            tris = [[0, 1, 2], [0, 2, 3]]
        elif o.get("shape") == "mesh" and "vertices" in o:
            tris = o["indices"]
        else:
            fail(f"{path}: /objects/{i}/shape", "only quads and inline meshes are compared")
        m = dict(mats[o["material"]])
        m.setdefault("two_sided", True)
        out["objects"].append({"triangles": [[float(c) for j in t for c in o["vertices"][j]] for t in tris],
                               "material": m, "emission": o.get("emission")})
    return out


def close(a, b, where, problems):
    if isinstance(a, dict) and isinstance(b, dict):
        for k in sorted(set(a) | set(b)):
            close(a.get(k), b.get(k), f"{where}/{k}", problems)
    elif isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
        for i, (x, y) in enumerate(zip(a, b)):
            close(x, y, f"{where}/{i}", problems)
    elif isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        if abs(a - b) > 1e-6 * max(1.0, abs(a), abs(b)):  # the PLY's float32 positions
            problems.append(f"{where}: {a!r} against {b!r}")
    elif a != b:
        problems.append(f"{where}: {a!r} against {b!r}")


def same_scene(args):
    """The written Mitsuba scene, read back by Quasar's importer (quasar import), against the
    original: the benchmark's two renderers must see one scene."""
    a, b = (canonical(p, json.load(open(p))) for p in (args.original, args.imported))
    problems = []
    close(a, b, "", problems)
    if problems:
        fail(f"{args.imported} (quasar import of the Mitsuba scene) differs from {args.original}",
             "; ".join(problems[:5]) + (f" and {len(problems) - 5} more" if len(problems) > 5 else ""))


def setup_mitsuba(variant):
    import mitsuba as mi
    mi.set_variant(variant)
    return mi


def kernel_stats(dr):
    """(code generation + back-end compile seconds, kernels compiled, kernels from the disk cache)
    of the kernels launched since the last call (Dr.Jit's history is cleared on reading)."""
    jit, compiled, disk = 0.0, 0, 0
    for k in dr.kernel_history():
        if "backend_time" not in k:
            continue  # not a compiled kernel (a memory copy, a reduction)
        jit += (k.get("codegen_time", 0.0) + k.get("backend_time", 0.0)) / 1000.0  # ms
        if not k.get("cache_hit"):
            compiled += 1
        if k.get("cache_disk"):
            disk += 1
    return jit, compiled, disk


def render(args):
    import numpy as np
    t_import = time.perf_counter()
    mi = setup_mitsuba(args.variant)
    import drjit as dr
    dr.set_flag(dr.JitFlag.KernelHistory, True)
    t_import = time.perf_counter() - t_import
    t0 = time.perf_counter()
    scene = mi.load_file(args.scene)
    t_load = time.perf_counter() - t0
    acc, calls, last, first = None, 0, 0.0, None
    jit_total, disk_total, compiled_total = 0.0, 0, 0
    while True:
        t = time.perf_counter() - t0
        if args.spp:
            if calls * args.chunk >= args.spp:
                break
        elif calls >= 1 and (t >= args.time or t + 0.5 * last >= args.time):
            break
        tc = time.perf_counter()
        img = mi.render(scene, spp=args.chunk, seed=args.seed * 1000003 + calls)
        a = np.array(img, dtype=np.float64)[:, :, :3]  # waits for the kernels
        last = time.perf_counter() - tc
        acc = a if acc is None else acc + a
        calls += 1
        jit, compiled, disk = kernel_stats(dr)
        jit_total += jit
        disk_total += disk
        compiled_total += compiled
        if first is None:
            first = {"first_call_s": last, "first_call_jit_s": jit}
    seconds = time.perf_counter() - t0
    mean = acc / calls
    if not np.all(np.isfinite(mean)):
        fail(args.scene, "non-finite pixels in Mitsuba's image")
    mi.Bitmap(mean.astype(np.float32), mi.Bitmap.PixelFormat.RGB).write(args.out)
    rec = {"spp": calls * args.chunk, "calls": calls, "seconds": seconds, "import_s": t_import,
           "load_s": t_load, "jit_s": jit_total, "kernels_compiled": compiled_total,
           "kernels_from_disk_cache": disk_total, "variant": args.variant, **first}
    print(json.dumps(rec))


def average(args):
    mi = setup_mitsuba(args.variant)
    import numpy as np
    a = np.array(mi.Bitmap(args.a), dtype=np.float64)[:, :, :3]
    b = np.array(mi.Bitmap(args.b), dtype=np.float64)[:, :, :3]
    if a.shape != b.shape:
        fail(args.b, f"size {b.shape[:2]} differs from {args.a}'s {a.shape[:2]}")
    mi.Bitmap(((a + b) / 2).astype(np.float32), mi.Bitmap.PixelFormat.RGB).write(args.out)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("scene")
    s.add_argument("json")
    s.add_argument("outdir")
    r = sub.add_parser("render")
    r.add_argument("scene")
    r.add_argument("--time", type=float)
    r.add_argument("--spp", type=int, help="render exactly this many samples per pixel (a multiple of --chunk) "
                   "instead of for --time seconds")
    r.add_argument("--out", required=True)
    r.add_argument("--chunk", type=int, default=16)
    r.add_argument("--seed", type=int, default=1)
    r.add_argument("--variant", default="llvm_ad_rgb")
    c = sub.add_parser("same-scene")
    c.add_argument("original")
    c.add_argument("imported")
    a = sub.add_parser("average")
    a.add_argument("a")
    a.add_argument("b")
    a.add_argument("out")
    a.add_argument("--variant", default="scalar_rgb")
    args = ap.parse_args()
    if args.cmd == "scene":
        convert_scene(args.json, args.outdir)
    elif args.cmd == "same-scene":
        same_scene(args)
    elif args.cmd == "render":
        if (args.time is None) == (args.spp is None):
            fail(args.scene, "render takes one of --time T and --spp N")
        if args.spp is not None and (args.spp <= 0 or args.spp % args.chunk):
            fail(args.scene, f"--spp {args.spp}: a positive multiple of --chunk {args.chunk} expected")
        render(args)
    else:
        average(args)


if __name__ == "__main__":
    main()
