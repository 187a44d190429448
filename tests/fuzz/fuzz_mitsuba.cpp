// libFuzzer target: the Mitsuba XML importer and the loader on its output
// (host/scene/import_mitsuba.h). The contract: a scene or a SceneError; any
// other exception, crash, leak, sanitizer report or hang is a finding.
// Relative file names resolve against tests/data/mitsuba (icosphere.ply).
#include <cstddef>
#include <cstdint>
#include <string>

#include "scene/import_mitsuba.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  quasar::MitsubaImportOptions opt;
  opt.max_triangles = size_t(1) << 16;
  quasar::SceneLimits limits;
  limits.max_triangles = size_t(1) << 16;
  limits.max_texels = size_t(1) << 20;
  std::string text(reinterpret_cast<const char*>(data), size);
  try {
    quasar::MitsubaImport im = quasar::import_mitsuba_string(text, "fuzz.xml", QUASAR_SOURCE_DIR "/tests/data/mitsuba", opt);
    quasar::Scene s = quasar::load_scene_from_string(im.scene.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                                                     "fuzz.xml", QUASAR_SOURCE_DIR "/tests/data/mitsuba", limits);
    (void)s;
  } catch (const quasar::SceneError&) {
  }
  return 0;
}
