#include "render/film_reduce.h"

#include <chrono>

#include "dist/comm.h"

namespace quasar {

Film reduce_film(const Film& local, ReduceStats* stats, const std::vector<double>* extra,
                 std::vector<double>* extra_sum) {
  using clock = std::chrono::steady_clock;
  auto t0 = clock::now();
  // Waiting for the slowest rank is timed apart from the reduction proper,
  // so that the benchmark reports what the reduction itself costs per MB.
  Comm::barrier();
  auto t1 = clock::now();
  Film out;
  if (Comm::root()) out = Film(local.width, local.height);
  Comm::reduce_sum(local.sum.data(), Comm::root() ? out.sum.data() : nullptr, local.sum.size());
  const long long counts[4] = {local.samples, local.passes, local.bad_samples, local.safety_paths};
  long long sums[4] = {0, 0, 0, 0};
  Comm::reduce_sum(counts, sums, 4);
  long long next = 0;
  Comm::reduce_max(&local.next_pass, &next, 1);
  size_t extra_n = extra ? extra->size() : 0;
  if (extra_n > 0) {
    if (Comm::root()) extra_sum->assign(extra_n, 0.0);
    Comm::reduce_sum(extra->data(), Comm::root() ? extra_sum->data() : nullptr, extra_n);
  }
  auto t2 = clock::now();
  if (Comm::root()) {
    out.samples = sums[0];
    out.passes = sums[1];
    out.bad_samples = sums[2];
    out.safety_paths = sums[3];
    out.next_pass = next;
  }
  if (stats) {
    stats->reductions += 1;
    stats->bytes = (double)(local.sum.size() + extra_n) * sizeof(double) + 5 * sizeof(long long);
    stats->wait_seconds += std::chrono::duration<double>(t1 - t0).count();
    stats->reduce_seconds += std::chrono::duration<double>(t2 - t1).count();
  }
  return out;
}

}  // namespace quasar
