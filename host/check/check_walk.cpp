// kernels/walk_test.cl on a device against the host build of
// kernels/shared/path_walk.h: single camera and photon paths stepped through
// a small room with every kind of step (kRoom below; with and without a user
// max_depth, which draws the meter's random number) and two scenes of
// scenes/ (plate_hg: a dielectric plate holding a dense HG medium, a checker
// texture; cornell_glossy: Phong lobes), every step's event,
// medium, event count, vertex, ray and throughput compared bit for bit
// (the shared-source promise of style.md pattern 2 for the whole walk).
//
// The kernels run under FP_CONTRACT OFF (qcompat.h) and with
// -cl-fp32-correctly-rounded-divide-sqrt, so that + - * / sqrt round as on
// the host; a device without correctly rounded divide/sqrt is skipped, as by
// "shared maths / sqrt". The transcendentals of the walk (exp, log in free
// flights, sin, cos, pow in sampling) are the one part not held to bits by
// the OpenCL specification, and PoCL's differ from glibc's by an ulp or two
// ("transcendentals"): about a third of the paths here meet one. So each
// path is compared step by step up to its first difference, which must be a
// rounding-level difference of a vector (kMaxRel) in a step whose inputs
// were bit-identical; an event, vertex kind, medium or event count must
// never be the first to differ (a logic difference between the builds). The
// detail reports how many paths are bit-identical throughout.
#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <vector>

#include "check/check.h"
#include "kernels/walk_test.cl"  // the probe, compiled by g++ as the reference
#include "device/device_scene.h"
#include "scene/media.h"
#include "scene/scene.h"

namespace quasar {
namespace {

std::string source_path(const std::string& rel) {
  if (std::ifstream(rel).good()) return rel;
  return std::string(QUASAR_SOURCE_DIR) + "/" + rel;
}

// A closed room with every kind of step: an index-matched sphere of a
// chromatic medium (null crossings), a glass box holding an HG medium, a
// mirror, a Phong lobe, a one-sided panel (back faces absorb), a light.
const char* kRoom = R"({"camera": {"position": [0, 0.2, -1.8], "look_at": [0, 0, 0]},
  "materials": {"wall": {"diffuse": [0.7, 0.6, 0.5]}, "glass": {"dielectric": {"ior": 1.5}},
                "null": {"index_matched": true}, "mirror": {"mirror": [0.9, 0.9, 0.9]},
                "glossy": {"diffuse": [0.3, 0.1, 0.1], "lobe": {"albedo": [0.2, 0.5, 0.2], "exponent": 50}},
                "panel": {"diffuse": [0.5, 0.5, 0.5], "two_sided": false}},
  "objects": [
    {"shape": "box", "min": [-2, -1, -2], "max": [2, 1.5, 2], "material": "wall"},
    {"shape": "quad", "center": [0, 1.45, 0], "u": [0.4, 0, 0], "v": [0, 0, 0.4], "material": "wall",
     "emission": {"radiance": [8, 8, 8]}},
    {"shape": "sphere", "center": [-0.8, -0.3, 0.5], "radius": 0.5, "material": "null",
     "medium": {"sigma_s": [1.5, 2.5, 4], "sigma_a": [0.3, 0.1, 0], "g": 0.3}},
    {"shape": "box", "min": [0.3, -1, 0.2], "max": [1.1, -0.2, 1.0], "material": "glass",
     "medium": {"sigma_s": [3, 3, 3], "sigma_a": [0.2, 0.2, 0.2], "g": 0.8}},
    {"shape": "quad", "center": [0, 0.2, 1.95], "u": [0.8, 0, 0], "v": [0, 0.6, 0], "material": "mirror"},
    {"shape": "box", "min": [-0.2, -1, -0.6], "max": [0.2, -0.5, -0.2], "material": "glossy"},
    {"shape": "quad", "center": [1.2, 0.4, -0.5], "u": [0, 0, 0.4], "v": [0, 0.4, 0], "material": "panel"}]})";

struct WalkCase {
  const char* scene;  // a file of scenes/, or kRoom
  int max_depth;      // 0: none
};

// Rays from the camera toward random points of the scene's box, even rays
// camera paths (every other one the path tracer's, under the throughput
// roulette: kind 2 of walk_probe), odd rays photon paths.
std::vector<float> probe_rays(const Scene& sc, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<float> rays;
  vec3 o = v3a(sc.camera.pos);
  for (int i = 0; i < n; ++i) {
    vec3 t = v3(sc.bounds_min[0] + u(rng) * (sc.bounds_max[0] - sc.bounds_min[0]),
                sc.bounds_min[1] + u(rng) * (sc.bounds_max[1] - sc.bounds_min[1]),
                sc.bounds_min[2] + u(rng) * (sc.bounds_max[2] - sc.bounds_min[2]));
    vec3 d = vnormalize(vsub(t, o));
    rays.insert(rays.end(), {o.x, o.y, o.z, (float)(i % 4 == 0 ? 1 : i % 4 == 2 ? 2 : 0), d.x, d.y, d.z, 0.0f});
  }
  return rays;
}

// Rounding of the transcendentals, composed over one step (a sampled
// direction goes through sin, cos and sqrt; a flight through log and exp),
// relative to the largest component of the vector: 2^-20, about 16 float
// ulps of that component (measured on PoCL against glibc: 2.2e-7).
const double kMaxRel = 1.0 / 1048576.0;

// |a - b| relative to the largest component of the 3-vector of field j.
double vector_error(const float* h, const float* g, int j) {
  int base = 4 + 3 * ((j - 4) / 3);
  double scale = 0.0;
  for (int k = base; k < base + 3; ++k) scale = std::max(scale, (double)std::fabs(h[k]));
  return scale > 0.0 ? std::fabs((double)h[j] - g[j]) / scale : 1.0;
}

const char* event_name(float e) {
  static const char* names[] = {"escaped", "absorbed", "volume", "surface", "crossed", "stopped", "safety"};
  int i = (int)e;
  return i >= 0 && i <= WALK_SAFETY ? names[i] : "none";
}

}  // namespace

CheckResult check_walk(const DeviceInfo& dev, const CheckOptions&) {
  CheckResult r;
  cl_device_fp_config fp = dev.device.getInfo<CL_DEVICE_SINGLE_FP_CONFIG>();
  if (!(fp & CL_FP_CORRECTLY_ROUNDED_DIVIDE_SQRT)) {
    r.passed = r.skipped = true;
    r.detail = "no correctly rounded divide/sqrt on this device: paths not comparable bit for bit";
    return r;
  }
  const WalkCase cases[] = {{kRoom, 0}, {kRoom, 3}, {"scenes/plate_hg.json", 0}, {"scenes/cornell_glossy.json", 0}};
  const int n = 2048;
  const uint32_t seed = check_seed(61);
  ClContext ctx(dev);
  std::ostringstream first, log;
  first.precision(9);
  long paths = 0, steps = 0, differ_paths = 0, beyond = 0;
  double max_err = 0.0;
  long fields[WALK_REC_FLOATS] = {};
  long kinds[WALK_SAFETY + 1] = {};
  for (const WalkCase& c : cases) {
    const bool room = c.scene == kRoom;
    const char* name = room ? "room" : c.scene;
    Scene sc = room ? load_scene_from_string(kRoom, "walk_room.json", ".") : load_scene(source_path(c.scene));
    DeviceScene ds(sc, ctx);
    RenderParams p{};
    p.seed = (int)seed;
    p.method = METHOD_PT;
    p.max_depth = c.max_depth;
    p.cut_probe = 0.5f;
    p.light_count = (int)sc.lights.size();
    p.emit_tri_count = (int)sc.emit_tris.size();
    p.ray_eps = std::min(1.0f, ds.radius);
    p.scene_radius = ds.radius;
    p.camera_medium = medium_at(sc, sc.camera.pos);
    std::vector<float> rays = probe_rays(sc, n, seed + (uint32_t)c.max_depth);
    const size_t rec = (size_t)WALK_PROBE_STEPS * WALK_REC_FLOATS;

    // Device.
    cl::Program prog =
        ctx.build("walk_test.cl", program_options(sc.features, false, ds.bvh_width) + " -cl-fp32-correctly-rounded-divide-sqrt");
    cl::Kernel k(prog, "walk_probe_paths");
    cl::Buffer params = ctx.buffer_from("params", std::vector<RenderParams>{p});
    cl::Buffer bray = ctx.buffer_from("rays", rays);
    cl::Buffer bout = ctx.buffer("records", sizeof(float) * rec * n, nullptr, CL_MEM_WRITE_ONLY);
    int a = ds.set_args(k, params);
    k.setArg(a, bray), k.setArg(a + 1, n), k.setArg(a + 2, bout);
    ctx.queue().enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange((size_t)n));
    std::vector<float> dev_out(rec * n);
    ctx.queue().enqueueReadBuffer(bout, CL_TRUE, 0, sizeof(float) * dev_out.size(), dev_out.data());

    // Host, over the same data in the same order.
    SceneView s = scene_view_make(&p, ds.bvh.nodes.data(), ds.bvh.tris.data(), ds.shade.data(), sc.materials.data(),
                                  sc.lights.data(), sc.emit_tris.data(), sc.tex_info.data(), sc.texels.data(),
                                  sc.media.empty() ? nullptr : sc.media.data());
    std::vector<float> host_out(rec * n);
    long case_steps = 0, case_differ = 0;
    for (int i = 0; i < n; ++i) {
      const float* ray = &rays[(size_t)WALK_RAY_FLOATS * i];
      walk_probe(&s, v3(ray[0], ray[1], ray[2]), v3(ray[4], ray[5], ray[6]), (int)ray[3], (uint)i,
                 &host_out[rec * i]);
      // The first step where host and device differ, if any: an integer
      // field (event, kind, medium, event count) must never be the first to
      // differ, and a float field only by rounding (kMaxRel), since the
      // step's inputs were bit-identical up to there.
      for (int st = 0; st < WALK_PROBE_STEPS; ++st) {
        const float* h = &host_out[rec * i + (size_t)st * WALK_REC_FLOATS];
        const float* g = &dev_out[rec * i + (size_t)st * WALK_REC_FLOATS];
        if (h[0] < 0.0f && g[0] < 0.0f) break;
        ++case_steps;
        if (h[0] >= 0.0f) kinds[(int)h[0]] += 1;
        int field = -1;
        double err = 0.0;
        for (int j = 0; j < WALK_REC_FLOATS; ++j) {
          if (as_uint(h[j]) == as_uint(g[j])) continue;
          if (field < 0) field = j;
          err = j < 4 ? 1.0 : std::max(err, vector_error(h, g, j));
        }
        if (field < 0) continue;
        ++case_differ;
        max_err = std::max(max_err, err);
        fields[field] += 1;
        if (!(err <= kMaxRel) && beyond++ < 3)
          first << "; " << name << " max_depth " << c.max_depth << " path " << i << " step " << st << " field "
                << field << ": host " << event_name(h[0]) << " " << h[field] << ", device " << event_name(g[0])
                << " " << g[field];
        break;
      }
    }
    log << "    " << name << " max_depth " << c.max_depth << ": " << n << " paths, " << case_steps << " steps, "
        << case_differ << " paths differ\n";
    paths += n;
    steps += case_steps;
    differ_paths += case_differ;
  }
  // A check that steps through nothing proves nothing: every kind of step must occur.
  std::ostringstream kinds_line;
  bool all_kinds = true;
  for (int e = WALK_ESCAPED; e <= WALK_STOPPED; ++e) {
    kinds_line << (e ? ", " : "") << kinds[e] << " " << event_name((float)e);
    all_kinds = all_kinds && kinds[e] > 0;
  }
  r.passed = beyond == 0 && all_kinds;
  std::ostringstream where;
  const char* field_names[WALK_REC_FLOATS] = {"event", "kind", "medium", "events", "p.x", "p.y", "p.z", "o.x",
                                              "o.y", "o.z", "d.x", "d.y", "d.z", "T.r", "T.g", "T.b"};
  for (int j = 0; j < WALK_REC_FLOATS; ++j)
    if (fields[j]) where << (where.tellp() > 0 ? ", " : "") << field_names[j] << " " << fields[j];
  char s[500];
  std::snprintf(s, sizeof s, "%ld camera and photon paths, %ld steps (%s): %ld paths bit-identical, %ld first differ "
                "by rounding (at most %.2g of the vector; first field to differ: %s), %ld otherwise", paths, steps,
                kinds_line.str().c_str(), paths - differ_paths, differ_paths - beyond, max_err,
                where.str().c_str(), beyond);
  r.detail = s + std::string(all_kinds ? "" : "; some kind of step never occurred") + first.str();
  r.log = log.str();
  return r;
}

}  // namespace quasar
