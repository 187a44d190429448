// kdtree_build.cpp: left-balanced median kd-tree over photons (see the header).
#include "photon/kdtree_build.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <string>

#include <sys/mman.h>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace quasar {
namespace {

// Subtrees smaller than this are built by one task.
constexpr long long kParallelGrain = 1 << 15;
// Subtrees at least this large also split their node's partition between tasks.
constexpr long long kParallelPartition = 1 << 17;
// Photons per block of the parallel loops and of a large node's histograms.
constexpr long long kBlock = 1 << 16;

void check_input(const std::vector<Photon>& photons) {
  if ((long long)photons.size() > INT_MAX)
    throw std::invalid_argument("build_photon_kdtree: more than INT_MAX photons");
  tbb::parallel_for(tbb::blocked_range<size_t>(0, photons.size(), kBlock), [&](const tbb::blocked_range<size_t>& r) {
    for (size_t i = r.begin(); i < r.end(); ++i)
      for (int a = 0; a < 3; ++a)
        // A NaN has no place in an order (nth_element's strict weak order).
        if (!std::isfinite(photons[i].pos[a]))
          throw std::invalid_argument("build_photon_kdtree: photon " + std::to_string(i) +
                                      " has a non-finite position");
  });
}

// ---- The selection build ---------------------------------------------------

// What the builds move: 16 bytes instead of a 48-byte Photon.
struct Key {
  float p[3];
  uint32_t idx;
};

// The order on an axis: (coordinate, index in the input). -0 and +0 are
// equal coordinates, so their order is the indices'.
bool key_less(const Key& a, const Key& b, int axis) {
  return a.p[axis] < b.p[axis] || (a.p[axis] == b.p[axis] && a.idx < b.idx);
}

struct Box {
  float lo[3] = {INFINITY, INFINITY, INFINITY};
  float hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  void grow(const Key& k) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], k.p[a]);
      hi[a] = std::max(hi[a], k.p[a]);
    }
  }
  void grow(const Box& b) {
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], b.lo[a]);
      hi[a] = std::max(hi[a], b.hi[a]);
    }
  }
};

// Ties (degenerate boxes: a point, a plane, a line) go to the lowest axis.
int widest_axis(const Box& b) {
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (b.hi[a] - b.lo[a] > b.hi[axis] - b.lo[axis]) axis = a;
  return axis;
}

Box bounds(const Key* k, long long n) {
  Box b;
  for (long long i = 0; i < n; ++i) b.grow(k[i]);
  return b;
}

// A coordinate's bin among `count` equal bins of [lo, hi]: non-decreasing in
// the coordinate (each rounding step is), so a photon in a lower bin comes
// before every photon of a higher one. A box of zero extent is one bin.
struct Bins {
  float lo = 0, scale = 0, last = 0;
  int count = 1;
  // scale is capped, not infinite: (x - lo) * scale is then never NaN.
  Bins(float l, float h, int count)
      : lo(l), scale(h > l ? (float)std::min((double)FLT_MAX, count / ((double)h - (double)l)) : 0.0f),
        last((float)(count - 1)), count(count) {}
  int operator()(float x) const { return (int)std::min((x - lo) * scale, last); }
};

// Four lanes of a key (its coordinates and, in the last, its index's bits,
// which the bounds below carry along unread): GCC/Clang vector extensions, so
// the bounds of a split take no branches.
using V4 = float __attribute__((vector_size(16)));
using M4 = int __attribute__((vector_size(16)));

V4 as_v4(const Key& k) {
  V4 v;
  std::memcpy(&v, &k, sizeof v);
  return v;
}

// The bounds of the photons a split sends to one side, as four lanes.
struct VBox {
  V4 lo = {INFINITY, INFINITY, INFINITY, INFINITY};
  V4 hi = {-INFINITY, -INFINITY, -INFINITY, -INFINITY};
  // Grows by v where `mask` is all ones, not at all where it is zero.
  void grow(V4 v, M4 mask) {
    const V4 inf = {INFINITY, INFINITY, INFINITY, INFINITY};
    const V4 l = mask ? v : inf, h = mask ? v : -inf;
    lo = lo < l ? lo : l;
    hi = hi > h ? hi : h;
  }
  Box box() const {
    Box b;
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = lo[a];
      b.hi[a] = hi[a];
    }
    return b;
  }
};

struct SelectBuild {
  uint32_t* node_photon;  // out: the input index of each node's photon
  uint8_t* node_axis;     // out: its split axis
};

// A key's place in the order on one axis as one unsigned integer: the
// coordinate's bits made monotone (-0 first becomes +0, so the two are equal
// coordinates) above the index, so that u < v exactly when key_less.
uint64_t order_key(const Key& k, int axis) {
  const float x = k.p[axis] + 0.0f;  // -0 + 0 is +0
  uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  u ^= (uint32_t)((int32_t)u >> 31) | 0x80000000u;
  return (uint64_t)u << 32 | k.idx;
}

// keys[0, n) sorted on `axis` for n <= kRankSort, by counting each key's
// rank (n * n comparisons of order_key, no branch).
constexpr long long kRankSort = 32;
void rank_sort(Key* keys, long long n, int axis) {
  uint64_t o[kRankSort];
  Key copy[kRankSort];
  for (long long i = 0; i < n; ++i) {
    o[i] = order_key(keys[i], axis);
    copy[i] = keys[i];
  }
  for (long long i = 0; i < n; ++i) {
    long long rank = 0;
    for (long long j = 0; j < n; ++j) rank += o[j] < o[i];
    keys[rank] = copy[i];
  }
}

// keys[0, n) become the subtree rooted at `node`, in place, for n <=
// kSmallSubtree: each node sorts its keys on its widest axis by counting
// each key's rank (n * n comparisons of order_key, no branch), so its
// median is keys[m] and its children's keys are the two sides.
constexpr long long kSmallSubtree = 8;
static_assert(kSmallSubtree <= kRankSort, "small_subtree sorts by rank_sort");

void small_subtree(const SelectBuild& b, Key* keys, long long n, long long node) {
  while (n > 1) {
    const int axis = widest_axis(bounds(keys, n));
    const long long m = kdtree_left_size(n);
    rank_sort(keys, n, axis);
    b.node_photon[node] = keys[m].idx;
    b.node_axis[node] = (uint8_t)axis;
    small_subtree(b, keys, m, 2 * node + 1);
    keys += m + 1;
    n -= m + 1;
    node = 2 * node + 2;
  }
  if (n == 1) {  // a leaf: its box is a point, whose widest axis is the lowest
    b.node_photon[node] = keys[0].idx;
    b.node_axis[node] = 0;
  }
}

// ---- Subtrees in cache: three presorted orders -----------------------------
//
// A subtree of at most kPresorted keys (its keys and orders about L2's size;
// 2^15 measured best of 2^14, 2^15 and 2^16)
// sorts its keys once on each axis by (coordinate, index); every node of it
// then reads its median at rank m of its own axis's order, its children's
// tight bounds at the ends of their ranges of the three orders, and splits
// the other two orders by one stable pass each (a side flag a key). The
// ranges of one node are the same in the three orders, so nothing is
// searched and nothing is compared below the subtree's root.
constexpr long long kPresorted = 1 << 15;
static_assert(kPresorted <= 65536, "the orders hold 16-bit local indices");

// The monotone bits of order_key without the index: 11-bit digits, so a
// sort takes at most three passes (fewer where a digit is one value for all).
constexpr int kDigit = 11;
constexpr int kDigits = 3;
constexpr uint32_t kDigitMask = (1u << kDigit) - 1;

struct PresortScratch {
  std::vector<uint64_t> sort[2];  // (monotone coordinate << 32) | local index
  std::vector<uint16_t> order[2][3];  // two buffers of the three orders
  std::vector<uint8_t> side;          // 0 left, 1 right, 2 the median
  std::vector<uint16_t> tmp[2];       // a split's two sides (8 lanes of slack)
  std::vector<uint32_t> hist;         // kDigits histograms
  void reserve(long long n) {
    if ((long long)side.size() >= n) return;
    for (auto& v : tmp) v.resize((size_t)n + 8);
    for (auto& v : sort) v.resize((size_t)n);
    for (auto& buf : order)
      for (auto& v : buf) v.resize((size_t)n);
    side.resize((size_t)n);
    hist.resize((size_t)kDigits << kDigit);
  }
};

// One stable LSD radix pass set over the 32 bits above each element's low
// word: a[0, n) sorted by them (equal ones keep their order), t[0, n) the
// other buffer; returns the buffer that holds the result.
uint64_t* radix_high32(uint64_t* a, uint64_t* t, long long n, uint32_t* h) {
  std::fill(h, h + ((size_t)kDigits << kDigit), 0u);
  for (long long i = 0; i < n; ++i) {
    const uint32_t u = (uint32_t)(a[i] >> 32);
    for (int d = 0; d < kDigits; ++d) ++h[((size_t)d << kDigit) + ((u >> (d * kDigit)) & kDigitMask)];
  }
  for (int d = 0; d < kDigits; ++d) {
    uint32_t* hd = h + ((size_t)d << kDigit);
    const int shift = 32 + d * kDigit;
    if (hd[(a[0] >> shift) & kDigitMask] == (uint32_t)n) continue;  // one value of this digit: the identity
    uint32_t sum = 0;
    for (uint32_t j = 0; j <= kDigitMask; ++j) {
      const uint32_t c = hd[j];
      hd[j] = sum;
      sum += c;
    }
    for (long long i = 0; i < n; ++i) t[hd[(a[i] >> shift) & kDigitMask]++] = a[i];
    std::swap(a, t);
  }
  return a;
}

// order[0][axis][0, n) becomes keys[0, n)'s local indices in the order
// (coordinate, index) on each axis: the local indices sorted by index first
// (the buffer's order is not the index's: the median bins above permuted
// some keys), then by each axis's monotone coordinate bits, stably.
void presort(PresortScratch& s, const Key* keys, long long n) {
  uint64_t* a = s.sort[0].data();
  uint64_t* t = s.sort[1].data();
  uint32_t* h = s.hist.data();
  bool by_index = true;
  for (long long i = 0; i < n; ++i) {
    a[i] = (uint64_t)keys[i].idx << 32 | (uint64_t)i;
    by_index = by_index && (i == 0 || keys[i - 1].idx < keys[i].idx);
  }
  const uint64_t* p = by_index ? a : radix_high32(a, t, n, h);
  std::vector<uint16_t>& by_idx = s.order[1][0];  // free until the orders are split
  for (long long i = 0; i < n; ++i) by_idx[(size_t)i] = (uint16_t)p[i];
  for (int axis = 0; axis < 3; ++axis) {
    for (long long i = 0; i < n; ++i) {
      const uint16_t j = by_idx[(size_t)i];
      a[i] = (order_key(keys[j], axis) & 0xffffffff00000000ull) | j;
    }
    const uint64_t* r = radix_high32(a, t, n, h);
    uint16_t* o = s.order[0][axis].data();
    for (long long i = 0; i < n; ++i) o[i] = (uint16_t)r[i];
  }
}

// y[0, m) becomes the keys of x[0, n) of side 0 and y[m + 1, n) those of
// side 1, each side in x's order; the one key of side 2 (the median) is left
// out. Scalar: branch-free, the median's side bit taken as the left's, then
// moved out of the left side (which keeps its order).
void split_order_scalar(const uint16_t* x, uint16_t* y, long long n, long long m, const uint8_t* side) {
  long long l = 0, r = m + 1, at_med = 0;
  for (long long i = 0; i < n; ++i) {
    const uint16_t v = x[i];
    const long long sd = side[v], is_med = sd >> 1, rt = sd & 1;  // masks, not `rt ? r : l`: GCC makes that a branch
    at_med |= l & -is_med;
    y[(l & (rt - 1)) | (r & -rt)] = v;
    l += rt ^ 1;
    r += rt;
  }
  std::memmove(y + at_med, y + at_med + 1, (size_t)(m - at_med) * sizeof(uint16_t));
}

#if defined(__x86_64__) && defined(__GNUC__)
// Eight lanes at a time (SSSE3): the sides of eight keys as two bit masks,
// each side's lanes compressed to the front by pshufb with a table of the
// 256 masks, stored whole (8 lanes of slack in the two buffers) and the
// cursor moved by the popcount; then both sides copied into y.
struct CompressTable {
  alignas(16) uint8_t ctrl[256][16];
  CompressTable() {
    for (int mask = 0; mask < 256; ++mask) {
      int k = 0;
      for (int j = 0; j < 8; ++j)
        if (mask >> j & 1) {
          ctrl[mask][2 * k] = (uint8_t)(2 * j);
          ctrl[mask][2 * k + 1] = (uint8_t)(2 * j + 1);
          ++k;
        }
      for (; k < 8; ++k) ctrl[mask][2 * k] = ctrl[mask][2 * k + 1] = 0x80;
    }
  }
};
const CompressTable kCompress;

__attribute__((target("ssse3,popcnt"))) void split_order_ssse3(const uint16_t* x, uint16_t* y, long long n,
                                                                   long long m, const uint8_t* side, uint16_t* lt,
                                                                   uint16_t* rt) {
  long long l = 0, r = 0, i = 0;
  const __m128i zero = _mm_setzero_si128(), one = _mm_set1_epi8(1);
  for (; i + 8 <= n; i += 8) {
    const __m128i v = _mm_loadu_si128((const __m128i*)(x + i));
    uint64_t w = 0;
    for (int j = 0; j < 8; ++j) w |= (uint64_t)side[x[i + j]] << (8 * j);
    const __m128i sd = _mm_cvtsi64_si128((long long)w);
    const int ml = _mm_movemask_epi8(_mm_cmpeq_epi8(sd, zero)) & 0xff;
    const int mr = _mm_movemask_epi8(_mm_cmpeq_epi8(sd, one)) & 0xff;
    _mm_storeu_si128((__m128i*)(lt + l), _mm_shuffle_epi8(v, _mm_load_si128((const __m128i*)kCompress.ctrl[ml])));
    _mm_storeu_si128((__m128i*)(rt + r), _mm_shuffle_epi8(v, _mm_load_si128((const __m128i*)kCompress.ctrl[mr])));
    l += _mm_popcnt_u32((unsigned)ml);
    r += _mm_popcnt_u32((unsigned)mr);
  }
  for (; i < n; ++i) {
    const uint16_t v = x[i];
    const int sd = side[v];
    lt[l] = v;
    rt[r] = v;
    l += sd == 0;
    r += sd == 1;
  }
  std::memcpy(y, lt, (size_t)l * sizeof(uint16_t));
  std::memcpy(y + m + 1, rt, (size_t)r * sizeof(uint16_t));
}

// __builtin_cpu_init first: a static initializer may run before libgcc's
// own detection.
bool detect_ssse3() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("ssse3") && __builtin_cpu_supports("popcnt");
}
const bool kHaveSsse3 = detect_ssse3();
#endif

std::atomic<bool> g_portable_only{false};  // kdtree_build_portable_only

void split_order(const uint16_t* x, uint16_t* y, long long n, long long m, const uint8_t* side, uint16_t* lt,
                 uint16_t* rt) {
#if defined(__x86_64__) && defined(__GNUC__)
  if (kHaveSsse3 && !g_portable_only.load(std::memory_order_relaxed))
    return split_order_ssse3(x, y, n, m, side, lt, rt);
#endif
  (void)lt;
  (void)rt;
  split_order_scalar(x, y, n, m, side);
}

// The subtree of ranks [at, at + n) of the orders in buffer `buf`, rooted at
// `node`; the other buffer's same ranks are free.
void presorted_node(const SelectBuild& b, PresortScratch& s, const Key* keys, int buf, long long at, long long n,
                    long long node) {
  uint8_t* const side = s.side.data();
  while (n > kSmallSubtree) {
    const uint16_t* src[3];
    uint16_t* dst[3];
    for (int a = 0; a < 3; ++a) {
      src[a] = s.order[buf][a].data() + at;
      dst[a] = s.order[buf ^ 1][a].data() + at;
    }
    // The widest axis of the tight bounds (ties to the lowest, as widest_axis).
    int axis = 0;
    float widest = keys[src[0][n - 1]].p[0] - keys[src[0][0]].p[0];
    for (int a = 1; a < 3; ++a) {
      const float e = keys[src[a][n - 1]].p[a] - keys[src[a][0]].p[a];
      if (e > widest) {
        widest = e;
        axis = a;
      }
    }
    const long long m = kdtree_left_size(n);
    const uint16_t* so = src[axis];
    b.node_photon[node] = keys[so[m]].idx;
    b.node_axis[node] = (uint8_t)axis;
    for (long long i = 0; i < m; ++i) side[so[i]] = 0;
    side[so[m]] = 2;
    for (long long i = m + 1; i < n; ++i) side[so[i]] = 1;
    std::memcpy(dst[axis], so, (size_t)n * sizeof(uint16_t));
    for (int a = 0; a < 3; ++a)
      if (a != axis) split_order(src[a], dst[a], n, m, side, s.tmp[0].data(), s.tmp[1].data());
    presorted_node(b, s, keys, buf ^ 1, at, m, 2 * node + 1);
    buf ^= 1;
    at += m + 1;
    n -= m + 1;
    node = 2 * node + 2;
  }
  Key small[kSmallSubtree];
  const uint16_t* o = s.order[buf][0].data() + at;
  for (long long i = 0; i < n; ++i) small[i] = keys[o[i]];
  small_subtree(b, small, n, node);
}

void presorted_subtree(const SelectBuild& b, const Key* keys, long long n, long long node) {
  thread_local PresortScratch s;
  s.reserve(n);
  presort(s, keys, n);
  presorted_node(b, s, keys, 0, 0, n, node);
}

// One node's split of src[0, n) on `axis` around rank m, into dst[0, n): a
// histogram of the coordinates' bins finds the bin of rank m; the photons of
// lower bins go to dst[0, lo), those of that bin to dst[lo, lo + mid), the
// rest after; nth_element then places the median inside the middle range.
// Blocks of kBlock photons count and scatter in parallel (for n >=
// kParallelPartition) at offsets that depend on the input alone. Returns the
// bounds of the two children's photons in `left` and `right`.
void split_node(const Key* src, Key* dst, long long n, long long m, int axis, const Bins& bins, Box& left,
                Box& right) {
  const int nb = bins.count;
  const long long blocks = n >= kParallelPartition ? (n + kBlock - 1) / kBlock : 1;
  const long long block = blocks == 1 ? n : kBlock;
  auto each_block = [&](auto&& f) {
    if (blocks == 1) f(0LL);
    else tbb::parallel_for(0LL, blocks, [&](long long k) { f(k); });
  };
  // One block (the common case, small nodes) uses the stack; many, the heap.
  uint32_t local[2048];
  long long local_start[3];
  std::vector<uint32_t> many;
  std::vector<long long> many_start;
  uint32_t* hist = local;
  long long* start = local_start;
  if (blocks > 1) {
    many.resize((size_t)(blocks * nb));
    many_start.resize((size_t)(3 * blocks));
    hist = many.data();
    start = many_start.data();
  }
  each_block([&](long long k) {
    uint32_t* h = hist + k * nb;
    std::fill(h, h + nb, 0u);
    for (long long i = k * block, e = std::min(n, i + block); i < e; ++i) ++h[bins(src[i].p[axis])];
  });
  // The bin of rank m, and each block's start in the three ranges.
  auto total = [&](int j) {
    long long t = 0;
    for (long long k = 0; k < blocks; ++k) t += hist[k * nb + j];
    return t;
  };
  int mid_bin = 0;
  long long below = 0;
  for (long long t; below + (t = total(mid_bin)) <= m; ++mid_bin) below += t;
  const long long lo_n = below, mid_n = total(mid_bin);
  long long at[3] = {0, lo_n, lo_n + mid_n};
  for (long long k = 0; k < blocks; ++k) {
    const uint32_t* h = hist + k * nb;
    long long c[3] = {0, h[mid_bin], 0};
    for (int j = 0; j < mid_bin; ++j) c[0] += h[j];
    c[2] = std::min(n, (k + 1) * block) - k * block - c[0] - c[1];
    for (int s = 0; s < 3; ++s) {
      start[3 * k + s] = at[s];
      at[s] += c[s];
    }
  }
  // Scatter, keeping the bounds of the lower and the upper range (min and
  // max do not depend on the order they are taken in).
  Box local_box[2];
  std::vector<Box> many_box(blocks > 1 ? (size_t)(2 * blocks) : 0);
  Box* box = blocks > 1 ? many_box.data() : local_box;
  each_block([&](long long k) {
    // The three cursors stay in registers: the destination is selected by
    // masks (an indexed array of cursors would pass each increment through
    // a store and a load, a chain of store forwardings a key).
    long long o0 = start[3 * k], o1 = start[3 * k + 1], o2 = start[3 * k + 2];
    VBox lo_box, hi_box;
    for (long long i = k * block, e = std::min(n, i + block); i < e; ++i) {
      const Key x = src[i];
      const int j = bins(x.p[axis]);
      const long long is0 = j < mid_bin, is2 = j > mid_bin, is1 = 1 - is0 - is2;
      dst[(o0 & -is0) | (o1 & -is1) | (o2 & -is2)] = x;
      o0 += is0;
      o1 += is1;
      o2 += is2;
      const V4 v = as_v4(x);
      lo_box.grow(v, M4{} - (int)is0);
      hi_box.grow(v, M4{} - (int)is2);
    }
    box[2 * k] = lo_box.box();
    box[2 * k + 1] = hi_box.box();
  });
  left = Box();
  right = Box();
  for (long long k = 0; k < blocks; ++k) {
    left.grow(box[2 * k]);
    right.grow(box[2 * k + 1]);
  }
  Key* mid = dst + lo_n;
  const long long r = m - lo_n;
  if (mid_n <= kRankSort) rank_sort(mid, mid_n, axis);
  else std::nth_element(mid, mid + r, mid + mid_n, [axis](const Key& x, const Key& y) { return key_less(x, y, axis); });
  left.grow(bounds(mid, r));
  right.grow(bounds(mid + r + 1, mid_n - r - 1));
}

// The subtree of src[0, n) rooted at `node`, whose photons' bounds are
// `box`; dst[0, n) is free. Children swap the two buffers.
void select_subtree(const SelectBuild& b, Key* src, Key* dst, long long n, long long node, Box box) {
  while (n > kPresorted) {
    const int axis = widest_axis(box);
    const long long m = kdtree_left_size(n);
    // About 8 photons a bin, at most 2048 bins (8 KiB of counts, in L1).
    int nb = 4;
    while (nb < 2048 && nb * 8 < n) nb *= 2;
    Box left, right;
    split_node(src, dst, n, m, axis, Bins(box.lo[axis], box.hi[axis], nb), left, right);
    b.node_photon[node] = dst[m].idx;
    b.node_axis[node] = (uint8_t)axis;
    const long long nr = n - m - 1;
    if (n >= kParallelGrain) {
      tbb::parallel_invoke([=, &b] { select_subtree(b, dst, src, m, 2 * node + 1, left); },
                           [=, &b] { select_subtree(b, dst + m + 1, src + m + 1, nr, 2 * node + 2, right); });
      return;
    }
    select_subtree(b, dst, src, m, 2 * node + 1, left);
    std::swap(src, dst);
    src += m + 1;
    dst += m + 1;
    n = nr;
    node = 2 * node + 2;
    box = right;
  }
  presorted_subtree(b, src, n, node);
}

// ---- The reference build ------------------------------------------------------

// keys[0, n) become the subtree rooted at `node` of dst.
void reference(Key* keys, long long n, long long node, const Photon* src, Photon* dst) {
  while (n > 0) {
    int axis = widest_axis(bounds(keys, n));
    long long m = kdtree_left_size(n);
    std::nth_element(keys, keys + m, keys + n, [axis](const Key& a, const Key& b) { return key_less(a, b, axis); });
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

void kdtree_build_portable_only(bool on) { g_portable_only.store(on); }

long long kdtree_left_size(long long n) {
  if (n <= 1) return 0;
  const int h = 63 - __builtin_clzll((unsigned long long)n);  // index of the last (possibly partial) level
  long long full = (1LL << h) - 1;      // nodes above the last level
  long long last = n - full;            // nodes on the last level, 1 .. 2^h
  long long half = 1LL << (h - 1);      // of which the left subtree holds up to this
  return (full - 1) / 2 + std::min(last, half);
}

// Scratch of `bytes` in 2 MiB pages where the kernel grants them
// (transparent huge pages in "madvise" mode, as on Debian): a node's split
// streams two arrays of 16-byte keys (three ranges written at once), which
// with 4 KiB pages miss the TLB. Not value-initialised: every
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
  std::unique_ptr<Key[], FreeDeleter> keys[2];
  std::unique_ptr<uint32_t[]> node_photon;
  std::unique_ptr<uint8_t[]> node_axis;

  void reserve(long long n) {
    if (n <= capacity) return;
    for (auto& k : keys) k.reset();
    node_photon.reset();
    node_axis.reset();
    capacity = 0;
    for (auto& k : keys) k = huge_alloc<Key>(n);
    node_photon.reset(new uint32_t[n]);
    node_axis.reset(new uint8_t[n]);
    capacity = n;
  }
};

KdTreeBuilder::KdTreeBuilder() : s_(std::make_unique<Scratch>()) {}
KdTreeBuilder::~KdTreeBuilder() = default;

long long KdTreeBuilder::bytes_per_photon() {
  return (long long)(2 * sizeof(Key) + sizeof(uint32_t) + sizeof(uint8_t));
}

long long KdTreeBuilder::scratch_bytes() const { return s_->capacity * bytes_per_photon(); }

void KdTreeBuilder::build(const std::vector<Photon>& photons, std::vector<Photon>& tree) {
  tree.resize(photons.size());
  build(photons.data(), (long long)photons.size(), tree.data(), -1);
}

void KdTreeBuilder::build(const Photon* photons, long long n, Photon* out, int tag_mask) {
  if (n > INT_MAX) throw std::invalid_argument("build_photon_kdtree: more than INT_MAX photons");
  if (n == 0) return;
  s_->reserve(n);
  Key* const keys = s_->keys[0].get();
  SelectBuild b{s_->node_photon.get(), s_->node_axis.get()};
  // The keys in input order and their bounds, per block (merged in any
  // order: min and max are the same).
  const long long blocks = (n + kBlock - 1) / kBlock;
  std::vector<Box> box((size_t)blocks);
  tbb::parallel_for(0LL, blocks, [&](long long k) {
    Box bb;
    for (long long i = k * kBlock, e = std::min(n, i + kBlock); i < e; ++i) {
      const Photon& p = photons[i];
      Key& key = keys[i];
      for (int a = 0; a < 3; ++a) {
        // A NaN has no place in an order (nth_element's strict weak order, the bins).
        if (!std::isfinite(p.pos[a]))
          throw std::invalid_argument("build_photon_kdtree: photon " + std::to_string(i) + " has a non-finite position");
        key.p[a] = p.pos[a];
      }
      key.idx = (uint32_t)i;
      bb.grow(key);
    }
    box[(size_t)k] = bb;
  });
  Box all;
  for (const Box& bb : box) all.grow(bb);
  select_subtree(b, keys, s_->keys[1].get(), n, 0, all);
  // A gather from all over the input: prefetched some nodes ahead.
  constexpr long long kAhead = 16;
  tbb::parallel_for(tbb::blocked_range<long long>(0, n, kBlock), [&](const tbb::blocked_range<long long>& r) {
    for (long long i = r.begin(); i < r.end(); ++i) {
      if (i + kAhead < n) __builtin_prefetch(&photons[b.node_photon[i + kAhead]]);
      Photon& p = out[i];
      p = photons[b.node_photon[i]];
      p.tag &= tag_mask;
      p.flags = b.node_axis[i];
    }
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
