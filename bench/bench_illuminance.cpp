// The illuminance maps' per-pass host work, two ways, on the same photons:
//   kernel: the triangle each photon record lies on comes from the photon
//           kernel (kernels/shared/photon_tracer.h, photon_write; what
//           IlluminanceMaps::add_pass uses);
//   probe:  the triangle is found again on the host by a short ray from just
//           above the photon back along its incoming direction, 1e-4 scene
//           radii each way, TBB-parallel (how add_pass found it before).
// Both then run the same add_pass. Also reports the photon kernel's time and
// how often the two ways name the same triangle. Same run, same photons:
// only the ratios mean anything on a loaded machine.
//   bench_illuminance [scene.json] [photons per pass] [passes]
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "cl/runtime.h"
#include "kernels/shared/intersect.h"
#include "kernels/shared/photon_nrm.h"
#include "photon/illuminance.h"
#include "device/device_scene.h"
#include "render/renderer.h"
#include "scene/scene.h"

using namespace quasar;

static double now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

int main(int argc, char** argv) {
  std::string scene_path = argc > 1 ? argv[1] : std::string(QUASAR_SOURCE_DIR) + "/tests/data/sensor_dome.json";
  const long long photons = argc > 2 ? std::atoll(argv[2]) : 400000;
  const int passes = argc > 3 ? std::atoi(argv[3]) : 5;
  Scene scene = load_scene(scene_path);
  if (scene.sensors.empty()) {
    std::fprintf(stderr, "%s: no sensor mesh\n", scene_path.c_str());
    return 2;
  }
  ClContext cl(select_device(""));
  DeviceScene dev(scene, cl);
  cl::Program prog = cl.build("photon_trace.cl", program_options(dev.features & ~FEAT_QS, false, dev.bvh_width));
  cl::Kernel k(prog, "photon_trace");
  const long long cap = kPhotonsStoredPerEmitted * photons;
  cl::Buffer params_buf = cl.buffer("render parameters", sizeof(RenderParams), nullptr, CL_MEM_READ_ONLY);
  cl::Buffer out = cl.buffer("photons", (size_t)cap * sizeof(Photon));
  cl::Buffer prims = cl.buffer("photon triangles", (size_t)cap * sizeof(cl_int));
  cl::Buffer counter = cl.buffer("photon counters", PHOTON_STAT_COUNT * sizeof(cl_uint));
  int karg = dev.set_args(k, params_buf);
  const size_t local = std::min<size_t>(64, k.getWorkGroupInfo<CL_KERNEL_WORK_GROUP_SIZE>(cl.info().device));
  IlluminanceMaps by_kernel(scene, dev), by_probe(scene, dev);
  const float probe = 1e-4f * dev.radius;
  double t_kernel = 0, t_read = 0, t_add_kernel = 0, t_probe = 0, t_add_probe = 0;
  long long records = 0, same = 0, sensor_records = 0;
  for (int pass = 0; pass < passes; ++pass) {
    RenderParams p{};
    p.seed = 1;
    p.pass = pass;
    p.method = METHOD_STANDARD;
    p.light_count = (int)scene.lights.size();
    p.emit_tri_count = (int)scene.emit_tris.size();
    p.photon_scale = (float)(1.0 / (double)photons);
    p.scene_radius = dev.radius;
    p.ray_eps = std::min(1.0f, dev.radius);
    for (int a = 0; a < 3; ++a) p.scene_center[a] = dev.center[a];
    p.flags = PARAM_SENSORS;
    p.max_photons = (int)cap;
    p.camera_medium = -1;
    auto& q = cl.queue();
    q.enqueueWriteBuffer(params_buf, CL_TRUE, 0, sizeof p, &p);
    cl_uint cnt[PHOTON_STAT_COUNT] = {0, 0, 0, 0};
    q.enqueueWriteBuffer(counter, CL_TRUE, 0, sizeof cnt, cnt);
    k.setArg(karg, (cl_uint)0);
    k.setArg(karg + 1, (cl_uint)photons);
    k.setArg(karg + 2, out);
    k.setArg(karg + 3, counter);
    k.setArg(karg + 4, prims);
    double t0 = now();
    q.enqueueNDRangeKernel(k, cl::NullRange, cl::NDRange((size_t)((photons + local - 1) / local * local)),
                           cl::NDRange(local));
    q.finish();
    t_kernel += now() - t0;
    q.enqueueReadBuffer(counter, CL_TRUE, 0, sizeof cnt, cnt);
    const size_t n = std::min<size_t>(cnt[PHOTON_STAT_STORED], (size_t)cap);
    std::vector<Photon> ph(n);
    std::vector<int> leaf(n);
    if (n) q.enqueueReadBuffer(out, CL_TRUE, 0, n * sizeof(Photon), ph.data());
    t0 = now();
    if (n) q.enqueueReadBuffer(prims, CL_TRUE, 0, n * sizeof(cl_int), leaf.data());
    t_read += now() - t0;
    std::vector<Photon> a = ph, b = ph;
    t0 = now();
    by_kernel.add_pass(a, leaf, false);
    t_add_kernel += now() - t0;
    t0 = now();
    std::vector<int> found(n, -1);
    tbb::parallel_for(size_t(0), n, [&](size_t i) {
      if (ph[i].nrm == PHOTON_NRM_NONE) return;
      vec3 wi = v3a(ph[i].wi), o = vmadd(v3a(ph[i].pos), wi, probe);
      Hit h;
      if (bvh_intersect(dev.bvh.nodes.data(), dev.bvh.tris.data(), o, vneg(wi), 2.0f * probe, &h)) found[i] = h.prim;
    });
    t_probe += now() - t0;
    t0 = now();
    by_probe.add_pass(b, found, false);
    t_add_probe += now() - t0;
    records += (long long)n;
    for (size_t i = 0; i < n; ++i) {
      same += found[i] == leaf[i];
      sensor_records += leaf[i] >= 0 && (dev.shade[(size_t)leaf[i]].flags & TRI_SENSOR);
    }
  }
  const double old_s = t_probe + t_add_probe, new_s = t_read + t_add_kernel;
  std::printf("%s: %d passes of %lld photons, %lld records (%lld on sensors)\n", scene_path.c_str(), passes, photons,
              records, sensor_records);
  std::printf("photon kernel (prims written)      %8.4f s\n", t_kernel);
  std::printf("probe: rays %.4f s + add_pass %.4f s = %.4f s\n", t_probe, t_add_probe, old_s);
  std::printf("kernel: read prims %.4f s + add_pass %.4f s = %.4f s\n", t_read, t_add_kernel, new_s);
  std::printf("ratio probe / kernel (host illuminance step): %.2f; probe step / photon kernel: %.3f\n",
              new_s > 0 ? old_s / new_s : 0.0, t_kernel > 0 ? old_s / t_kernel : 0.0);
  std::printf("same triangle: %lld of %lld records (%.5f %%)\n", same, records,
              records ? 100.0 * (double)same / (double)records : 0.0);
  std::printf("mean luminance E, sensor 0: kernel %.6g +- %.2g, probe %.6g +- %.2g\n", by_kernel.mean_luminance(0),
              by_kernel.mean_luminance_stderr(0), by_probe.mean_luminance(0), by_probe.mean_luminance_stderr(0));
  return 0;
}
