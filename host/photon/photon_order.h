// The photon kernel deposits through an atomic counter, so the order of the
// photon buffer depends on thread timing. The canonical order, by (path
// index, event number), makes the kd-tree, the gather's summation order and
// therefore the image deterministic for a seed.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "kernels/shared/types.h"

namespace quasar {

// Sorts photons written by photon_trace.cl into (path, event) order and
// clears the ordering fields (flags = 0, tag without the event number). The
// definition, kept as the reference of CanonicalOrder's tests.
void canonical_photon_order(std::vector<Photon>& photons);

// The same order as a permutation: order()[r] is the index in `photons` of
// the r-th photon of the canonical order; gather() moves the records there in
// one pass (the order is nearly the kernel's, so the reads are nearly
// sequential). A counting sort on the
// path index (paths = the pass's emitted photons, every flags < paths), then
// each path's few deposits by event number: O(photons + paths) in 4-byte
// moves, where canonical_photon_order sorts 48-byte records by comparison.
// Keeps its memory from one pass to the next. Throws std::invalid_argument
// if a path index is out of range or a path has two deposits with one event
// number (the order would depend on the timing again).
class CanonicalOrder {
 public:
  CanonicalOrder();
  ~CanonicalOrder();
  void compute(const std::vector<Photon>& photons, long long paths);
  const uint32_t* order() const { return order_.data(); }
  // out[r] = photons[order()[r]] (out resized; its storage reused).
  void gather(const std::vector<Photon>& photons, std::vector<Photon>& out) const;
  // Of the last compute: photons of tag t are order()[tag_start(t), tag_start(t + 1)),
  // canonical order kept within each (group_by_tag).
  void group_by_tag(const std::vector<Photon>& photons);
  int tag_start(int t) const { return tag_start_[t]; }
  // Bytes held per photon and per path (of capacity).
  static constexpr long long kBytesPerPhoton = 2 * sizeof(uint32_t) + sizeof(uint64_t), kBytesPerPath = sizeof(uint32_t);

 private:
  std::vector<uint32_t> order_, grouped_, start_;
  std::vector<uint64_t> key_;  // (path, event) of each record
  int tag_start_[4] = {0, 0, 0, 0};
};

}  // namespace quasar
