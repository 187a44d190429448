#!/usr/bin/env python3
"""Renders Mitsuba 3 references of Mitsuba XML scenes for Quasar's import tests.

For each scene.xml, writes scene_ref.exr next to it: channels R, G, B (the mean of all
samples) and batch<k>.R/G/B for k < --batches, each the mean of an equal share of the samples
with its own seeds, so that a test can estimate the reference's own noise from the batch-to-batch
spread (tests/render/test_mitsuba_import.cpp reads them as passes of a PassSet). Samples are
drawn in calls of --chunk spp (mi.render keeps every sample of a call in memory). The scene's own
sensor, film and integrator are used; only the sample count and the seeds are set here.

Called by scripts/mitsuba-refs.sh, which sets up the venv and the LLVM back end.
"""
import argparse
import os
import sys
import time

import mitsuba as mi
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("scenes", nargs="*", help="Mitsuba XML files")
    ap.add_argument("--conductor-table", action="store_true",
                    help="print the RGB eta/k Mitsuba uses for the named conductors of Quasar's importer and exit")
    ap.add_argument("--spp", type=int, default=32768, help="samples per pixel in all (default 32768)")
    ap.add_argument("--batches", type=int, default=8, help="independent batches stored (default 8)")
    ap.add_argument("--chunk", type=int, default=64, help="samples per mi.render call (default 64)")
    ap.add_argument("--variant", default="llvm_ad_rgb")
    args = ap.parse_args()
    per_batch = args.spp // args.batches
    if per_batch % args.chunk or per_batch <= 0:
        sys.exit("mitsuba_refs: --spp / --batches must be a positive multiple of --chunk")
    mi.set_variant(args.variant)
    if args.conductor_table:
        # The table of host/scene/import_mitsuba.cpp (named_conductors): Mitsuba's own
        # spectral data as its RGB variants use it.
        for name in ["Au", "Ag", "Cu", "Al"]:
            p = mi.traverse(mi.load_dict({"type": "conductor", "material": name}))
            print(name, "eta", list(p["eta.value"]), "k", list(p["k.value"]))
        return
    for path in args.scenes:
        t0 = time.time()
        scene = mi.load_file(path)
        calls = per_batch // args.chunk
        batches = []
        for b in range(args.batches):
            acc = None
            for c in range(calls):
                seed = b * calls + c  # distinct for every call of every batch
                img = np.array(mi.render(scene, spp=args.chunk, seed=seed), dtype=np.float64)[:, :, :3]
                acc = img if acc is None else acc + img
            batches.append(acc / calls)
        stack = np.stack(batches)
        if not np.all(np.isfinite(stack)):
            sys.exit(f"mitsuba_refs: {path}: non-finite pixels in the reference")
        mean = stack.mean(axis=0)
        channels = [mean] + batches
        names = ["R", "G", "B"] + [f"batch{b}.{c}" for b in range(args.batches) for c in "RGB"]
        data = np.concatenate(channels, axis=2).astype(np.float32)
        out = os.path.splitext(path)[0] + "_ref.exr"
        mi.Bitmap(data, mi.Bitmap.PixelFormat.MultiChannel, names).write(out)
        # The standard error of the image mean from the batch spread, as a figure of the noise.
        img_means = stack.mean(axis=(1, 2, 3))
        se = img_means.std(ddof=1) / np.sqrt(args.batches)
        h, w = mean.shape[:2]
        print(f"{out}: {w}x{h}, {args.spp} spp ({args.batches} batches), {args.variant}, "
              f"mean {img_means.mean():.6g} +- {se:.2g}, {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
