// The photon methods' direct light (E0's next-event part) under MIS against
// the scattering the camera path samples (kernels/shared/photon_integrator.h):
// a polished conductor floor (GGX alpha 0.01, half-width 0.7 deg) under a
// small sphere lamp (2.6 deg across from the highlight), where next-event
// estimation alone is heavy-tailed (a lamp sample lands in the narrow lobe
// rarely, then with a large weight). The direct layer of the standard method
// (BDD 0, where the floor vertex is the path's last and its sampled ray is
// traced for the lamp only, and BDD 1) and of the quasi-specular method (the
// floor is Fs); nothing else in the scene, so the direct layer is the same
// light in every method, against the path tracer's direct layer:
// unbiased (block z-tests; counting a path twice, both weights 1, fails) and
// with its noise (per-pixel relMSE of the first 16 passes against a 16x-spp
// path-traced image) below the bound set between the measured figures with
// and without MIS (docs/method-notes.md, "MIS of the direct light").
// The block comparisons take 64 passes: the image mean's spread at 16 passes
// of 4 spp was 1.3 % (30 seeds), so the 2 % bound on the mean ratio failed one
// seed in seven, and the 16 passes' variance estimates of 8 blocks made the
// relMSE bound fail at two of four seeds (mean ratio 1.026 and 1.028, while
// 16 384 spp of the same method and the path tracer agree within 0.1 %).
#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "render_harness.h"

namespace quasar::test {

namespace {

Scene polished_floor_small_lamp() {
  return load_scene_from_string(R"({
    "camera": {"position": [0, 0.4, -1.0], "look_at": [0, 0, -0.1], "fov": 40, "resolution": [64, 64]},
    "materials": {
      "polished": {"conductor": {"eta": [0.18, 0.42, 1.37], "k": [3.42, 2.35, 1.77], "alpha": 0.01}},
      "lamp": {"diffuse": [0.0, 0.0, 0.0]}
    },
    "objects": [
      {"shape": "quad", "vertices": [[-1, 0, -1.2], [-1, 0, 1], [1, 0, 1], [1, 0, -1.2]], "material": "polished"},
      {"shape": "sphere", "exact": true, "center": [0, 0.5, 0.3], "radius": 0.04, "material": "lamp",
       "emission": {"radiance": [40, 40, 40]}}
    ]
  })", "polished_floor.json", ".");
}

// Mean over pixels with signal (above 2 % of the image mean) of the squared
// relative error of a's mean image against b's, channels averaged.
double pixel_rel_mse(const PassSet& a, const PassSet& b) {
  const std::vector<double> ma = a.mean(), mb = b.mean();
  double mean = 0;
  for (double v : mb) mean += v;
  mean /= (double)mb.size();
  double sum = 0;
  int n = 0;
  for (size_t i = 0; i + 2 < mb.size(); i += 3) {
    double va = (ma[i] + ma[i + 1] + ma[i + 2]) / 3, vb = (mb[i] + mb[i + 1] + mb[i + 2]) / 3;
    if (vb < 0.02 * mean) continue;
    sum += (va - vb) * (va - vb) / (vb * vb);
    ++n;
  }
  return n ? sum / n : 0.0;
}

// The first n passes of s.
PassSet first_passes(const PassSet& s, int n) {
  PassSet r = s;
  r.passes.resize(std::min<size_t>((size_t)n, s.passes.size()));
  return r;
}

}  // namespace

TEST(PhotonMis, PolishedFloorUnderSmallLampDirectLayer) {
  Scene scene = polished_floor_small_lamp();
  const int w = 64, passes = 64, noise_passes = 16, spp = 4;
  const struct {
    Method method;
    int bdd;
    const char* name;
    // Per-pixel relMSE bound, between the figures with and without MIS. With
    // the camera paths' QMC samples (kernels/shared/rng.h), MIS: 0.0057-0.0063
    // at four seeds in every case; next-event estimation alone at standard
    // BDD 0's last vertex (PHOTON_MIS_LAST_RAY 0): 0.011 and 0.0122 at two
    // (with independent samples the figures were 0.0093 and 0.0167, bound 0.013).
    double bound;
  } kCases[] = {{Method::Standard, 0, "standard bdd 0", 0.0085},
                {Method::Standard, 1, "standard bdd 1", 0.0085},
                {Method::QuasiSpecular, 0, "qs bdd 0", 0.0085}};
  // The path-traced images of each BDD (the direct layer follows it), rendered once.
  std::map<int, std::pair<PassSet, PassSet>> pt_images;  // bdd -> (reference, equal spp)
  for (const auto& k : kCases) {
    if (pt_images.count(k.bdd)) continue;
    RenderOptions pt;
    pt.method = Method::PathTrace;
    pt.bdd = k.bdd;
    pt.seed = render_seed(1300);
    pt.spp_per_pass = 16 * spp;
    PassSet ref = render_passes(scene, pt, passes, w, w, LAYER_DIRECT);
    expect_finite(ref);
    pt.seed = render_seed(1301);
    pt.spp_per_pass = spp;
    pt_images[k.bdd] = {std::move(ref), render_passes(scene, pt, noise_passes, w, w, LAYER_DIRECT)};
  }
  for (const auto& k : kCases) {
    const PassSet& ref = pt_images[k.bdd].first;
    const PassSet& pt_equal = pt_images[k.bdd].second;
    RenderOptions o = material_photon_options(k.method, k.bdd, 83);
    o.photons = 20000;  // the direct layer takes no photons
    o.spp_per_pass = spp;
    const PassSet got = render_passes(scene, o, passes, w, w, LAYER_DIRECT);
    expect_finite(got);
    BlockComparison c = compare_blocks(got, ref, 8);
    const double e_got = pixel_rel_mse(first_passes(got, noise_passes), ref);
    const double e_pt = pixel_rel_mse(pt_equal, ref);
    std::printf("%-16s direct: relMSE %.2e (noise %.2e) max|z| %.2f over %d blocks, mean ratio %.4f; per-pixel "
                "relMSE %.3g (path tracer at equal spp %.3g)\n  largest:%s\n",
                k.name, c.rel_mse, c.noise_rel_mse, c.max_abs_z, c.blocks, c.mean_ratio, e_got, e_pt,
                c.worst.c_str());
    EXPECT_GT(c.blocks, 0) << k.name;
    EXPECT_LT(c.max_abs_z, z_bound(c.blocks)) << k.name;
    EXPECT_LT(c.rel_mse, 1.5 * c.noise_rel_mse + 3e-4) << k.name;
    EXPECT_NEAR(c.mean_ratio, 1.0, 0.02) << k.name;
    EXPECT_LT(e_got, k.bound) << k.name;
  }
}

}  // namespace quasar::test
