// kdtree_build.h: the photon array becomes a left-balanced implicit kd-tree.
//
// After build_photon_kdtree the photons are reordered so that node i of the
// tree is photons[i], with children 2i+1 and 2i+2 (those < size()), and each
// node splits its subtree on axis `flags & PHOTON_AXIS_MASK` at its own position: photons in
// the left subtree have coordinate <= it, those in the right subtree >= it.
// kernels/shared/kdtree.h queries this layout on the host and on devices.
#pragma once
#include <vector>

#include "kernels/shared/types.h"

namespace quasar {

// Median split of each subtree on the axis of largest extent of its bounding
// box (Jensen 2001, ch. 6, "balancing"), so the tree has floor(log2 n) + 1
// levels. Overwrites `flags` with the split axis (0, 1 or 2; every other bit
// zero); all other fields are kept, photons are only permuted. Large
// subtrees are built in parallel with TBB. Throws std::invalid_argument if a
// position is not finite or there are more than INT_MAX photons (device
// indices are int).
void build_photon_kdtree(std::vector<Photon>& photons);

// Number of nodes in the left subtree of a left-balanced tree of n nodes
// (exposed for tests).
long long kdtree_left_size(long long n);

}  // namespace quasar
