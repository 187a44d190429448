// Closest-hit rays per second on a >= 1e6-triangle mesh: Embree's rtcIntersect1,
// the host build of kernels/shared/intersect.h, and kernels/trace_test.cl on an
// OpenCL device; BVH build and flatten times; kernel build cold and cached.
// Incoherent rays start on a sphere of radius 3 and aim at random points
// within radius 0.7 of the centre (all hit); camera rays are a 1000 x 1000
// pinhole view filling the image with the mesh. Host timings use --threads
// threads (std::thread, blocks of 256 rays from an atomic counter). Every
// figure is the best of --reps runs (default 2), and Embree is re-measured
// beside each contender so the ratios hold under a varying machine load.
// The last column compares process CPU time instead of wall time (both sides
// run on all --threads / PoCL threads): on a machine shared with other jobs
// it varies much less than the wall-time ratio.
// Each tree width of --bvh (default 4,8: BvhNode and the compressed
// BvhNode8) gets its rows, with its node count, node bytes and tree memory
// (nodes + triangles).
//   scripts/bench-trace.sh [--level 8] [--rays 1000000] [--threads 2]
//                          [--leaf 8] [--sweep 1,2,4,8,16] [--traversal-cost 1 (default: auto_traversal_cost)]
//                          [--bvh 4,8] [--device SEL] [--no-device]
//                          [--cl-options "-DBVH8_SORT=0"]  (extra OpenCL build options)
#include <embree3/rtcore.h>

#include <stdlib.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <cstring>
#include <ctime>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "bvh/bvh_build.h"
#include "cl/runtime.h"
#include "kernels/shared/intersect.h"

namespace quasar {
namespace {

using Clock = std::chrono::steady_clock;
double secs(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }
double cpu_secs() {
  timespec ts;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

// Wall-clock and process CPU seconds of one timed run; best() keeps the
// smallest of each.
struct Secs {
  double wall = 1e30, cpu = 1e30;
};
struct Stopwatch {
  Clock::time_point t0 = Clock::now();
  double c0 = cpu_secs();
  Secs read() const { return Secs{secs(t0), cpu_secs() - c0}; }
};
Secs best_of(Secs a, Secs b) { return Secs{std::min(a.wall, b.wall), std::min(a.cpu, b.cpu)}; }

struct Mesh {
  std::vector<vec3> verts;
  std::vector<std::array<int, 3>> tris;
};

// An icosphere of 20 * 4^level triangles, radially displaced by a sum of sines
// (a bumpy, closed surface with triangles of varied size and orientation).
Mesh displaced_sphere(int level) {
  Mesh m;
  const float g = (1.0f + std::sqrt(5.0f)) / 2.0f;
  m.verts = {v3(-1, g, 0), v3(1, g, 0), v3(-1, -g, 0), v3(1, -g, 0), v3(0, -1, g), v3(0, 1, g),
             v3(0, -1, -g), v3(0, 1, -g), v3(g, 0, -1), v3(g, 0, 1), v3(-g, 0, -1), v3(-g, 0, 1)};
  for (vec3& p : m.verts) p = vnormalize(p);
  m.tris = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
            {11, 10, 2}, {10, 7, 6}, {7, 1, 8},  {3, 9, 4},  {3, 4, 2},   {3, 2, 6}, {3, 6, 8},
            {3, 8, 9},   {4, 9, 5},  {2, 4, 11}, {6, 2, 10}, {8, 6, 7},   {9, 8, 1}};
  for (int l = 0; l < level; ++l) {
    std::unordered_map<uint64_t, int> mid;
    mid.reserve(m.tris.size() * 2);
    auto midpoint = [&](int a, int b) {
      uint64_t key = ((uint64_t)std::min(a, b) << 32) | (uint32_t)std::max(a, b);
      auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      m.verts.push_back(vnormalize(vadd(m.verts[a], m.verts[b])));
      return mid[key] = (int)m.verts.size() - 1;
    };
    std::vector<std::array<int, 3>> nf;
    nf.reserve(m.tris.size() * 4);
    for (const auto& t : m.tris) {
      int a = midpoint(t[0], t[1]), b = midpoint(t[1], t[2]), c = midpoint(t[2], t[0]);
      nf.push_back({t[0], a, c});
      nf.push_back({t[1], b, a});
      nf.push_back({t[2], c, b});
      nf.push_back({a, b, c});
    }
    m.tris.swap(nf);
  }
  for (vec3& p : m.verts) {
    float r = 1.0f + 0.08f * std::sin(9.0f * p.x) * std::sin(11.0f * p.y) * std::sin(13.0f * p.z) +
              0.02f * std::sin(41.0f * p.x + 37.0f * p.y);
    p = vscale(p, r);
  }
  return m;
}

struct Rays {
  std::vector<float> r;  // 8 floats per ray, as trace_test.cl reads them
  size_t size() const { return r.size() / 8; }
  vec3 o(size_t i) const { return v3(r[8 * i], r[8 * i + 1], r[8 * i + 2]); }
  vec3 d(size_t i) const { return v3(r[8 * i + 4], r[8 * i + 5], r[8 * i + 6]); }
  void push(vec3 o, vec3 d) { r.insert(r.end(), {o.x, o.y, o.z, Q_BIG, d.x, d.y, d.z, 0.0f}); }
};

Rays incoherent_rays(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  auto ball = [&] {
    for (;;) {
      vec3 p = v3(u(rng), u(rng), u(rng));
      if (vlen2(p) <= 1.0f) return p;
    }
  };
  Rays rays;
  rays.r.reserve(8 * n);
  for (size_t i = 0; i < n; ++i) {
    vec3 o = vscale(vnormalize(ball()), 3.0f);
    rays.push(o, vnormalize(vsub(vscale(ball(), 0.7f), o)));
  }
  return rays;
}

Rays camera_rays(int w, int h) {
  Rays rays;
  rays.r.reserve(8 * (size_t)w * h);
  const vec3 eye = v3(0.3f, 0.4f, 3.2f);
  Frame f = frame_from(vnormalize(vneg(eye)));
  const float half = 0.36f;  // tan of the half field of view: the mesh fills the frame
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      float sx = (2.0f * (x + 0.5f) / w - 1.0f) * half, sy = (2.0f * (y + 0.5f) / h - 1.0f) * half;
      rays.push(eye, vnormalize(frame_to_world(f, v3(sx, sy, 1.0f))));
    }
  return rays;
}

// Runs fn(i) for every ray on `threads` threads.
Secs parallel_for(size_t n, int threads, const std::function<void(size_t, size_t)>& fn) {
  std::atomic<size_t> next{0};
  Stopwatch sw;
  std::vector<std::thread> pool;
  for (int k = 0; k < threads; ++k)
    pool.emplace_back([&] {
      for (;;) {
        size_t b = next.fetch_add(256);
        if (b >= n) break;
        fn(b, std::min(n, b + 256));
      }
    });
  for (auto& t : pool) t.join();
  return sw.read();
}

struct Embree {
  RTCDevice dev;
  RTCScene scene;
  double build_s;
  explicit Embree(const Mesh& m) {
    auto t0 = Clock::now();
    dev = rtcNewDevice(nullptr);
    scene = rtcNewScene(dev);
    RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* vb = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 12, m.verts.size());
    std::memcpy(vb, m.verts.data(), 12 * m.verts.size());
    auto* ib = (int*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 12, m.tris.size());
    std::memcpy(ib, m.tris.data(), 12 * m.tris.size());
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    rtcCommitScene(scene);
    build_s = secs(t0);
  }
  ~Embree() {
    rtcReleaseScene(scene);
    rtcReleaseDevice(dev);
  }
  // Fills prim for a checksum.
  Secs trace(const Rays& rays, int threads, std::vector<int>& prim) const {
    prim.assign(rays.size(), -1);
    return parallel_for(rays.size(), threads, [&](size_t b, size_t e) {
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      for (size_t i = b; i < e; ++i) {
        RTCRayHit rh;
        vec3 o = rays.o(i), d = rays.d(i);
        rh.ray.org_x = o.x, rh.ray.org_y = o.y, rh.ray.org_z = o.z, rh.ray.tnear = 0.0f;
        rh.ray.dir_x = d.x, rh.ray.dir_y = d.y, rh.ray.dir_z = d.z, rh.ray.time = 0.0f;
        rh.ray.tfar = Q_BIG, rh.ray.mask = 0xffffffffu, rh.ray.id = 0, rh.ray.flags = 0;
        rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
        rtcIntersect1(scene, &ctx, &rh);
        prim[i] = rh.hit.geomID == RTC_INVALID_GEOMETRY_ID ? -1 : (int)rh.hit.primID;
      }
    });
  }
};

Secs host_trace(const FlatBvh& bvh, const Rays& rays, int threads, std::vector<int>& prim) {
  prim.assign(rays.size(), -1);
  return parallel_for(rays.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      Hit h;
      flat_intersect(bvh, rays.o(i), rays.d(i), Q_BIG, &h);
      prim[i] = h.prim;
    }
  });
}

struct DeviceRun {
  Secs seconds;
  std::vector<int> prim;
};

// One warm-up launch (PoCL compiles machine code at the first launch of each
// work-group size), then the best of `reps` timed launches.
DeviceRun device_trace(ClContext& ctx, cl::Program& prog, const FlatBvh& bvh, const Rays& rays, int reps) {
  const int n = (int)rays.size();
  cl::Buffer nodes = bvh.width == 8 ? ctx.buffer_from("BVH nodes", bvh.nodes8) : ctx.buffer_from("BVH nodes", bvh.nodes);
  cl::Buffer tris = ctx.buffer_from("BVH triangles", bvh.tris);
  cl::Buffer rb = ctx.buffer_from("rays", rays.r);
  cl::Buffer hb = ctx.buffer("hits", sizeof(Hit) * (size_t)n, nullptr, CL_MEM_WRITE_ONLY);
  cl::Kernel k(prog, bvh.width == 8 ? "trace8_closest" : "trace_closest");
  k.setArg(0, nodes), k.setArg(1, tris), k.setArg(2, rb), k.setArg(3, n), k.setArg(4, hb);
  const cl::NDRange global((size_t)(n + 63) / 64 * 64), local(64);
  DeviceRun run;
  for (int r = 0; r <= reps; ++r) {
    Stopwatch sw;
    ctx.queue().enqueueNDRangeKernel(k, cl::NullRange, global, local);
    ctx.queue().finish();
    if (r > 0) run.seconds = best_of(run.seconds, sw.read());
  }
  std::vector<Hit> hits(n);
  ctx.queue().enqueueReadBuffer(hb, CL_TRUE, 0, sizeof(Hit) * (size_t)n, hits.data());
  run.prim.resize(n);
  for (int i = 0; i < n; ++i) run.prim[i] = hits[i].prim;
  return run;
}

double agree(const std::vector<int>& a, const std::vector<int>& b) {
  size_t same = 0;
  for (size_t i = 0; i < a.size(); ++i) same += a[i] == b[i];
  return 100.0 * (double)same / (double)a.size();
}

std::vector<int> parse_list(const std::string& s) {
  std::vector<int> v;
  std::stringstream ss(s);
  for (std::string x; std::getline(ss, x, ',');) v.push_back(std::stoi(x));
  return v;
}

int run(int argc, char** argv) {
  int level = 8, threads = 2, leaf = BvhBuildOptions{}.max_leaf_size, reps = 2;
  float traversal_cost = BvhBuildOptions{}.traversal_cost;
  size_t n_rays = 1000000;
  std::string device_sel, cl_extra;
  bool use_device = true;
  std::vector<int> sweep, widths = {4, 8};
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + " needs a value");
      return argv[++i];
    };
    if (a == "--level") level = std::stoi(next());
    else if (a == "--rays") n_rays = (size_t)std::stod(next());
    else if (a == "--threads") threads = std::stoi(next());
    else if (a == "--leaf") leaf = std::stoi(next());
    else if (a == "--traversal-cost") traversal_cost = std::stof(next());
    else if (a == "--reps") reps = std::stoi(next());
    else if (a == "--sweep") sweep = parse_list(next());
    else if (a == "--bvh") widths = parse_list(next());
    else if (a == "--device") device_sel = next();
    else if (a == "--no-device") use_device = false;
    else if (a == "--cl-options") cl_extra = " " + next();
    else throw std::invalid_argument("unknown argument " + a + " (see bench/bench_trace.cpp)");
  }
  // Cold kernel build: empty program caches for this process (PoCL's and ours).
  char qdir[] = "/tmp/quasar-bench-trace-XXXXXX";
  if (!mkdtemp(qdir)) throw std::runtime_error("mkdtemp failed");
  setenv("QUASAR_CACHE_DIR", (std::string(qdir) + "/quasar").c_str(), 1);
  setenv("POCL_CACHE_DIR", (std::string(qdir) + "/pocl").c_str(), 1);

  auto t0 = Clock::now();
  Mesh mesh = displaced_sphere(level);
  std::vector<float> pos;
  pos.reserve(mesh.tris.size() * 9);
  for (const auto& t : mesh.tris)
    for (int k = 0; k < 3; ++k) pos.insert(pos.end(), {mesh.verts[t[k]].x, mesh.verts[t[k]].y, mesh.verts[t[k]].z});
  std::printf("mesh: displaced icosphere level %d, %zu triangles (%.2f s to make)\n", level, mesh.tris.size(), secs(t0));
  Rays inco = incoherent_rays(n_rays, 1);
  int side = (int)std::lround(std::sqrt((double)n_rays));
  Rays cam = camera_rays(side, side);
  std::printf("rays: %zu incoherent, %zu camera (%dx%d); %d host threads\n\n", inco.size(), cam.size(), side, side,
              threads);

  Embree embree(mesh);
  std::vector<int> pe_inco, pe_cam;
  std::printf("Embree scene build (rtcCommitScene): %.0f ms\n", 1e3 * embree.build_s);

  if (sweep.empty()) sweep = {leaf};
  std::unique_ptr<ClContext> ctx;
  cl::Program prog_fast, prog_ieee;
  if (use_device) {
    DeviceInfo dev = select_device(device_sel);
    ctx.reset(new ClContext(dev));
    BuildReport cold, cached, ieee;
    prog_fast = ctx->build("trace_test.cl", "-cl-fast-relaxed-math" + cl_extra, &cold);
    prog_fast = ctx->build("trace_test.cl", "-cl-fast-relaxed-math" + cl_extra, &cached);
    prog_ieee = ctx->build("trace_test.cl", cl_extra, &ieee);
    std::printf("OpenCL device: %s (%s)\n", dev.name.c_str(), dev.platform_name.c_str());
    std::printf("kernel build trace_test.cl: cold %.0f ms%s, cached %.0f ms%s\n", cold.ms,
                cold.from_cache ? " (from cache?)" : "", cached.ms, cached.from_cache ? " (from cache)" : " (NOT cached)");
  }

  std::printf("\n%-5s %-5s %8s %8s %6s %8s %9s | %-10s %9s %9s %9s %7s %7s %7s\n", "width", "leaf", "build",
              "flatten", "depth", "nodes", "memory", "rays", "Embree", "host", "OpenCL", "host/E", "CL/E", "cpu");
  for (int width : widths)
  for (int lf : sweep) {
    BvhBuildOptions opt;
    opt.width = width;
    opt.max_leaf_size = lf;
    opt.traversal_cost = traversal_cost;
    FlatBvh bvh = build_bvh(pos.data(), mesh.tris.size(), opt);
    const double tree_mb = (double)(node_bytes(bvh) + bvh.tris.size() * sizeof(TriVerts)) / 1e6;
    // Embree is re-measured next to each contender, best of `reps` each, so
    // that the ratios compare runs made under the same machine load.
    std::vector<int> ph_inco, ph_cam;
    auto best = [&](const std::function<Secs()>& f) {
      Secs b;
      for (int r = 0; r < reps; ++r) b = best_of(b, f());
      return b;
    };
    Secs te_inco = best([&] { return embree.trace(inco, threads, pe_inco); });
    Secs th_inco = best([&] { return host_trace(bvh, inco, threads, ph_inco); });
    Secs te_cam = best([&] { return embree.trace(cam, threads, pe_cam); });
    Secs th_cam = best([&] { return host_trace(bvh, cam, threads, ph_cam); });
    DeviceRun d_inco, d_cam;
    if (ctx) {
      d_inco = device_trace(*ctx, prog_fast, bvh, inco, reps);
      d_cam = device_trace(*ctx, prog_fast, bvh, cam, reps);
    }
    auto row = [&](const char* name, Secs te, Secs th, const DeviceRun& d, size_t n, bool first) {
      double me = n / te.wall / 1e6, mh = n / th.wall / 1e6, md = ctx ? n / d.seconds.wall / 1e6 : 0.0;
      const size_t nodes = bvh.width == 8 ? bvh.nodes8.size() : bvh.nodes.size();
      if (first)
        std::printf("%-5d %-5d %6.0fms %6.0fms %6d %8zu %7.1fMB | ", width, lf, bvh.build_ms, bvh.flatten_ms,
                    bvh.depth, nodes, tree_mb);
      else
        std::printf("%-5s %-5s %8s %8s %6s %8s %9s | ", "", "", "", "", "", "", "");
      std::printf("%-10s %7.2f M %7.2f M %7.2f M %7.2f %7.2f %7.2f\n", name, me, mh, md, mh / me, ctx ? md / me : 0.0,
                  ctx ? te.cpu / d.seconds.cpu : 0.0);
    };
    row("incoherent", te_inco, th_inco, d_inco, inco.size(), true);
    row("camera", te_cam, th_cam, d_cam, cam.size(), false);
    std::printf("%-5s SAH node cost %g, node %3zu bytes, nodes %.1f MB, triangles %.1f MB;  same prim as Embree: host %.3f %% / %.3f %%",
                "", bvh.traversal_cost, bvh.width == 8 ? sizeof(BvhNode8) : sizeof(BvhNode), (double)node_bytes(bvh) / 1e6,
                (double)(bvh.tris.size() * sizeof(TriVerts)) / 1e6, agree(ph_inco, pe_inco),
                agree(ph_cam, pe_cam));
    if (ctx) std::printf(", OpenCL %.3f %% / %.3f %%", agree(d_inco.prim, pe_inco), agree(d_cam.prim, pe_cam));
    std::printf("\n");
  }
  if (ctx) {
    // The IEEE build (no fast-math, what the bit-exact device test uses), last leaf size and width.
    BvhBuildOptions opt;
    opt.width = widths.back();
    opt.max_leaf_size = sweep.back();
    opt.traversal_cost = traversal_cost;
    FlatBvh bvh = build_bvh(pos.data(), mesh.tris.size(), opt);
    std::vector<int> pe;
    Secs te;
    for (int r = 0; r < reps; ++r) te = best_of(te, embree.trace(inco, threads, pe));
    DeviceRun d = device_trace(*ctx, prog_ieee, bvh, inco, reps);
    std::printf("\nOpenCL without -cl-fast-relaxed-math, width %d, leaf %d, incoherent: %.2f Mrays/s (%.2f x Embree, cpu %.2f)\n",
                widths.back(), sweep.back(), inco.size() / d.seconds.wall / 1e6, te.wall / d.seconds.wall, te.cpu / d.seconds.cpu);
  }
  std::printf("\nMrays/s; ratios against Embree rtcIntersect1 measured in this run (vary 15-20 %% run to run);\n"
              "cpu: the same ratio of process CPU time per ray (steadier when other jobs share the machine).\n");
  return 0;
}

}  // namespace
}  // namespace quasar

int main(int argc, char** argv) {
  try {
    return quasar::run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_trace: %s\n", e.what());
    return 1;
  }
}
