#include "cli/commands.h"

#include <CLI/CLI.hpp>

#include <climits>
#include <cmath>
#include <cstdio>
#include <exception>
#include <map>

#include "cli/cli_common.h"
#include "dist/comm.h"
#include "kernels/shared/path_depth.h"
#include "render/render_job.h"
#include "render/renderer.h"
#include "scene/scene.h"

namespace quasar {

int cmd_render(const RenderOptions& opt) {
  JobResult r = run_render_job(opt);
  if (r.interrupted) {
    if (!Comm::root()) return 128 + g_interrupt_signal.load();  // rank 0 reports
    std::fprintf(stderr, "interrupted by signal %d: wrote the image so far (%lld spp) to %s\n",
                 g_interrupt_signal.load(), (long long)r.film.samples, opt.out.c_str());
    return 128 + g_interrupt_signal.load();
  }
  return 0;
}

CLI::Validator finite_range(double lo, double hi) {
  const std::string range = CLI::detail::to_string(lo) + " to " + CLI::detail::to_string(hi);
  return CLI::Validator(
      [lo, hi, range](std::string& text) -> std::string {
        double x = 0.0;
        if (!CLI::detail::lexical_cast(text, x)) return "Value " + text + " is not a number";
        if (!std::isfinite(x)) return "Value " + text + " is not a finite number";
        if (x < lo || x > hi) return "Value " + text + " not in range " + range;
        return "";
      },
      "FLOAT in " + range);
}

bool parse_defines(const std::vector<std::string>& defines, std::map<std::string, std::string>* out) {
  for (const std::string& d : defines) {
    const size_t eq = d.find('=');
    if (eq == std::string::npos || eq == 0) {
      std::fprintf(stderr, "error: --define %s: expected NAME=VALUE\n", d.c_str());
      return false;
    }
    (*out)[d.substr(0, eq)] = d.substr(eq + 1);
  }
  return true;
}

static void add_render_options(CLI::App* sub, RenderOptions& o, std::string& method, std::string& variant,
                               std::vector<std::string>& defines) {
  sub->add_option("scene", o.scene, "scene file (JSON, docs/scene-format.md; Mitsuba 3 XML: .xml; glTF 2.0: .gltf, .glb)")->required();
  sub->add_option("--camera", o.camera, "glTF scenes: the camera (node or camera name) to render from (default: the first)");
  sub->add_option("-D,--define", defines, kDefineHelp)->allow_extra_args(false);  // one each: `-D a=1 scene.xml` works
  sub->add_option("--method", method, "pt (path tracing, the reference) | standard (photon maps, BDD) | qs (quasi-specular)")
      ->check(CLI::IsMember({"pt", "standard", "qs"}));
  sub->add_option("--bdd", o.bdd, "backward diffuse depth N (0..8)")->check(CLI::Range(0, 8));
  sub->add_option("--pt-kernel", o.pt_kernel,
                  "path tracer's kernels: mega (one kernel a path) | wavefront (a kernel a stage; scenes with media "
                  "take mega); default: QUASAR_PT_KERNEL, else mega")
      ->transform(CLI::CheckedTransformer(std::map<std::string, PtKernel>{{"mega", PtKernel::Mega},
                                                                          {"wavefront", PtKernel::Wavefront}}));
  sub->add_option("--features-always", o.features_always,
                  "features compiled into every program besides the scene's, e.g. checker|point|spot: scenes that "
                  "differ only in them share a binary (same image; default: QUASAR_FEATURES_ALWAYS, else none)");
  sub->add_option("--variant", variant, "quasi-specular variant: main (eq. 13) | alt (eq. 15)")
      ->check(CLI::IsMember({"main", "alt"}));
  auto* spp = sub->add_option("--spp", o.spp, "samples per pixel (total)")->check(CLI::Range(1, 1 << 30));
  auto* tm = sub->add_option("--time", o.time_s, "wall-clock budget in seconds")->check(finite_range(0.001, 1e7));
  spp->excludes(tm);
  o.spp_per_pass = 0;  // unless given: the scene's "render" block, else default_spp_per_pass (render_job.h)
  sub->add_option("--spp-per-pass", o.spp_per_pass,
                  "camera samples per pixel per pass (default: the scene's render.spp_per_pass, else with --method "
                  "pt (QMC within a pass) with --spp up to 64, at most --spp / 8 and a divisor of it; with --time 16, "
                  "then doubled after the first pass while the budget holds 8 such passes; at most 2^22 samples a "
                  "pass; 1 with the photon methods)")
      ->check(CLI::Range(1, 4096));
  sub->add_option("--photons", o.photons, "photons emitted per pass")->check(CLI::Range(1LL, 10000000000LL));
  sub->add_option("--max-stored", o.max_stored,
                  "photon buffer capacity (default " + std::to_string(kPhotonsStoredPerEmitted) + " x --photons)")
      ->check(CLI::Range(1LL, (long long)INT_MAX));  // the kernels count photons in 32 bits
  sub->add_option("--knn", o.knn, "k nearest photons (0: fixed radius)")->check(CLI::Range(0, 64));
  // Bounded so that r^2 and 1 / (pi r^2) of the density estimate stay normal floats.
  sub->add_option("--radius", o.radius,
                  "gather radius, scene units; alone it is fixed (default: shrinking from scene radius / 50, "
                  "see --alpha)")
      ->check(finite_range(1e-15, 1e15));
  sub->add_option("--kernel", o.gather_kernel, "density-estimation kernel: 0 constant, 1 cone, 2 Epanechnikov")
      ->check(CLI::Range(0, 2));
  sub->add_option("--alpha", o.alpha,
                  "radius shrinking per pass (progressive photon mapping); default 0.7, or 1 (fixed) with --radius; "
                  "1 = off (fixed radius, scene radius / 100 unless --radius)")
      ->check(finite_range(0.01, 1.0));
  sub->add_option("--max-depth", o.max_depth,
                  "cap on scattering events per path (default: the scene's render.max_depth, else none: paths "
                  "end by Russian roulette); 0 = none")
      ->check(CLI::Range(0, PATH_SAFETY_EVENTS));
  sub->add_option("--cut-probe", o.cut_probe,
                  "with --max-depth: share of the cut camera paths that go on to measure what the cap cuts")
      ->check(finite_range(0.01, 1.0));
  sub->add_option("--target-error", o.target_error,
                  "stop once the estimated relMSE (noise) of the image is at most this (with --spp/--time: "
                  "whichever comes first)")
      ->check(finite_range(1e-12, 1e6));
  // As the scene format's "resolution"; the product is checked against 2^26 with the film's memory (job_files.h).
  sub->add_option("--width", o.width, "image width (default: the scene's)")->check(CLI::Range(1, 16384));
  sub->add_option("--height", o.height, "image height (default: the scene's)")->check(CLI::Range(1, 16384));
  sub->add_flag("--photon-direct", o.photon_direct, "direct light from photons instead of next-event estimation");
  sub->add_option("--photon-pipeline", o.photon_pipeline,
                  "on: trace the next pass's photons while the host builds this pass's kd-tree (a second device "
                  "buffer of the stored photons); off: one pass after the other, one photon buffer; auto (default): "
                  "on unless the device is the CPU, whose cores the build needs (docs/performance.md)")
      ->check(CLI::IsMember({"on", "off", "auto"}));
  sub->add_option("--seed", o.seed, "random seed");
  sub->add_option("--device", o.device, "OpenCL device: index or name substring (see `quasar devices`)");
  sub->add_option("--out", o.out, "output EXR, PATH.exr (the PNG is written beside it as PATH.png)");
  sub->add_option("--layers", o.layers, "layers EXR for photon methods (default OUT.layers.exr)");
  sub->add_flag("--fast-math", o.fast_math, "compile kernels with -cl-fast-relaxed-math");
  sub->add_option("--bvh", o.bvh,
                  "BVH the kernels traverse: 4 (4-wide), 8 (8-wide compressed) or auto (by device, "
                  "docs/bvh.md); default: the scene's render.bvh, else auto")
      ->check(CLI::IsMember({"4", "8", "auto"}));
  sub->add_flag("--stats", o.stats, "print features compiled, buffers and device memory");
  sub->add_flag("--quiet", o.quiet, "no progress output");
  sub->add_option("--log", o.log, "json: one JSON record per pass on stdout")->check(CLI::IsMember({"json"}));
  sub->add_option("--checkpoint", o.checkpoint, "write the accumulation state to this file periodically");
  sub->add_option("--checkpoint-every", o.checkpoint_every, "seconds between checkpoints (in an MPI run also between reductions to rank 0)")
      ->check(finite_range(0.0, 1e7));
  sub->add_flag("--confine-paths", o.confine_paths, "refuse mesh and texture files outside the scene's folder");
  sub->add_option("--resume", o.resume, "continue from a checkpoint");
}

int cli_main(int argc, char** argv) {
  CLI::App app{"quasar: bidirectional photon-map rendering with a quasi-specular split, on OpenCL"};
  app.require_subcommand(1);
  auto* devices = app.add_subcommand("devices", "list OpenCL platforms and devices");
  RenderOptions ro;
  std::string method = "pt", variant = "main";
  std::vector<std::string> defines;
  auto* render = app.add_subcommand("render", "render a scene to EXR and PNG");
  add_render_options(render, ro, method, variant, defines);

  std::string cd_scene = "scenes/cornell_box.json";
  int cd_spp = 64;
  bool cd_verbose = false;
  auto* check = app.add_subcommand("check-devices", "run the kernel-level consistency checks on every device");
  check->add_option("--scene", cd_scene, "scene for the whole-image comparison");
  check->add_option("--spp", cd_spp, "samples per pixel of the image comparison");
  check->add_flag("--verbose", cd_verbose, "print per-case statistics under each check");
  std::string cd_device;  // "" = every device
  check->add_option("--device", cd_device, "only this OpenCL device: index or name substring (see `quasar devices`)");

  Subcommand compare = register_compare(app);
  Subcommand aov = register_aov(app);
  Subcommand import = register_import(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    if (*devices) return cmd_devices();
    if (*render) {
      ro.method = method == "pt" ? Method::PathTrace
                  : method == "standard" ? Method::Standard
                  : Method::QuasiSpecular;
      ro.variant = variant == "alt" ? Variant::Alt : Variant::Main;
      if (!parse_defines(defines, &ro.defines)) return 2;
      return cmd_render(ro);
    }
    if (*check) return cmd_check_devices(cd_scene, cd_spp, cd_verbose, cd_device);
    if (compare.app && *compare.app) return compare.run();
    if (aov.app && *aov.app) return aov.run();
    if (import.app && *import.app) return import.run();
  } catch (const RankStopped&) {
    return 1;  // rank 0 has reported the error (render_job.h)
  } catch (const SceneError& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "error: %s\n", e.what());
    return 1;
  }
  return 0;
}

}  // namespace quasar
