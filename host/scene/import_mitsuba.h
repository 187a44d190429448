// import_mitsuba.h: a Mitsuba 3 XML scene (a subset) to a Quasar scene
// document (docs/scene-format.md, "Importing Mitsuba 3 scenes").
//
// The importer writes the JSON that the loader (scene_loader.cpp) then
// validates and loads, so that an imported scene obeys the same rules as one
// written by hand and `quasar import` can show the conversion. Geometry is
// baked: every shape becomes an inline mesh in world space (Mitsuba's
// to_world applied), except a sphere, which becomes Quasar's icosphere.
// Everything the subset does not convert is an error or a warning naming the
// plugin and its line; nothing is dropped silently.
#ifndef QUASAR_SCENE_IMPORT_MITSUBA_H
#define QUASAR_SCENE_IMPORT_MITSUBA_H

#include <map>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "scene/scene.h"

namespace quasar {

struct MitsubaImportOptions {
  // Values for the scene's $parameters; they override its <default> elements.
  std::map<std::string, std::string> defines;
  size_t max_triangles = size_t(1) << 24;  // SceneLimits::max_triangles
  bool confine_paths = false;               // SceneLimits::confine_paths
};

struct MitsubaImport {
  nlohmann::json scene;               // the Quasar scene document
  std::vector<std::string> warnings;  // "line N: <plugin>: ...", for Scene::warnings
  // The XML line each converted object and material came from, by its JSON
  // pointer ("/objects/3", "/materials/gold"), for errors the loader raises.
  std::vector<std::pair<std::string, int>> origins;
};

// Converts the Mitsuba XML file `path`. Throws SceneError naming the file and
// the line (and column) of the offending element or attribute.
MitsubaImport import_mitsuba_file(const std::string& path, const MitsubaImportOptions& opt = {});
MitsubaImport import_mitsuba_string(const std::string& xml_text, const std::string& virtual_path,
                                    const std::string& base_dir, const MitsubaImportOptions& opt = {});

// import_mitsuba_file, then the loader on its result; loader errors are
// reported at the XML line of the object or material they concern, and the
// import's warnings join the scene's.
Scene load_mitsuba_scene(const std::string& path, const SceneLimits& limits = {},
                         const std::map<std::string, std::string>& defines = {});

// True when `path` names a Mitsuba XML file (by its extension, .xml).
bool is_mitsuba_path(const std::string& path);

}  // namespace quasar

#endif
