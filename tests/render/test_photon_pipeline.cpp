// The photon pipeline (photon/photon_map.h): with --photon-pipeline on, the
// next pass's photons are traced while the host builds this pass's kd-tree,
// into a buffer of their own. Each pass's photons depend on its parameters
// alone, so every layer of the film, the last pass's photon records and the
// illuminance maps equal those of passes run one after the other, bit for
// bit: at BDD 1 (one tree per component) and BDD 0 (one tree), after a
// buffer overflow, when the pass announced is not the one run next (its
// photons are discarded), and with sensor meshes (the records' triangles).
// The overlap is measured (PassStats::photon_overlap_s > 0), so the test
// fails if the pipeline silently runs passes one after the other.
#include <cstring>

#include "render_harness.h"

namespace quasar::test {
namespace {

struct PipelineRun {
  std::vector<std::vector<float>> layers;
  std::vector<Photon> photons;
  std::vector<double> illuminance;
  double overlap_s = 0.0;
  long long capacity = 0;
};

// Runs the passes `order` (indices), each announcing `announce[k]` as the
// next (-1: none), with the pipeline on or off.
PipelineRun run_passes(const Scene& scene, RenderOptions o, bool on, const std::vector<long long>& order,
                       const std::vector<long long>& announce) {
  o.photon_pipeline = on ? "on" : "off";
  Renderer r(scene, test_context(), o);
  PipelineRun out;
  for (size_t k = 0; k < order.size(); ++k) out.overlap_s += r.run_pass(order[k], announce[k]).photon_overlap_s;
  for (int l = 0; l < LAYER_COUNT; ++l) out.layers.push_back(r.film().layer(l));
  out.photons = r.photons();
  if (r.illuminance()) out.illuminance = r.illuminance()->sums();
  out.capacity = r.photon_map()->capacity();
  return out;
}

void expect_same_run(const PipelineRun& on, const PipelineRun& off) {
  ASSERT_EQ(on.layers.size(), off.layers.size());
  for (size_t l = 0; l < on.layers.size(); ++l) EXPECT_EQ(on.layers[l], off.layers[l]) << "layer " << l;
  ASSERT_EQ(on.photons.size(), off.photons.size());
  EXPECT_EQ(0, std::memcmp(on.photons.data(), off.photons.data(), on.photons.size() * sizeof(Photon)))
      << "the last pass's photon records differ";
  EXPECT_EQ(on.illuminance, off.illuminance);
}

Scene pipeline_scene(const std::string& path) {
  Scene s = load_scene(path);
  s.camera.width = 24;
  s.camera.height = 24;
  return s;
}

RenderOptions pipeline_options(Method m, int bdd, long long photons) {
  RenderOptions o;
  o.method = m;
  o.bdd = bdd;
  o.photons = photons;
  o.seed = render_seed(17);
  return o;
}

const std::vector<long long> kOrder = {0, 1, 2}, kAnnounced = {1, 2, -1};

TEST(PhotonPipeline, SameImagesAsPassesOneAfterTheOther) {
  const Scene s = pipeline_scene(scene_path("cornell_box.json"));
  for (int bdd : {1, 0}) {
    SCOPED_TRACE("bdd " + std::to_string(bdd));
    RenderOptions o = pipeline_options(bdd ? Method::Standard : Method::QuasiSpecular, bdd, 20000);
    PipelineRun on = run_passes(s, o, true, kOrder, kAnnounced), off = run_passes(s, o, false, kOrder, kAnnounced);
    expect_same_run(on, off);
    EXPECT_GT(on.overlap_s, 0.0) << "no pass's photons were traced during the pass before";
    EXPECT_EQ(off.overlap_s, 0.0);
    EXPECT_GT(on.photons.size(), 1000u);
  }
  // The comparison can fail: another seed's film differs.
  RenderOptions o = pipeline_options(Method::Standard, 1, 20000);
  PipelineRun a = run_passes(s, o, true, kOrder, kAnnounced);
  o.seed += 1;
  PipelineRun b = run_passes(s, o, true, kOrder, kAnnounced);
  EXPECT_NE(a.layers[LAYER_BEAUTY], b.layers[LAYER_BEAUTY]);
}

// A buffer far too small overflows in the first pass (retraced at a larger
// capacity); a pass announced but not run next is discarded, and the pass
// run instead is traced afresh.
TEST(PhotonPipeline, OverflowAndAWrongAnnouncementKeepTheImages) {
  const Scene s = pipeline_scene(scene_path("cornell_box.json"));
  RenderOptions o = pipeline_options(Method::Standard, 1, 20000);
  o.max_stored = 500;
  PipelineRun on = run_passes(s, o, true, kOrder, kAnnounced), off = run_passes(s, o, false, kOrder, kAnnounced);
  expect_same_run(on, off);
  EXPECT_GT(on.capacity, 500);
  o.max_stored = 0;
  PipelineRun wrong = run_passes(s, o, true, kOrder, {5, 2, -1});
  PipelineRun plain = run_passes(s, o, false, kOrder, {-1, -1, -1});
  expect_same_run(wrong, plain);
}

TEST(PhotonPipeline, SensorMeshesSeeTheSamePhotons) {
  const Scene s = pipeline_scene(std::string(QUASAR_SOURCE_DIR) + "/tests/data/sensor_dome.json");
  ASSERT_EQ(s.sensors.size(), 1u);
  RenderOptions o = pipeline_options(Method::Standard, 0, 50000);
  PipelineRun on = run_passes(s, o, true, kOrder, kAnnounced), off = run_passes(s, o, false, kOrder, kAnnounced);
  ASSERT_FALSE(on.illuminance.empty());
  expect_same_run(on, off);
  EXPECT_GT(on.overlap_s, 0.0);
}

}  // namespace
}  // namespace quasar::test
