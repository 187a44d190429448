// The volume photon estimate (kernels/shared/volume_gather.h) is normalised:
// photons of power phi spread uniformly over a cube of volume V with
// isotropic directions carry, per unit volume and solid angle, N phi / (4 pi V),
// and since every phase function averages to 1 / (4 pi) over the sphere of
// directions, L_s = N phi / (4 pi V) for any g. Surface photons (with a
// normal) sharing the positions must be ignored.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "kernels/shared/sampling.h"
#include "kernels/shared/volume_gather.h"
#include "photon/kdtree_build.h"
#include "kernels/shared/photon_nrm.h"

namespace quasar {

TEST(VolumeGather, UniformIsotropicCloudIsNormalised) {
  std::mt19937 gen(12345);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = 200000;
  const float phi = 0.01f;
  std::vector<Photon> ph;
  for (int i = 0; i < n; ++i) {
    Photon p{};
    for (int a = 0; a < 3; ++a) p.pos[a] = 2.0f * u(gen) - 1.0f;  // cube [-1, 1]^3, V = 8
    vec3 w = sample_uniform_sphere(u(gen), u(gen));
    vstore3(p.wi, w);
    p.power[0] = p.power[1] = p.power[2] = phi;
    p.tag = i % 3;  // E0, Eqc, Ed in turn
    p.nrm = PHOTON_NRM_NONE;
    ph.push_back(p);
    Photon s = p;  // a surface photon at the same place, much brighter
    s.power[0] = s.power[1] = s.power[2] = 100.0f;
    s.nrm = photon_nrm_encode(v3(0, 0, 1));
    ph.push_back(s);
  }
  build_photon_kdtree(ph);
  const double want = n * phi / (4.0 * M_PI * 8.0);
  const float r = 0.5f;
  for (float g : {0.0f, 0.6f, -0.3f}) {
    for (vec3 x : {v3(0, 0, 0), v3(0.3f, -0.2f, 0.1f)}) {
      vec3 wo = vnormalize(v3(0.3f, 0.5f, -0.8f));
      int take[3] = {1, 1, 1};
      vec3 acc[3];
      volume_gather(ph.data(), (int)ph.size(), x, wo, g, r, take, acc);
      double got = acc[0].x + acc[1].x + acc[2].x;
      // Poisson noise of a sum of weights: var = sum of squared weights.
      double inv_v = 3.0 / (4.0 * M_PI * r * r * r), var = 0;
      for (const Photon& p : ph) {
        if (p.nrm != PHOTON_NRM_NONE || kd_dist2(&p, x) >= r * r) continue;
        double w = phi * hg_eval(g, -vdot(v3a(p.wi), wo)) * inv_v;
        var += w * w;
      }
      double z = (got - want) / std::sqrt(var);
      std::printf("volume gather g %.1f: %.5f vs %.5f (z %.2f)\n", g, got, want, z);
      EXPECT_LT(std::fabs(z), 4.0) << "g " << g;
      // Each tag holds a third.
      EXPECT_NEAR(acc[1].x / got, 1.0 / 3.0, 0.05);
      int only_ed[3] = {0, 0, 1};
      volume_gather(ph.data(), (int)ph.size(), x, wo, g, r, only_ed, acc);
      EXPECT_EQ(acc[0].x, 0.0f);
      EXPECT_EQ(acc[1].x, 0.0f);
      EXPECT_GT(acc[2].x, 0.0f);
    }
  }
}

// Near a plane boundary the ball sticks out of the medium: photons uniform in
// the half cube z < 0 give, at depth h below z = 0, the density times the
// ball's inside fraction, which volume_ball_inside_fraction must undo.
TEST(VolumeGather, BallInsideFractionUndoesThePlaneCut) {
  EXPECT_FLOAT_EQ(volume_ball_inside_fraction(0.0f, 1.0f), 0.5f);
  EXPECT_FLOAT_EQ(volume_ball_inside_fraction(1.0f, 1.0f), 1.0f);
  EXPECT_FLOAT_EQ(volume_ball_inside_fraction(2.0f, 1.0f), 1.0f);
  EXPECT_FLOAT_EQ(volume_ball_inside_fraction(-0.1f, 1.0f), 0.5f);
  // Monotone between.
  for (float h = 0.0f; h < 1.0f; h += 0.05f)
    EXPECT_LT(volume_ball_inside_fraction(h, 1.0f), volume_ball_inside_fraction(h + 0.05f, 1.0f));
  std::mt19937 gen(777);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  const int n = 400000;
  const float phi = 0.01f;
  std::vector<Photon> ph;
  for (int i = 0; i < n; ++i) {
    Photon p{};
    p.pos[0] = 2.0f * u(gen) - 1.0f;
    p.pos[1] = 2.0f * u(gen) - 1.0f;
    p.pos[2] = -u(gen);  // half cube [-1, 1]^2 x [-1, 0], V = 4
    vstore3(p.wi, sample_uniform_sphere(u(gen), u(gen)));
    p.power[0] = p.power[1] = p.power[2] = phi;
    p.tag = TAG_ED;
    p.nrm = PHOTON_NRM_NONE;
    ph.push_back(p);
  }
  build_photon_kdtree(ph);
  const double want = n * phi / (4.0 * M_PI * 4.0);
  const float r = 0.3f;
  int take[3] = {1, 1, 1};
  for (float h : {0.0f, 0.05f, 0.15f, 0.3f}) {
    vec3 x = v3(0.1f, -0.05f, -h), acc[3];
    volume_gather(ph.data(), (int)ph.size(), x, v3(0, 0, 1), 0.0f, r, take, acc);
    double got = acc[2].x / volume_ball_inside_fraction(h, r);
    // Poisson: relative sd 1 / sqrt(expected count in the inside part).
    double count = n / 4.0 * (4.0 / 3.0 * M_PI * r * r * r) * volume_ball_inside_fraction(h, r);
    double z = (got / want - 1.0) * std::sqrt(count);
    std::printf("plane-cut gather depth %.2f r: %.5f vs %.5f (z %.2f), uncorrected %.5f\n", h / r, got, want, z,
                acc[2].x);
    EXPECT_LT(std::fabs(z), 4.0) << "h " << h;
  }
}

}  // namespace quasar
