// Everything a user chooses for one render, as parsed by `quasar render`.
#pragma once
#include <cstdint>
#include <string>

namespace quasar {

enum class Method { PathTrace, Standard, QuasiSpecular, EyeLight };
enum class Variant { Main, Alt };

const char* method_name(Method m);

struct RenderOptions {
  std::string scene;
  Method method = Method::PathTrace;
  Variant variant = Variant::Main;
  int bdd = 0;                  // backward diffuse depth N (method.md eq. 5)
  int spp = 0;                  // total samples per pixel (0 = from --time or the scene's default)
  double time_s = 0.0;          // wall-clock budget (0 = use spp)
  int spp_per_pass = 1;         // camera samples per pixel per pass
  long long photons = 200000;   // photons emitted per pass
  long long max_stored = 0;     // photon buffer capacity (0 = 4 x photons)
  uint32_t seed = 1;
  std::string device;           // index or name substring, "" = default
  std::string out = "out/render.exr";
  int knn = 0;                  // k nearest (0 = fixed radius)
  double radius = 0.0;          // gather radius in scene units (0 = 1/200 of the scene size)
  int gather_kernel = 0;        // KD_KERNEL_* of kernels/shared/kdtree.h
  double alpha = 1.0;           // progressive radius shrinking (Knaus-Zwicker); 1 = off
  int max_depth = 64;
  int width = 0, height = 0;    // override the scene camera's resolution (0 = keep)
  bool photon_direct = false;   // direct light from photons instead of next-event estimation
  bool fast_math = false;       // -cl-fast-relaxed-math
  bool stats = false;
  bool quiet = false;
  bool png = true;
  std::string log;              // "json": one JSON record per pass on stdout
  std::string checkpoint;       // write the accumulation state here
  double checkpoint_every = 30.0;
  std::string resume;           // continue from this checkpoint
  std::string layers;           // multilayer EXR path ("" = <out>.layers.exr for photon methods)
  bool confine_paths = false;   // mesh and texture files only inside the scene's folder (SceneLimits)
};

}  // namespace quasar
