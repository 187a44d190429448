// bench_photons: kd-tree build time of a photon pass, the selection build
// (build_photon_kdtree / KdTreeBuilder, host/photon/kdtree_build.h) against
// the reference build it replaced (nth_element per subtree), interleaved
// (reference, selection, reference, ...) so that both see the same load.
//
//   reference      build_photon_kdtree_reference, TBB over all threads
//   selection      build_photon_kdtree: fresh scratch, as one call would
//   reused         KdTreeBuilder kept across the repetitions, as a render's
//                  photon map keeps it from pass to pass
//
// Then the canonical (path, event) order a photon pass puts the kernel's
// records in before the build (host/photon/photon_order.h):
//
//   sort           canonical_photon_order: a comparison sort of the records
//                  (the photon map's order step before)
//   counting       CanonicalOrder: counting sort on the path index, then one
//                  gather of the records (the photon map's order step now)
//
// Photons lie uniformly on the five walls of a unit Cornell box (as
// bench_gather's), three deposits a path, the records shuffled within
// windows of 4096 as the photon kernel's atomic counter leaves them. Each row gives the median and the range of the wall time
// and of the process CPU time (all threads) over the repetitions; every tree
// is compared with the reference's, node for node (exit status 1 if one
// differs; the orders are compared likewise). The machine may be shared:
// compare ratios of one run.
//
// Usage: bench_photons [--sizes 1e6,1e7] [--reps 5] [--threads N] [--only reused]
//   --only reused   times the reused build alone (no reference, no order:
//                   for perf record and for A/B of the build itself); the
//                   trees are then compared with the reference's once.
#include <tbb/global_control.h>
#include <tbb/info.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <random>
#include <string>
#include <vector>

#include "photon/kdtree_build.h"
#include "photon/photon_order.h"

using namespace quasar;

namespace {

double wall_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

double cpu_s() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return (double)t.tv_sec + 1e-9 * (double)t.tv_nsec;
}

std::vector<long long> parse_sizes(const std::string& s) {
  std::vector<long long> out;
  size_t p = 0;
  while (p < s.size()) {
    size_t e = s.find(',', p);
    if (e == std::string::npos) e = s.size();
    out.push_back((long long)std::atof(s.substr(p, e - p).c_str()));
    p = e + 1;
  }
  return out;
}

std::vector<Photon> wall_photons(long long n) {
  std::mt19937 rng(12345);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  std::vector<Photon> ph((size_t)n);
  for (long long i = 0; i < n; ++i) {
    Photon& p = ph[(size_t)i];
    p = Photon{};
    float a = u(rng), b = u(rng);
    switch (rng() % 5) {  // floor, ceiling, left, right, back
      case 0: p.pos[0] = a; p.pos[1] = 0.0f; p.pos[2] = b; break;
      case 1: p.pos[0] = a; p.pos[1] = 1.0f; p.pos[2] = b; break;
      case 2: p.pos[0] = 0.0f; p.pos[1] = a; p.pos[2] = b; break;
      case 3: p.pos[0] = 1.0f; p.pos[1] = a; p.pos[2] = b; break;
      default: p.pos[0] = a; p.pos[1] = b; p.pos[2] = 1.0f; break;
    }
    p.tag = (int)(i % 3);
    p.power[0] = p.power[1] = p.power[2] = 1.0f;
  }
  return ph;
}

// The same photons as the photon kernel writes them: path i / 3, event i % 3
// above the tag, shuffled within windows of 4096 records.
std::vector<Photon> as_deposited(std::vector<Photon> ph) {
  std::mt19937 rng(777);
  for (size_t i = 0; i < ph.size(); ++i) {
    ph[i].flags = (int)(i / 3);
    ph[i].tag |= (int)(i % 3) << PHOTON_EVENT_SHIFT;
  }
  for (size_t w = 0; w < ph.size(); w += 4096)
    std::shuffle(ph.begin() + (long)w, ph.begin() + (long)std::min(ph.size(), w + 4096), rng);
  return ph;
}

struct Times {
  std::vector<double> wall, cpu;
  void add(double w, double c) {
    wall.push_back(w);
    cpu.push_back(c);
  }
};

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void print_row(long long n, const char* what, const Times& t) {
  auto mm = [](const std::vector<double>& v) { return std::minmax_element(v.begin(), v.end()); };
  auto w = mm(t.wall), c = mm(t.cpu);
  std::printf("%10lld  %-10s  wall %7.3f s [%.3f, %.3f]   cpu %7.3f s [%.3f, %.3f]\n", n, what, median(t.wall), *w.first,
              *w.second, median(t.cpu), *c.first, *c.second);
}

}  // namespace

int main(int argc, char** argv) {
  std::vector<long long> sizes = {1000000, 10000000};
  int reps = 5, threads = 0;
  bool only_reused = false;
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--sizes") sizes = parse_sizes(next());
    else if (a == "--reps") reps = std::max(1, std::atoi(next().c_str()));
    else if (a == "--threads") threads = std::atoi(next().c_str());
    else if (a == "--only") {
      if (next() != "reused") {
        std::fprintf(stderr, "--only takes 'reused'\n");
        return 2;
      }
      only_reused = true;
    } else {
      std::fprintf(stderr, "usage: bench_photons [--sizes 1e6,1e7] [--reps 5] [--threads N] [--only reused]\n");
      return 2;
    }
  }
  if (threads <= 0) threads = tbb::info::default_concurrency();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, (size_t)threads);
  std::printf("kd-tree build, photons on the walls of a unit box, %d threads, %d repetitions, interleaved; "
              "median [min, max]\n", threads, reps);
  bool same = true;
  for (long long n : sizes) {
    const std::vector<Photon> input = wall_photons(n);
    Times ref, fresh, reused;
    KdTreeBuilder builder;
    std::vector<Photon> want, tree;
    if (only_reused) {
      for (int r = 0; r < reps; ++r) {
        const double w0 = wall_s(), c0 = cpu_s();
        builder.build(input, tree);
        reused.add(wall_s() - w0, cpu_s() - c0);
      }
      want = input;
      build_photon_kdtree_reference(want);
      same = same && std::memcmp(tree.data(), want.data(), tree.size() * sizeof(Photon)) == 0;
      print_row(n, "reused", reused);
      std::printf("%10lld  scratch kept %.1f MiB (%lld bytes per photon)\n", n, builder.scratch_bytes() / 1048576.0,
                  KdTreeBuilder::bytes_per_photon());
      std::fflush(stdout);
      continue;
    }
    for (int r = 0; r < reps; ++r) {
      std::vector<Photon> ph = input;
      double w0 = wall_s(), c0 = cpu_s();
      build_photon_kdtree_reference(ph);
      ref.add(wall_s() - w0, cpu_s() - c0);
      if (r == 0) want = ph;

      ph = input;
      w0 = wall_s();
      c0 = cpu_s();
      build_photon_kdtree(ph);
      fresh.add(wall_s() - w0, cpu_s() - c0);
      same = same && std::memcmp(ph.data(), want.data(), ph.size() * sizeof(Photon)) == 0;

      w0 = wall_s();
      c0 = cpu_s();
      builder.build(input, tree);
      reused.add(wall_s() - w0, cpu_s() - c0);
      same = same && std::memcmp(tree.data(), want.data(), tree.size() * sizeof(Photon)) == 0;
    }
    print_row(n, "reference", ref);
    print_row(n, "selection", fresh);
    print_row(n, "reused", reused);
    std::printf("%10lld  speed-up (median wall): %.2fx fresh, %.2fx reused; scratch kept %.1f MiB (%lld bytes per "
                "photon)\n", n, median(ref.wall) / median(fresh.wall), median(ref.wall) / median(reused.wall),
                builder.scratch_bytes() / 1048576.0, KdTreeBuilder::bytes_per_photon());
    std::fflush(stdout);
    want.clear();
    tree.clear();
    const std::vector<Photon> deposited = as_deposited(input);
    const long long paths = (n + 2) / 3;
    Times sorted, counted;
    CanonicalOrder order;
    std::vector<Photon> gathered;
    for (int r = 0; r < reps; ++r) {
      std::vector<Photon> ph = deposited;
      double w0 = wall_s(), c0 = cpu_s();
      canonical_photon_order(ph);
      sorted.add(wall_s() - w0, cpu_s() - c0);
      w0 = wall_s();
      c0 = cpu_s();
      order.compute(deposited, paths);
      order.gather(deposited, gathered);
      counted.add(wall_s() - w0, cpu_s() - c0);
      for (long long i = 0; i < n && same; ++i) {
        Photon p = gathered[(size_t)i];
        p.tag &= PHOTON_TAG_MASK;
        p.flags = 0;
        same = std::memcmp(&p, &ph[(size_t)i], sizeof(Photon)) == 0;
      }
    }
    print_row(n, "sort", sorted);
    print_row(n, "counting", counted);
    std::printf("%10lld  canonical order speed-up (median wall): %.2fx\n", n, median(sorted.wall) / median(counted.wall));
    std::fflush(stdout);
  }
  std::printf("trees identical to the reference, orders to the sort's: %s\n", same ? "yes" : "NO");
  return same ? 0 : 1;
}
