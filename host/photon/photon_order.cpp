#include "photon/photon_order.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <cstring>
#include <stdexcept>
#include <string>

namespace quasar {

namespace {

constexpr long long kBlock = 1 << 16;

unsigned event_of(const Photon& p) { return (unsigned)p.tag >> PHOTON_EVENT_SHIFT; }

// Within a path: by event number, then (two records of one event: a photon
// crossing two transparent sensors without scattering) by the record's bytes,
// so that the order is a function of the set of records alone.
bool before_in_path(const Photon& a, const Photon& b) {
  const unsigned ea = event_of(a), eb = event_of(b);
  if (ea != eb) return ea < eb;
  return std::memcmp(&a, &b, sizeof(Photon)) < 0;
}

template <class F>
void blocks(long long n, const F& f) {
  tbb::parallel_for(tbb::blocked_range<long long>(0, n, kBlock), [&](const tbb::blocked_range<long long>& r) {
    for (long long i = r.begin(); i < r.end(); ++i) f(i);
  });
}

}  // namespace

void canonical_photon_order(std::vector<Photon>& photons) {
  tbb::parallel_sort(photons.begin(), photons.end(), [](const Photon& a, const Photon& b) {
    if (a.flags != b.flags) return (unsigned)a.flags < (unsigned)b.flags;
    return before_in_path(a, b);
  });
  for (auto& p : photons) {
    p.tag &= PHOTON_TAG_MASK;
    p.flags = 0;
  }
}

CanonicalOrder::CanonicalOrder() = default;
CanonicalOrder::~CanonicalOrder() = default;

void CanonicalOrder::compute(const std::vector<Photon>& photons, long long paths) {
  const long long n = (long long)photons.size();
  if (paths < 0 || paths > (long long)UINT32_MAX || n > (long long)UINT32_MAX)
    throw std::invalid_argument("canonical photon order: more than 2^32 photons or paths");
  order_.resize((size_t)n);
  // start_[p + 1] counts path p's deposits, then (prefix sum) start_[p] is
  // the first rank of path p. The scatter's atomic cursors leave start_[p]
  // at the end of path p; the ranks within a path depend on the timing until
  // the paths are sorted by event below.
  start_.assign((size_t)paths + 1, 0u);
  // The first read of the records also keeps each one's (path, event) in 8
  // bytes, which the scatter and the sort by event read instead.
  key_.resize((size_t)n);
  uint32_t* start = start_.data();
  uint64_t* key = key_.data();
  blocks(n, [&](long long i) {
    const Photon& ph = photons[(size_t)i];
    const unsigned path = (unsigned)ph.flags;
    if (path >= (unsigned long long)paths)
      throw std::invalid_argument("canonical photon order: photon " + std::to_string(i) + " has path index " +
                                  std::to_string(path) + ", the pass emitted " + std::to_string(paths));
    key[i] = (uint64_t)path << 32 | event_of(ph);
    __atomic_fetch_add(&start[path + 1], 1u, __ATOMIC_RELAXED);
  });
  for (long long p = 1; p <= paths; ++p) start[p] += start[p - 1];
  uint32_t* order = order_.data();
  blocks(n, [&](long long i) {
    order[__atomic_fetch_add(&start[key[i] >> 32], 1u, __ATOMIC_RELAXED)] = (uint32_t)i;
  });
  blocks(paths, [&](long long p) {
    const uint32_t b = p == 0 ? 0u : start[p - 1], e = start[p];
    if (e - b < 2) return;
    std::sort(order + b, order + e, [&](uint32_t x, uint32_t y) {
      return key[x] != key[y] ? key[x] < key[y] : before_in_path(photons[x], photons[y]);
    });
  });
}

void CanonicalOrder::gather(const std::vector<Photon>& photons, std::vector<Photon>& out) const {
  const long long n = (long long)order_.size();
  out.resize((size_t)n);
  constexpr long long kAhead = 16;
  const uint32_t* order = order_.data();
  blocks(n, [&](long long r) {
    if (r + kAhead < n) __builtin_prefetch(&photons[order[r + kAhead]]);
    out[(size_t)r] = photons[order[r]];
  });
}

void CanonicalOrder::group_by_tag(const std::vector<Photon>& photons) {
  const long long n = (long long)order_.size();
  long long count[3] = {0, 0, 0};
  for (long long r = 0; r < n; ++r) {
    const int t = photons[order_[(size_t)r]].tag & PHOTON_TAG_MASK;
    if (t < 0 || t > 2) throw std::invalid_argument("canonical photon order: photon tag " + std::to_string(t));
    ++count[t];
  }
  tag_start_[0] = 0;
  for (int t = 0; t < 3; ++t) tag_start_[t + 1] = tag_start_[t] + (int)count[t];
  grouped_.resize((size_t)n);
  int cursor[3] = {tag_start_[0], tag_start_[1], tag_start_[2]};
  for (long long r = 0; r < n; ++r) {
    const uint32_t i = order_[(size_t)r];
    grouped_[(size_t)cursor[photons[i].tag & PHOTON_TAG_MASK]++] = i;
  }
  order_.swap(grouped_);
}

}  // namespace quasar
