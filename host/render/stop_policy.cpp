#include "render/stop_policy.h"

#include <algorithm>
#include <stdexcept>

#include "dist/comm.h"
#include "render/renderer.h"

namespace quasar {

void check_stop_options(const RenderOptions& o) {
  if (Comm::distributed() && o.target_error > 0)
    throw std::runtime_error("--target-error is not supported under mpirun yet (each rank sees only its own passes "
                             "between reductions); give --time or --spp");
}

StopPolicy::StopPolicy(const RenderOptions& o, long long start_samples)
    : time_s_(o.time_s), target_error_(o.target_error) {
  if (o.spp > 0) {
    // The passes left, dealt round-robin: rank k takes the k-th, k+K-th, ...
    const int ranks = Comm::size(), rank = Comm::rank();
    const long long total = std::max<long long>(0, (o.spp - start_samples + o.spp_per_pass - 1) / o.spp_per_pass);
    passes_ = total > rank ? (total - rank + ranks - 1) / ranks : 0;
  }
}

bool StopPolicy::stop_before(long long k, double t, const std::function<void()>& reduce) {
  if (Comm::distributed() && !Comm::root()) {
    for (Control c; (c = Comm::poll_control()) != Control::None;) {
      if (c == Control::Reduce) reduce();
      if (c == Control::Finish) finish_ = true;
    }
  }
  if (passes_ >= 0) {
    if (k >= passes_) return true;
  } else {
    if (Comm::root() && time_s_ > 0 && (t >= time_s_ || (last_pass_ > 0 && t + 0.5 * last_pass_ >= time_s_)))
      return true;
    if (finish_) return true;
  }
  if (reached_target_) return true;
  return g_interrupt_signal.load() != 0;
}

void StopPolicy::after_pass(double pass_seconds, long long film_passes, double noise_rel_mse) {
  last_pass_ = pass_seconds;
  if (target_error_ > 0)
    reached_target_ = noise_rel_mse >= 0 && film_passes >= kTargetErrorMinPasses && noise_rel_mse <= target_error_;
}

bool StopPolicy::expects_pass_after(long long k, double t) const {
  if (reached_target_ || g_interrupt_signal.load() != 0) return false;
  if (passes_ >= 0) return k + 1 < passes_;
  if (Comm::root() && time_s_ > 0) return last_pass_ > 0 && t + 1.5 * last_pass_ < time_s_;
  return true;
}

double StopPolicy::eta(long long k, double t) const {
  return passes_ >= 0 ? t / (double)(k + 1) * (double)(passes_ - k - 1) : std::max(0.0, time_s_ - t);
}

void StopPolicy::finish(const std::function<void()>& reduce) {
  if (!Comm::distributed()) return;
  if (Comm::root()) Comm::send_control(Control::Finish);
  while (!Comm::root() && !finish_) {
    Control c = Comm::wait_control();
    if (c == Control::Reduce) reduce();
    if (c == Control::Finish) finish_ = true;
  }
}

}  // namespace quasar
