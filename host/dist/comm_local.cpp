// The default build's Comm: one process, rank 0 of 1; reductions copy.
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

#include "dist/comm.h"

namespace quasar {

// A build without MPI started by mpirun would run K independent copies of
// the whole render, all writing the same files: refuse, and say what to do.
// (Open MPI sets OMPI_COMM_WORLD_SIZE, MPICH and Slurm's PMI set PMI_SIZE.)
void Comm::init(int*, char***) {
  for (const char* var : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    const char* v = std::getenv(var);
    if (v && std::atoi(v) > 1) {
      std::fprintf(stderr,
                   "error: started as one of %s MPI processes (%s), but this quasar was built without MPI: "
                   "build it with cmake -DQUASAR_MPI=ON (docs/distributed.md)\n",
                   v, var);
      std::exit(2);
    }
  }
}
void Comm::finalize() {}
int Comm::rank() { return 0; }
int Comm::size() { return 1; }
int Comm::local_rank() { return 0; }
bool Comm::mpi_build() { return false; }

std::string Comm::node_name() {
  char buf[256] = {0};
  if (gethostname(buf, sizeof buf - 1) != 0) return "localhost";
  return buf;
}

void Comm::reduce_sum(const double* send, double* recv, size_t n) { std::copy(send, send + n, recv); }
void Comm::reduce_sum(const long long* send, long long* recv, size_t n) { std::copy(send, send + n, recv); }
void Comm::reduce_max(const long long* send, long long* recv, size_t n) { std::copy(send, send + n, recv); }
void Comm::broadcast(long long*, size_t) {}
std::vector<std::string> Comm::all_gather(const std::string& mine) { return {mine}; }
void Comm::barrier() {}
void Comm::send_control(Control) {}
Control Comm::poll_control() { return Control::None; }
Control Comm::wait_control() { throw std::logic_error("Comm::wait_control: no other rank in a single-process run"); }

void Comm::abort(const std::string& why, int code) {
  std::fprintf(stderr, "error: %s\n", why.c_str());
  std::exit(code);
}

}  // namespace quasar
