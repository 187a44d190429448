// The canonical photon order (host/photon/photon_order.h): CanonicalOrder's
// permutation equals the definition (canonical_photon_order, a sort of the
// records) for records in any deposit order, a path's deposits by event
// number whatever order they arrived in; group_by_tag keeps that order within
// each tag; the kd-tree built from the gathered records is node for node
// the tree of the sorted records. Seeds are fixed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <random>
#include <stdexcept>
#include <vector>

#include "photon/kdtree_build.h"
#include "photon/photon_order.h"

namespace quasar {
namespace {

// Records as photon_trace.cl writes them for `paths` paths: 0 to 5 deposits
// a path (event numbers increasing, some skipped), tags 0..2, positions on a
// few planes (ties on every axis), then shuffled as the atomic counter would.
std::vector<Photon> deposits(int paths, unsigned seed) {
  std::mt19937 rng(seed);
  std::vector<Photon> out;
  for (int path = 0; path < paths; ++path) {
    int events = (int)(rng() % 6), ev = (int)(rng() % 2);
    for (int k = 0; k < events; ++k, ev += 1 + (int)(rng() % 2)) {
      Photon p{};
      p.pos[0] = (float)(rng() % 16) / 16.0f;
      p.pos[1] = (rng() % 3) ? 0.0f : (float)(rng() % 64) / 64.0f;
      p.pos[2] = (float)(rng() % 8);
      p.tag = (int)(rng() % 3) | (ev << PHOTON_EVENT_SHIFT);
      p.power[0] = (float)out.size();
      p.flags = path;
      p.nrm = (int)rng();
      out.push_back(p);
    }
  }
  std::shuffle(out.begin(), out.end(), rng);
  return out;
}

TEST(CanonicalOrder, PermutationMatchesTheSortedRecords) {
  CanonicalOrder order;
  for (int paths : {1, 7, 1000, 70000}) {
    const std::vector<Photon> ph = deposits(paths, 11u + (unsigned)paths);
    std::vector<Photon> want = ph;
    canonical_photon_order(want);
    order.compute(ph, paths);
    std::vector<Photon> got;
    order.gather(ph, got);
    ASSERT_EQ(got.size(), ph.size());
    long long differ = 0;
    for (size_t r = 0; r < ph.size(); ++r) {
      Photon p = got[r];
      EXPECT_EQ(std::memcmp(&p, &ph[order.order()[r]], sizeof(Photon)), 0) << "gather, record " << r;
      p.tag &= PHOTON_TAG_MASK;
      p.flags = 0;
      differ += std::memcmp(&p, &want[r], sizeof(Photon)) != 0;
    }
    EXPECT_EQ(differ, 0) << "of " << ph.size() << " records (" << paths << " paths) out of canonical order";
  }
}

TEST(CanonicalOrder, TreeOfTheGatheredRecordsIsTheTreeOfTheSortedRecords) {
  const int paths = 60000;
  const std::vector<Photon> ph = deposits(paths, 5u);
  CanonicalOrder order;
  order.compute(ph, paths);
  KdTreeBuilder builder;
  for (int bdd = 0; bdd < 2; ++bdd) {
    // As photon_map.cpp did before: sort the records, then one tree, or one
    // per tag after a stable grouping.
    std::vector<Photon> sorted = ph;
    canonical_photon_order(sorted);
    std::vector<Photon> want((size_t)ph.size()), got((size_t)ph.size()), gathered;
    if (bdd == 0) {
      builder.build(sorted, want);
      order.gather(ph, gathered);
      builder.build(gathered.data(), (long long)ph.size(), got.data(), PHOTON_TAG_MASK);
    } else {
      std::stable_sort(sorted.begin(), sorted.end(), [](const Photon& a, const Photon& b) { return a.tag < b.tag; });
      order.group_by_tag(ph);
      order.gather(ph, gathered);
      for (int t = 0; t < 3; ++t) {
        std::vector<Photon> component, tree;
        for (const Photon& p : sorted)
          if (p.tag == t) component.push_back(p);
        ASSERT_EQ((long long)component.size(), order.tag_start(t + 1) - order.tag_start(t)) << "tag " << t;
        builder.build(component, tree);
        std::copy(tree.begin(), tree.end(), want.begin() + order.tag_start(t));
        builder.build(gathered.data() + order.tag_start(t), (long long)component.size(), got.data() + order.tag_start(t),
                      PHOTON_TAG_MASK);
      }
    }
    long long differ = 0;
    for (size_t i = 0; i < ph.size(); ++i) differ += std::memcmp(&got[i], &want[i], sizeof(Photon)) != 0;
    EXPECT_EQ(differ, 0) << "nodes of " << ph.size() << " differing, BDD " << bdd;
  }
}

TEST(CanonicalOrder, RefusesAPathIndexOutOfRange) {
  std::vector<Photon> ph = deposits(10, 3u);
  ASSERT_FALSE(ph.empty());
  CanonicalOrder order;
  EXPECT_THROW(order.compute(ph, 5), std::invalid_argument);
}

}  // namespace
}  // namespace quasar
