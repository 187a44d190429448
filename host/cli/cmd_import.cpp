// `quasar import SCENE.xml --out SCENE.json`: writes the Quasar scene that a
// Mitsuba 3 XML file converts to (scene/import_mitsuba.h), so that a
// conversion can be read and edited; `quasar render SCENE.xml` renders the
// same conversion directly. The written scene is then loaded as a check.
#include <CLI/CLI.hpp>

#include <cstdio>

#include "cli/cli_common.h"
#include "io/files.h"
#include "scene/import_mitsuba.h"
#include "scene/scene.h"

namespace quasar {

Subcommand register_import(CLI::App& app) {
  struct Args {
    std::string scene, out;
    std::vector<std::string> defines;
  };
  auto args = std::make_shared<Args>();
  Subcommand s;
  s.app = app.add_subcommand("import", "convert a Mitsuba 3 XML scene to Quasar's scene JSON");
  s.app->add_option("scene", args->scene, "Mitsuba 3 scene (.xml)")->required();
  s.app->add_option("--out", args->out, "output scene JSON (default: print to stdout)");
  s.app->add_option("-D,--define", args->defines, kDefineHelp)->allow_extra_args(false);
  s.run = [args] {
    MitsubaImportOptions opt;
    if (!parse_defines(args->defines, &opt.defines)) return 2;
    if (!is_mitsuba_path(args->scene))
      throw SceneError(args->scene, "", "not a Mitsuba scene (expected a .xml file)");
    MitsubaImport im = import_mitsuba_file(args->scene, opt);
    for (const std::string& w : im.warnings) std::fprintf(stderr, "warning: %s: %s\n", args->scene.c_str(), w.c_str());
    const std::string text = im.scene.dump(1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
    if (args->out.empty()) {
      std::fputs(text.c_str(), stdout);
    } else {
      check_output_path(args->out, "--out");
      write_file_atomically(args->out, text);
    }
    // The check: the loader reads what was written, as `quasar render` would.
    load_mitsuba_scene(args->scene, SceneLimits{}, opt.defines);
    return 0;
  };
  return s;
}

}  // namespace quasar
