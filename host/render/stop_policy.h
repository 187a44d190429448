// stop_policy.h: when the pass loop of one `quasar render` stops
// (docs/production.md, docs/distributed.md). Budgets: --spp (each rank its
// share of the passes), --time (rank 0, which stops before a pass that would
// end past it by more than half a pass), --target-error (the noise estimate
// after at least kTargetErrorMinPasses passes; refused under mpirun), a
// signal (SIGINT / SIGTERM: the pass in flight finishes), and in a distributed
// job rank 0's control messages, which the other ranks attend between passes.
#pragma once
#include <functional>

#include "render/render_options.h"

namespace quasar {

// Passes before --target-error trusts the noise estimate (a variance from
// fewer passes is itself too noisy to stop on).
constexpr long long kTargetErrorMinPasses = 8;

// Throws, before any work, when the options ask for a stop this job cannot
// make (--target-error under mpirun).
void check_stop_options(const RenderOptions& o);

class StopPolicy {
 public:
  // `start_samples`: the whole job's samples per pixel when this run began
  // (a resumed checkpoint's); rank and size from Comm.
  StopPolicy(const RenderOptions& o, long long start_samples);

  // Before pass k (0-based, this run) at t seconds into the render. On ranks
  // other than 0 of a distributed job, first runs `reduce` for each
  // reduction rank 0 asked for.
  bool stop_before(long long k, double t, const std::function<void()>& reduce);
  // After each pass: its seconds, the passes in the film, and the noise
  // estimate (relMSE, < 0 unknown) when wants_noise().
  void after_pass(double pass_seconds, long long film_passes, double noise_rel_mse);
  bool wants_noise() const { return target_error_ > 0; }
  // Whether pass k + 1 is expected to run, asked before pass k at t (the
  // photon pipeline traces its photons during pass k): exact with --spp;
  // with --time once a pass's length is known, if the budget will still hold
  // it by stop_before's rule; with --target-error and on ranks that rank 0
  // stops, yes (at most one pass's photons are traced in vain).
  bool expects_pass_after(long long k, double t) const;
  bool reached_target() const { return reached_target_; }
  // Seconds to the spp or time budget after pass k at t.
  double eta(long long k, double t) const;
  // This rank's passes of the spp budget; -1: until the time budget.
  long long passes() const { return passes_; }
  // The end of a distributed job's loop: rank 0 tells every rank to finish;
  // the others attend the reductions rank 0 still asks for until then.
  void finish(const std::function<void()>& reduce);

 private:
  long long passes_ = -1;
  double time_s_ = 0.0, target_error_ = 0.0;
  double last_pass_ = 0.0;
  bool reached_target_ = false;
  bool finish_ = false;  // rank 0 said so (ranks other than 0)
};

}  // namespace quasar
