#!/usr/bin/env python3
"""Region masks from a `quasar aov` image (first-hit material index, position,
normal per pixel): one PNG per region, white = inside.

usage: regions.py [--scene SCENE.json] AOV.exr MATERIALS.json OUTDIR NAME=SPEC ...
SPEC is `material` or `material:y<VALUE` (hit height below VALUE, metres)
or `all`, or, for the flat top of a slab over a checkerboard (figure 2, with
--scene for the camera, the slab's IOR and the checker size):
`material:edge<W` / `material:centre>W`, pixels whose camera ray, refracted
at the hit into the slab and followed straight down to the board (y = 0),
lands within W of a checker line / farther than W from every line (top-face
hits only).
Prints the pixel count of each mask."""
import json
import sys

import numpy as np
import OpenImageIO as oiio


def read(path):
    inp = oiio.ImageInput.open(path)
    if inp is None:
        sys.exit(f"regions.py: cannot open {path}: {oiio.geterror()}")
    spec = inp.spec()
    px = np.array(inp.read_image("float")).reshape(spec.height, spec.width, spec.nchannels)
    inp.close()
    return {name: px[:, :, i] for i, name in enumerate(spec.channelnames)}


def board_distance(ch, scene):
    """Distance from the refracted landing point on y = 0 to the nearest checker line."""
    cam = np.array(scene["camera"]["position"], dtype=float)
    ior = next(m["dielectric"]["ior"] for m in scene["materials"].values() if "dielectric" in m)
    cell = next(m["diffuse"]["checker"]["size"] for m in scene["materials"].values()
                if isinstance(m.get("diffuse"), dict) and "checker" in m["diffuse"])
    p = np.stack([ch["P.R"], ch["P.G"], ch["P.B"]], axis=-1).astype(float)
    d = p - cam
    d /= np.linalg.norm(d, axis=-1, keepdims=True)
    # Snell at the horizontal top face: the horizontal part scales by 1 / ior.
    h = d[..., [0, 2]] / ior
    dy = -np.sqrt(np.clip(1.0 - (h ** 2).sum(-1), 0.0, 1.0))
    t = p[..., 1] / -dy
    land = p[..., [0, 2]] + h * t[..., None]
    frac = np.abs(land / cell - np.rint(land / cell)) * cell
    return frac.min(-1)


def main():
    args = sys.argv[1:]
    scene = None
    if args[:1] == ["--scene"]:
        scene = json.load(open(args[1]))
        args = args[2:]
    aov, mats_file, outdir, *specs = args
    ch = read(aov)
    materials = json.load(open(mats_file))["materials"]
    mat = np.rint(ch["mat.R"]).astype(int)
    for item in specs:
        name, spec = item.split("=", 1)
        if spec == "all":
            mask = mat >= -1
        else:
            mname, _, cond = spec.partition(":")
            if mname not in materials:
                sys.exit(f"regions.py: {aov}: no material {mname!r} (have {sorted(materials)})")
            mask = mat == materials[mname]
            if cond.startswith("y<"):
                mask &= ch["P.G"] < float(cond[2:])
            elif cond.startswith("edge<") or cond.startswith("centre>"):
                if scene is None:
                    sys.exit(f"regions.py: {item}: needs --scene")
                dist = board_distance(ch, scene)
                mask &= np.abs(ch["N.G"]) > 0.99  # the top face only
                mask &= dist < float(cond[5:]) if cond.startswith("edge<") else dist > float(cond[7:])
        path = f"{outdir}/mask_{name}.png"
        out = oiio.ImageOutput.create(path)
        # (height, width, 1), contiguous: OpenImageIO 2.4's write_image reads
        # past a 2-D array (undefined: the first figure-2 plate mask held 3x
        # too many pixels, in stripes; the first figure-1 tables gave every
        # region nearly the whole image's relMSE, and were recomputed from
        # the same renders; a test script crashed), hence the read-back
        # check below.
        img = np.ascontiguousarray((mask.astype(np.uint8) * 255)[:, :, None])
        out.open(path, oiio.ImageSpec(img.shape[1], img.shape[0], 1, "uint8"))
        if not out.write_image(img):
            sys.exit(f"regions.py: cannot write {path}: {out.geterror()}")
        out.close()
        back = oiio.ImageBuf(path).get_pixels(oiio.UINT8)[:, :, 0]
        if not np.array_equal(back > 0, mask):
            sys.exit(f"regions.py: {path} does not read back as written")
        print(f"{name} {int(mask.sum())}")


if __name__ == "__main__":
    main()
