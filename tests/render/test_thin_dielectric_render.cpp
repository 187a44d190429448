// A thin dielectric pane (bsdf.h "Thin dielectric") through every integrator:
// a pane of thin glass (ior 2, so that its reflection R' = 0.2 at normal
// incidence shows) standing in front of the tall block, turned towards the
// red wall. The camera sees the block through it and the red wall in it; the
// floor in front of it is lit through it, which the path tracer finds only by
// BSDF sampling (the pane blocks shadow rays, as Mitsuba's does) and the
// photon methods by photons crossing it. Block z-tests against the
// path-traced reference, as in test_microfacet_render.cpp:
//  - scenes/cornell_box.json with the pane, standard method;
//  - scenes/cornell_microfacet.json with the pane, quasi-specular method: its
//    polished gold block is Fs, so the pane's specular paths meet the split
//    (in the plain box every part is Fd and qs is the standard method).
#include <algorithm>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "render_harness.h"

namespace quasar::test {

namespace {

// `file` (under scenes/) with the pane added.
Scene pane_box(const std::string& file) {
  std::ifstream in(scene_path(file));
  std::stringstream ss;
  ss << in.rdbuf();
  nlohmann::json j = nlohmann::json::parse(ss.str());
  j["materials"]["thin_glass"] = {{"dielectric", {{"ior", 2.0}, {"thin", true}}}};
  j["objects"].push_back({{"name", "pane"},
                          {"shape", "quad"},
                          {"center", {0.43, 0.15, 0.14}},
                          {"u", {0.10, 0.0, 0.04}},
                          {"v", {0.0, 0.15, 0.0}},
                          {"material", "thin_glass"}});
  Scene scene = load_scene_from_string(j.dump(), scene_path(file), scene_path(""));
  const auto it = std::find(scene.material_names.begin(), scene.material_names.end(), "thin_glass");
  EXPECT_NE(it, scene.material_names.end());
  if (it != scene.material_names.end())
    EXPECT_EQ(scene.materials[size_t(it - scene.material_names.begin())].spec_kind, SPEC_THIN_DIELECTRIC);
  EXPECT_TRUE(scene.features & FEAT_DIELECTRIC);
  return scene;
}

}  // namespace

TEST(ThinDielectricRender, PaneInTheBoxStandard) {
  Scene scene = pane_box("cornell_box.json");
  const PassSet ref = material_reference(scene, 1601);
  expect_material_render_matches(scene, material_photon_options(Method::Standard, 1, 1602), ref,
                                 "thin pane, box, standard bdd 1");
}

TEST(ThinDielectricRender, PaneWithPolishedGoldQuasiSpecular) {
  Scene scene = pane_box("cornell_microfacet.json");
  EXPECT_TRUE(scene.features & FEAT_QS);  // the gold's lobe is Fs
  const PassSet ref = material_reference(scene, 1601);
  expect_material_render_matches(scene, material_photon_options(Method::QuasiSpecular, 1, 1602), ref,
                                 "thin pane, polished gold, qs bdd 1");
}

}  // namespace quasar::test
