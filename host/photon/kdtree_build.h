// kdtree_build.h: the photon array becomes a left-balanced implicit kd-tree.
//
// After build_photon_kdtree the photons are reordered so that node i of the
// tree is photons[i], with children 2i+1 and 2i+2 (those < size()), and each
// node splits its subtree on axis `flags & PHOTON_AXIS_MASK` at its own position: photons in
// the left subtree have coordinate <= it, those in the right subtree >= it.
// kernels/shared/kdtree.h queries this layout on the host and on devices.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "kernels/shared/types.h"

namespace quasar {

// Median split of each subtree on the axis of largest extent of its bounding
// box (Jensen 2001, ch. 6, "balancing"), so the tree has floor(log2 n) + 1
// levels. Photons are ordered on an axis by (coordinate, index in the input
// array): equal coordinates are no ambiguity, so the tree is a function of
// the input array alone, whatever the algorithm or the thread count.
// Overwrites `flags` with the split axis (0, 1 or 2; every other bit zero);
// all other fields are kept, photons are only permuted. Throws
// std::invalid_argument if a position is not finite or there are more than
// INT_MAX photons (device indices are int).
//
// Above 2^15 photons the build selects each node's median without sorting:
// a histogram of the subtree's coordinates in equal bins of its bounds finds
// the bin that holds the median, one pass moves the photons of lower bins,
// of that bin and of higher bins to three ranges (keeping the bounds of the
// lower and upper ones for the children), and the median is placed within
// its bin's few photons. 16-byte keys in two arrays, two reads and one write
// of each key per level; large nodes count and move in parallel blocks, large
// subtrees are built in parallel with TBB. A subtree of at most 2^15 photons
// (about L2's size) sorts its keys once on each axis (radix sorts, by index
// and then stably by coordinate); each of its nodes then reads its median
// and its children's tight bounds from the three orders and splits the two
// other orders by one stable pass each (eight keys at a time with SSSE3,
// where the CPU has it), down to subtrees of at most 8 photons, which, like a
// median's bin of at most 32, are sorted by counting ranks (no branch, no
// nth_element). The output is the same for any thread count because the tree
// is a function of the set of photons of each subtree. Each thread that
// builds keeps about 1.1 MiB for those subtrees (thread-local, reused).
void build_photon_kdtree(std::vector<Photon>& photons);

// The same build, keeping its scratch memory (and the caller the output's)
// from one call to the next: a render's passes build trees of about the same
// size, and fresh memory costs a page fault per 4 KiB on first touch.
class KdTreeBuilder {
 public:
  KdTreeBuilder();
  ~KdTreeBuilder();
  // `tree` becomes the tree of `photons` (resized; its storage reused).
  void build(const std::vector<Photon>& photons, std::vector<Photon>& tree);
  // out[0, n) becomes the tree of photons[0, n), each tag ANDed with
  // `tag_mask` (a photon map's records in canonical order still carry their
  // event numbers there, photon_order.h).
  void build(const Photon* photons, long long n, Photon* out, int tag_mask);
  // Scratch held now, and per photon of capacity (about 100 bytes).
  long long scratch_bytes() const;
  static long long bytes_per_photon();

 private:
  struct Scratch;
  std::unique_ptr<Scratch> s_;
};

// The same tree by the definition: nth_element on (coordinate, index) for
// each subtree, after a scan of its bounds: the build before the ranked one,
// with equal coordinates then left to nth_element. Kept as the reference for
// tests and bench/bench_photons.cpp.
void build_photon_kdtree_reference(std::vector<Photon>& photons);

// Tests: with `on`, builds take the portable code only (the presorted
// orders split one key at a time, not eight by SSSE3), so that a machine with
// SSSE3 checks both against the reference. Not for use while a build runs.
void kdtree_build_portable_only(bool on);

// Number of nodes in the left subtree of a left-balanced tree of n nodes
// (exposed for tests).
long long kdtree_left_size(long long n);

}  // namespace quasar
