#!/usr/bin/env python3
"""Region masks from a `quasar aov` image (first-hit material index, position,
normal per pixel): one PNG per region, white = inside.

usage: regions.py AOV.exr MATERIALS.json OUTDIR NAME=SPEC ...
SPEC is `material` or `material:y<VALUE` (hit height below VALUE, metres)
or `all`. Prints the pixel count of each mask."""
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


def main():
    aov, mats_file, outdir, *specs = sys.argv[1:]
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
