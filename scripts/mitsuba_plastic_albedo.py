"""Directional albedo of Mitsuba 3's roughplastic (GGX, white diffuse base,
int_ior 1.49, ext_ior 1, linear) at a few roughnesses and angles, by 2^20 BSDF
samples each: the reference data of tests/cpu/test_microfacet.cpp
(Plastic.WhiteFurnaceMatchesMitsuba), written to tests/data/mitsuba/roughplastic_albedo.csv.
Run: scripts/mitsuba-refs.sh sets up the venv; then
  DRJIT_LIBLLVM_PATH=... /work/venv-mi/bin/python scripts/mitsuba_plastic_albedo.py > tests/data/mitsuba/roughplastic_albedo.csv"""
import math

import drjit as dr
import mitsuba as mi

mi.set_variant("llvm_ad_rgb")
N = 1 << 20
print("alpha,theta_deg,albedo,stderr")
for alpha in [0.1, 0.25, 0.5, 1.0]:
    b = mi.load_dict({"type": "roughplastic", "distribution": "ggx", "alpha": alpha, "int_ior": 1.49,
                      "ext_ior": 1.0, "diffuse_reflectance": {"type": "rgb", "value": 1.0}, "nonlinear": False})
    for th in [0, 45, 80, 89]:
        t = math.radians(th)
        si = dr.zeros(mi.SurfaceInteraction3f, N)
        si.wi = mi.Vector3f(math.sin(t) * math.cos(0.2), math.sin(t) * math.sin(0.2), math.cos(t))
        si.n = mi.Normal3f(0, 0, 1)
        si.sh_frame = mi.Frame3f(si.n)
        sampler = mi.load_dict({"type": "independent"})
        sampler.seed(1, N)
        _, w = b.sample(mi.BSDFContext(), si, sampler.next_1d(), sampler.next_2d())
        m = float(dr.mean(w.x)[0]) if hasattr(dr.mean(w.x), "__getitem__") else float(dr.mean(w.x))
        m2 = float(dr.mean(w.x * w.x)[0]) if hasattr(dr.mean(w.x), "__getitem__") else float(dr.mean(w.x * w.x))
        print("%g,%d,%.6f,%.6f" % (alpha, th, m, math.sqrt(max(0.0, m2 - m * m) / N)))
