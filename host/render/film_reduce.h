// The reduction of a distributed render: every rank's film (double sums and
// counts) summed into rank 0's (docs/distributed.md, "Reduction").
#pragma once
#include <vector>

#include "render/film.h"

namespace quasar {

struct ReduceStats {
  long long reductions = 0;
  double bytes = 0.0;          // per reduction, per rank
  double wait_seconds = 0.0;   // in the barrier before each reduction (ranks finishing their pass)
  double reduce_seconds = 0.0; // in the reductions themselves
};

// Collective. On rank 0: the sum of every rank's `local` (sums, samples,
// passes, bad samples; next_pass the largest); elsewhere an empty Film.
// `extra` (optional, same length on every rank) is summed into `extra_sum`
// on rank 0 in the same reduction (the illuminance maps' sums).
Film reduce_film(const Film& local, ReduceStats* stats, const std::vector<double>* extra = nullptr,
                 std::vector<double>* extra_sum = nullptr);

}  // namespace quasar
