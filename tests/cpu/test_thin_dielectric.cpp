// test_thin_dielectric.cpp: the thin dielectric sheet (bsdf.h, "Thin
// dielectric"; Mitsuba 3's thindielectric) on the host, and its scene syntax.
//
// R' is checked against the interreflection series summed term by term from
// the single-face reflectance and an independent transmittance (the Fresnel
// amplitude coefficients, as test_bsdf.cpp's Dielectric tests), R' + T' = 1,
// its limits (normal incidence 2 R0 / (1 + R0), grazing 1, index 1 + 1e-6
// nearly 0); the sampler's split between reflection and straight
// transmission by a binomial bound; and the loader's "thin" key.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "kernels/shared/bsdf.h"
#include "kernels/shared/rng.h"
#include "scene/scene.h"
#include "tests/cpu/bsdf_chi2.h"

namespace {

using bsdf_chi2::dir_theta_phi;
using bsdf_chi2::kPi;
using bsdf_chi2::test_rng;

Bsdf thin_bsdf(float ior) {
  return bsdf_chi2::make_bsdf(v3s(0.0f), v3s(0.0f), 1.0f, v3s(0.0f), SPEC_THIN_DIELECTRIC, ior);
}

// Transmittance of one face for unpolarised light from the amplitude
// coefficients t_s, t_p (Born and Wolf 1.5.20), independent of
// fresnel_dielectric's reflection formulas:
// T = (eta cos_t) / cos_i (t_s^2 + t_p^2) / 2, from outside (index 1) into eta.
double face_transmittance(double ci, double eta) {
  double s2 = (1.0 - ci * ci) / (eta * eta);
  double ct = std::sqrt(1.0 - s2);
  double ts = 2.0 * ci / (ci + eta * ct);
  double tp = 2.0 * ci / (eta * ci + ct);
  return eta * ct / ci * 0.5 * (ts * ts + tp * tp);
}

// The sheet's reflectance and transmittance summed path by path: R, TRT,
// TR^3T, ... and TT, TR^2T, ..., with the face's r = 1 - t the same on both
// faces and from both sides (Stokes). Like Mitsuba's, the model sums the
// unpolarised face values (the polarisations summed separately differ by up
// to 20 % at ior 2.4 and oblique incidence: not what it claims to be).
void series(double ci, double eta, double* R, double* T) {
  const double t = face_transmittance(ci, eta), r = 1.0 - t;
  double inner = t * t;  // the power of the path after its first entry and exit
  *R = r;
  *T = 0.0;
  for (int k = 0; k < 4000 && inner > 0.0; ++k) {
    *T += inner;      // leaves through the far face
    *R += inner * r;  // one more bounce inside, out through the near face
    inner *= r * r;
  }
}

}  // namespace

TEST(ThinDielectric, ReflectanceIsTheInterreflectionSeries) {
  for (float ior : {1.1f, 1.5f, 2.4f})
    for (int i = 1; i <= 200; ++i) {
      const float c = i / 200.0f;
      double R, T;
      series(c, ior, &R, &T);
      const float got = thin_dielectric_reflectance(c, ior);
      ASSERT_TRUE(std::isfinite(got));
      EXPECT_NEAR(R + T, 1.0, 1e-9) << "series, ior " << ior << " cos " << c;
      EXPECT_NEAR(got, R, 1e-6) << "ior " << ior << " cos " << c;
      // R' = R + T^2 R / (1 - R^2) with the kernel's own face reflectance, and T'.
      float ct;
      const double r = fresnel_dielectric(c, 1.0f, ior, &ct), t = 1.0 - r;
      EXPECT_NEAR(got, r + t * t * r / (1.0 - r * r), 2e-7) << "ior " << ior << " cos " << c;
      EXPECT_NEAR(got + t * t / (1.0 - r * r), 1.0, 2e-7);  // R' + T' = 1
    }
}

TEST(ThinDielectric, Limits) {
  for (float ior : {1.33f, 1.5f, 2.4f}) {
    const double r0 = ((ior - 1.0) / (ior + 1.0)) * ((ior - 1.0) / (ior + 1.0));
    EXPECT_NEAR(thin_dielectric_reflectance(1.0f, ior), 2.0 * r0 / (1.0 + r0), 1e-6);
    EXPECT_EQ(thin_dielectric_reflectance(0.0f, ior), 1.0f);  // grazing: all reflected
    EXPECT_NEAR(thin_dielectric_reflectance(1e-6f, ior), 1.0f, 1e-4f);
    // From either side alike (the caller passes |cos|).
    EXPECT_EQ(thin_dielectric_reflectance(-0.3f, ior), thin_dielectric_reflectance(0.3f, ior));
  }
  EXPECT_LT(thin_dielectric_reflectance(0.5f, 1.000001f), 1e-6f);  // no index step: transparent
}

TEST(ThinDielectric, SamplingReflectsOrPassesStraightThrough) {
  Rng rng = test_rng(161);
  const int N = 200000;
  for (float ior : {1.5f, 2.4f})
    for (double theta : {0.0, 45.0, 80.0, 89.0}) {
      Bsdf b = thin_bsdf(ior);
      const vec3 wo = dir_theta_phi(theta * kPi / 180.0, 0.7);
      EXPECT_EQ(bsdf_part_albedo(&b, PART_SPEC), 1.0f);
      EXPECT_EQ(bsdf_part_albedo(&b, PART_DIFFUSE), 0.0f);
      EXPECT_EQ(bsdf_part_albedo(&b, PART_LOBE), 0.0f);
      const double R = thin_dielectric_reflectance(wo.z, ior);
      int refl = 0;
      for (int i = 0; i < N; ++i) {
        BsdfSample s;
        ASSERT_TRUE(bsdf_sample(&b, wo, rng_u01(&rng), rng_u01(&rng), rng_u01(&rng), PART_NONSPEC | PART_SPEC, &s));
        ASSERT_EQ(s.part, PART_SPEC);
        ASSERT_EQ(s.pdf, 0.0f);
        ASSERT_EQ(s.weight.x, 1.0f);
        ASSERT_EQ(s.weight.y, 1.0f);
        ASSERT_EQ(s.weight.z, 1.0f);
        ASSERT_EQ(bsdf_radiance_scale(&b, wo, s.wi), 1.0f);  // no refraction, no radiance scaling
        if (s.wi.z > 0.0f) {
          ++refl;
          ASSERT_EQ(s.wi.x, -wo.x);
          ASSERT_EQ(s.wi.y, -wo.y);
          ASSERT_EQ(s.wi.z, wo.z);
        } else {
          ASSERT_EQ(s.wi.x, -wo.x);  // wi = -wo exactly
          ASSERT_EQ(s.wi.y, -wo.y);
          ASSERT_EQ(s.wi.z, -wo.z);
        }
      }
      EXPECT_NEAR(refl, N * R, 5.0 * std::sqrt(N * R * (1.0 - R)) + 0.5) << "ior " << ior << " theta " << theta;
      // No non-specular part: nothing for next-event estimation or MIS.
      const vec3 wi = dir_theta_phi(0.4, 2.0);
      EXPECT_EQ(vmaxc(bsdf_eval(&b, wo, wi, PART_NONSPEC)), 0.0f);
      EXPECT_EQ(bsdf_pdf(&b, wo, wi, PART_NONSPEC | PART_SPEC), 0.0f);
    }
  // Only the specular part requested elsewhere: nothing to pick.
  Bsdf b = thin_bsdf(1.5f);
  BsdfSample s;
  EXPECT_FALSE(bsdf_sample(&b, dir_theta_phi(0.3, 0.1), 0.5f, 0.5f, 0.5f, PART_NONSPEC, &s));
}

namespace {

std::string thin_scene(const std::string& glass, const std::string& extra_object = "") {
  return R"({"camera": {"position": [0, 1, -3], "look_at": [0, 1, 0]},
             "materials": {"m": {"diffuse": [0.5, 0.5, 0.5]}, "glass": )" +
         glass + R"(},
             "objects": [{"shape": "quad", "center": [0, 2, 0], "u": [0.5, 0, 0], "v": [0, 0, 0.5],
                          "emission": {"radiance": [1, 1, 1]}, "material": "m"},
                         {"shape": "quad", "center": [0, 1, 0], "u": [0.5, 0, 0], "v": [0, 0.5, 0], "material": "glass"})" +
         extra_object + "]}";
}

std::string load_error(const std::string& text, std::string* where) {
  try {
    quasar::load_scene_from_string(text, "inline.json", "");
  } catch (const quasar::SceneError& e) {
    *where = e.json_path();
    return e.what();
  }
  ADD_FAILURE() << "loaded: " << text;
  return "";
}

}  // namespace

TEST(ThinDielectric, SceneKey) {
  auto glass = [](const quasar::Scene& s) -> const Material& {
    for (size_t i = 0; i < s.material_names.size(); ++i)
      if (s.material_names[i] == "glass") return s.materials[i];
    ADD_FAILURE() << "no material glass";
    return s.materials[0];
  };
  quasar::Scene s = quasar::load_scene_from_string(thin_scene(R"({"dielectric": {"ior": 1.5, "thin": true}})"), "inline.json", "");
  const Material& m = glass(s);
  EXPECT_EQ(m.spec_kind, SPEC_THIN_DIELECTRIC);
  EXPECT_FLOAT_EQ(m.ior, 1.5f);
  EXPECT_EQ(m.two_sided, 1);
  EXPECT_EQ(m.qs_mask, 0);
  EXPECT_TRUE(s.features & FEAT_DIELECTRIC);
  s = quasar::load_scene_from_string(thin_scene(R"({"dielectric": {"ior": 1.5, "thin": false}})"), "inline.json", "");
  EXPECT_EQ(glass(s).spec_kind, SPEC_DIELECTRIC);

  std::string where;
  std::string msg = load_error(thin_scene(R"({"dielectric": {"ior": 1.5, "thin": true}, "two_sided": false})"), &where);
  EXPECT_EQ(where, "/materials/glass/two_sided") << msg;
  EXPECT_NE(msg.find("both sides"), std::string::npos) << msg;
  msg = load_error(thin_scene(R"({"dielectric": {"ior": 1.5, "thin": 1}})"), &where);
  EXPECT_EQ(where, "/materials/glass/dielectric/thin") << msg;
  // A closed box of thin glass holding a medium: refused, naming the object's material.
  msg = load_error(thin_scene(R"({"dielectric": {"ior": 1.5, "thin": true}})",
                              R"(, {"shape": "box", "min": [-0.1, 0.4, -0.1], "max": [0.1, 0.6, 0.1], "material": "glass",
                                    "medium": {"sigma_s": [1, 1, 1], "sigma_a": [0, 0, 0]}})"),
                   &where);
  EXPECT_EQ(where, "/objects/2/material") << msg;
  EXPECT_NE(msg.find("thin dielectric cannot bound a medium"), std::string::npos) << msg;
}
