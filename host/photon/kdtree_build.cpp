// kdtree_build.cpp: left-balanced median kd-tree over photons (see the header).
#include "photon/kdtree_build.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <sys/mman.h>

namespace quasar {
namespace {

// Subtrees smaller than this are built by one task.
constexpr long long kParallelGrain = 1 << 15;
// Subtrees at least this large also split their two partitions between tasks.
constexpr long long kParallelPartition = 1 << 20;
// Photons per block of the parallel loops and of the radix sort's histograms.
constexpr long long kBlock = 1 << 16;

void check_input(const std::vector<Photon>& photons) {
  if ((long long)photons.size() > INT_MAX)
    throw std::invalid_argument("build_photon_kdtree: more than INT_MAX photons");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, photons.size(), kBlock), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      for (int a = 0; a < 3; ++a)
        // A NaN has no place in an order (nth_element's strict weak order, the radix keys).
        if (!std::isfinite(photons[i].pos[a]))
          throw std::invalid_argument("build_photon_kdtree: photon " + std::to_string(i) +
                                      " has a non-finite position");
  });
}

// ---- The presorted build ----------------------------------------------------

// A float as an unsigned integer in the same order, -0 and +0 the same key.
uint32_t order_key(float f) {
  if (f == 0.0f) f = 0.0f;
  uint32_t u;
  std::memcpy(&u, &f, 4);
  return (u & 0x80000000u) ? ~u : (u | 0x80000000u);
}

float key_value(uint32_t k) {
  uint32_t u = (k & 0x80000000u) ? (k & 0x7fffffffu) : ~k;
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}

// A photon as the build moves it: its coordinates as order keys and its
// index. On axis a photons are ordered by (k[a], idx), one 64-bit compare.
struct SortKey {
  uint32_t k[3];
  uint32_t idx;
};

uint64_t order_of(const SortKey& e, int axis) { return (uint64_t)e.k[axis] << 32 | e.idx; }

// Stable LSD radix sorts of in[0, n) on k[0], k[1] and k[2] (3 digits of 11
// bits each), in parallel over blocks: per-block histograms, one prefix sum
// in (digit, block) order, each block scatters its keys in order. The first
// digit of all three axes is counted in one read of `in` and scattered in
// another (to out[0..2]); the other two digits per axis go out -> tmp -> out.
// tmp[a] may be `in` itself (it is no longer read then).
void radix_sort3(const SortKey* in, SortKey* const out[3], SortKey* const tmp[3], long long n) {
  constexpr int kBits = 11, kDigits = 1 << kBits;
  constexpr uint32_t kMask = kDigits - 1;
  const long long blocks = (n + kBlock - 1) / kBlock;
  std::vector<uint32_t> offs[3];
  for (auto& o : offs) o.assign((size_t)(blocks * kDigits), 0u);
  auto prefix = [&](std::vector<uint32_t>& o) {
    uint32_t sum = 0;
    for (int d = 0; d < kDigits; ++d)
      for (long long b = 0; b < blocks; ++b) {
        uint32_t c = o[(size_t)(b * kDigits + d)];
        o[(size_t)(b * kDigits + d)] = sum;
        sum += c;
      }
  };
  tbb::parallel_for((long long)0, blocks, [&](long long b) {
    uint32_t* h[3] = {&offs[0][(size_t)(b * kDigits)], &offs[1][(size_t)(b * kDigits)], &offs[2][(size_t)(b * kDigits)]};
    for (long long i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i)
      for (int a = 0; a < 3; ++a) ++h[a][in[i].k[a] & kMask];
  });
  for (auto& o : offs) prefix(o);
  tbb::parallel_for((long long)0, blocks, [&](long long b) {
    uint32_t* o[3] = {&offs[0][(size_t)(b * kDigits)], &offs[1][(size_t)(b * kDigits)], &offs[2][(size_t)(b * kDigits)]};
    for (long long i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
      const SortKey x = in[i];
      for (int a = 0; a < 3; ++a) out[a][o[a][x.k[a] & kMask]++] = x;
    }
  });
  for (int a = 0; a < 3; ++a) {
    std::vector<uint32_t>& off = offs[a];
    const SortKey* src = out[a];
    SortKey* dst[2] = {tmp[a], out[a]};
    for (int pass = 1; pass < 3; ++pass) {
      const int shift = pass * kBits;
      std::fill(off.begin(), off.end(), 0u);
      tbb::parallel_for((long long)0, blocks, [&](long long b) {
        uint32_t* h = &off[(size_t)(b * kDigits)];
        for (long long i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i) ++h[(src[i].k[a] >> shift) & kMask];
      });
      prefix(off);
      SortKey* to = dst[pass - 1];
      tbb::parallel_for((long long)0, blocks, [&](long long b) {
        uint32_t* o = &off[(size_t)(b * kDigits)];
        for (long long i = b * kBlock, e = std::min(n, i + kBlock); i < e; ++i)
          to[o[(src[i].k[a] >> shift) & kMask]++] = src[i];
      });
      src = to;
    }
  }
}

struct PresortedBuild {
  SortKey* buf[2][3];     // per axis two arrays of n; a subtree's photons sorted on that axis
  uint32_t* node_photon;  // out: the input index of each node's photon
  uint8_t* node_axis;     // out: its split axis
};

// The photons of `in` (n of them, in order) that come before `split` on
// `axis` go to lo[0, m) in order, those after it to hi[0, n - m - 1), the
// median itself nowhere. Branch-free: every photon is written at both
// cursors, the lower one going to a sink once its m are placed, the upper one
// ending on hi[n - m - 1], a slot of this subtree nobody reads.
void split_stable(const SortKey* in, long long n, int axis, uint64_t split, long long m, SortKey* lo, SortKey* hi) {
  SortKey sink;
  long long nl = 0, nh = 0;
  for (long long i = 0; i < n; ++i) {
    const SortKey e = in[i];
    const uint64_t k = order_of(e, axis);
    *(nl < m ? lo + nl : &sink) = e;
    hi[nh] = e;
    nl += k < split;
    nh += k > split;
  }
}

// The subtree of n photons rooted at `node`: on axis a its photons are
// buf[(cur >> a) & 1][a][off[a], off[a] + n), sorted on a; the other buffer's
// same range is free.
void presorted(const PresortedBuild& b, long long n, long long node, long long off0, long long off1, long long off2,
               unsigned cur) {
  while (n > 0) {
    const long long off[3] = {off0, off1, off2};
    SortKey* in[3];
    SortKey* out[3];
    for (int a = 0; a < 3; ++a) {
      in[a] = b.buf[(cur >> a) & 1][a] + off[a];
      out[a] = b.buf[((cur >> a) & 1) ^ 1][a] + off[a];
    }
    // The bounds are the ends of the sorted arrays; ties go to the lowest axis
    // (as widest_axis below).
    float ext[3];
    for (int a = 0; a < 3; ++a) ext[a] = key_value(in[a][n - 1].k[a]) - key_value(in[a][0].k[a]);
    int axis = 0;
    for (int a = 1; a < 3; ++a)
      if (ext[a] > ext[axis]) axis = a;
    const long long m = kdtree_left_size(n);
    const SortKey median = in[axis][m];
    b.node_photon[node] = median.idx;
    b.node_axis[node] = (uint8_t)axis;
    if (n == 1) return;
    const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
    const uint64_t split = order_of(median, axis);
    auto part = [&](int a) { split_stable(in[a], n, axis, split, m, out[a], out[a] + m); };
    if (n >= kParallelPartition) {
      tbb::parallel_invoke([&] { part(o1); }, [&] { part(o2); });
    } else {
      part(o1);
      part(o2);
    }
    cur ^= (1u << o1) | (1u << o2);
    // Left child: [off, off + m) on every axis; right child: after the
    // median on the split axis, from m on the partitioned ones.
    long long roff[3];
    for (int a = 0; a < 3; ++a) roff[a] = off[a] + m + (a == axis ? 1 : 0);
    const long long nr = n - m - 1;
    if (n >= kParallelGrain) {
      tbb::parallel_invoke([=, &b] { presorted(b, m, 2 * node + 1, off0, off1, off2, cur); },
                           [=, &b] { presorted(b, nr, 2 * node + 2, roff[0], roff[1], roff[2], cur); });
      return;
    }
    presorted(b, m, 2 * node + 1, off0, off1, off2, cur);
    n = nr;
    node = 2 * node + 2;
    off0 = roff[0];
    off1 = roff[1];
    off2 = roff[2];
  }
}

// ---- The reference build ------------------------------------------------------

// What nth_element moves: 16 bytes instead of a 48-byte Photon.
struct Key {
  float p[3];
  uint32_t idx;
};

int widest_axis(const Key* k, long long n) {
  float lo[3] = {k[0].p[0], k[0].p[1], k[0].p[2]};
  float hi[3] = {lo[0], lo[1], lo[2]};
  for (long long i = 1; i < n; ++i) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k[i].p[a]);
      hi[a] = std::max(hi[a], k[i].p[a]);
    }
  }
  // Ties (degenerate boxes: a point, a plane, a line) go to the lowest axis.
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (hi[a] - lo[a] > hi[axis] - lo[axis]) axis = a;
  return axis;
}

// keys[0, n) become the subtree rooted at `node` of dst.
void reference(Key* keys, long long n, long long node, const Photon* src, Photon* dst) {
  while (n > 0) {
    int axis = widest_axis(keys, n);
    long long m = kdtree_left_size(n);
    std::nth_element(keys, keys + m, keys + n, [axis](const Key& a, const Key& b) {
      return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.idx < b.idx);
    });
    dst[node] = src[keys[m].idx];
    dst[node].flags = axis;
    Key* right = keys + m + 1;
    long long nr = n - m - 1;
    if (n >= kParallelGrain) {
      tbb::parallel_invoke([=] { reference(keys, m, 2 * node + 1, src, dst); },
                           [=] { reference(right, nr, 2 * node + 2, src, dst); });
      return;
    }
    reference(keys, m, 2 * node + 1, src, dst);
    keys = right;
    n = nr;
    node = 2 * node + 2;
  }
}

}  // namespace

long long kdtree_left_size(long long n) {
  if (n <= 1) return 0;
  const int h = 63 - __builtin_clzll((unsigned long long)n);  // index of the last (possibly partial) level
  long long full = (1LL << h) - 1;      // nodes above the last level
  long long last = n - full;            // nodes on the last level, 1 .. 2^h
  long long half = 1LL << (h - 1);      // of which the left subtree holds up to this
  return (full - 1) / 2 + std::min(last, half);
}

// Scratch of `bytes` in 2 MiB pages where the kernel grants them
// (transparent huge pages in "madvise" mode, as on Debian): the radix sort's
// scatter writes to 2048 places at once, and the partitions stream six
// arrays, which with 4 KiB pages miss the TLB. Not value-initialised: every
// element is written before it is read.
struct FreeDeleter {
  void operator()(void* p) const { std::free(p); }
};
template <class T>
std::unique_ptr<T[], FreeDeleter> huge_alloc(long long count) {
  constexpr size_t kHuge = 2u << 20;
  const size_t bytes = ((size_t)count * sizeof(T) + kHuge - 1) / kHuge * kHuge;
  void* p = std::aligned_alloc(kHuge, bytes);
  if (!p) throw std::bad_alloc();
  madvise(p, bytes, MADV_HUGEPAGE);  // advice: without it the build is the same, slower
  return std::unique_ptr<T[], FreeDeleter>(static_cast<T*>(p));
}

struct KdTreeBuilder::Scratch {
  long long capacity = 0;
  std::unique_ptr<SortKey[], FreeDeleter> keys[2];
  std::unique_ptr<uint32_t[]> node_photon;
  std::unique_ptr<uint8_t[]> node_axis;

  void reserve(long long n) {
    if (n <= capacity) return;
    for (auto& k : keys) k.reset();
    node_photon.reset();
    node_axis.reset();
    capacity = 0;
    for (auto& k : keys) k = huge_alloc<SortKey>(3 * n);
    node_photon.reset(new uint32_t[n]);
    node_axis.reset(new uint8_t[n]);
    capacity = n;
  }
};

KdTreeBuilder::KdTreeBuilder() : s_(std::make_unique<Scratch>()) {}
KdTreeBuilder::~KdTreeBuilder() = default;

long long KdTreeBuilder::bytes_per_photon() {
  return (long long)(2 * 3 * sizeof(SortKey) + sizeof(uint32_t) + sizeof(uint8_t));
}

long long KdTreeBuilder::scratch_bytes() const { return s_->capacity * bytes_per_photon(); }

void KdTreeBuilder::build(const std::vector<Photon>& photons, std::vector<Photon>& tree) {
  tree.resize(photons.size());
  build(photons.data(), (long long)photons.size(), tree.data(), -1);
}

void KdTreeBuilder::build(const Photon* photons, long long n, Photon* out, int tag_mask) {
  if (n > INT_MAX) throw std::invalid_argument("build_photon_kdtree: more than INT_MAX photons");
  auto at = [&](long long i) -> const Photon& { return photons[i]; };
  if (n == 0) return;
  auto blocks = [n](auto&& f) {
    tbb::parallel_for(tbb::blocked_range<long long>(0, n, kBlock), [&](const tbb::blocked_range<long long>& r) {
      for (long long i = r.begin(); i < r.end(); ++i) f(i);
    });
  };
  s_->reserve(n);
  PresortedBuild b;
  for (int a = 0; a < 3; ++a) {
    b.buf[0][a] = s_->keys[0].get() + a * n;
    b.buf[1][a] = s_->keys[1].get() + a * n;
  }
  b.node_photon = s_->node_photon.get();
  b.node_axis = s_->node_axis.get();
  // The photons in input order, then sorted on each axis into buf[0]: an
  // LSD sort is stable, so ties keep the input order, (k[a], idx). The input
  // lies in axis 0's scratch, free once the first digit is scattered.
  SortKey* input = b.buf[1][0];
  blocks([&](long long i) {
    SortKey& e = input[i];
    const Photon& p = at(i);
    for (int a = 0; a < 3; ++a) {
      // A NaN has no place in the radix keys' order (as check_input, here in the pass that makes them).
      if (!std::isfinite(p.pos[a]))
        throw std::invalid_argument("build_photon_kdtree: photon " + std::to_string(i) + " has a non-finite position");
      e.k[a] = order_key(p.pos[a]);
    }
    e.idx = (uint32_t)i;
  });
  SortKey* const sorted[3] = {b.buf[0][0], b.buf[0][1], b.buf[0][2]};
  SortKey* const tmp[3] = {b.buf[1][0], b.buf[1][1], b.buf[1][2]};
  radix_sort3(input, sorted, tmp, n);
  presorted(b, n, 0, 0, 0, 0, 0u);
  // A gather from all over the input: prefetched some nodes ahead.
  constexpr long long kAhead = 16;
  blocks([&](long long i) {
    if (i + kAhead < n) __builtin_prefetch(&at(b.node_photon[i + kAhead]));
    Photon& p = out[i];
    p = at(b.node_photon[i]);
    p.tag &= tag_mask;
    p.flags = b.node_axis[i];
  });
}

void build_photon_kdtree(std::vector<Photon>& photons) {
  KdTreeBuilder builder;
  std::vector<Photon> tree;
  builder.build(photons, tree);
  photons.swap(tree);
}

void build_photon_kdtree_reference(std::vector<Photon>& photons) {
  check_input(photons);
  const long long n = (long long)photons.size();
  if (n == 0) return;
  std::vector<Key> keys((size_t)n);
  for (long long i = 0; i < n; ++i) {
    for (int a = 0; a < 3; ++a) keys[(size_t)i].p[a] = photons[(size_t)i].pos[a];
    keys[(size_t)i].idx = (uint32_t)i;
  }
  std::vector<Photon> tree((size_t)n);
  reference(keys.data(), n, 0, photons.data(), tree.data());
  photons.swap(tree);
}

}  // namespace quasar
