// The processes of one render: a single process, or the ranks of an MPI job
// (`mpirun -np K quasar render ...`, docs/distributed.md). Everything the
// render loop needs from MPI and nothing more, so that the loop is the same
// code in both builds: comm_local.cpp (the default build, one rank) and
// comm_mpi.cpp (-DQUASAR_MPI=ON, Open MPI).
//
// Collectives (reduce_*, broadcast, all_gather, barrier) must be called by
// every rank in the same order. Control messages go from rank 0 to the others
// between passes: rank 0 decides when to reduce and when to stop.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

namespace quasar {

enum class Control { None = 0, Reduce = 1, Finish = 2 };

class Comm {
 public:
  // MPI_Init / MPI_Finalize (no-ops in the default build). Finalize is safe
  // to call more than once.
  static void init(int* argc, char*** argv);
  static void finalize();

  static int rank();
  static int size();
  static int local_rank();        // rank among the processes on this node
  static std::string node_name();
  static bool root() { return rank() == 0; }
  static bool distributed() { return size() > 1; }
  static bool mpi_build();        // built with MPI (even if this run has one rank)

  // Sums `n` values of every rank into `recv` on rank 0 (`recv` is not
  // touched elsewhere; it may not alias `send`).
  static void reduce_sum(const double* send, double* recv, size_t n);
  static void reduce_sum(const long long* send, long long* recv, size_t n);
  static void reduce_max(const long long* send, long long* recv, size_t n);
  // Rank 0's `n` values to every rank.
  static void broadcast(long long* data, size_t n);
  // Every rank's string, indexed by rank, on every rank.
  static std::vector<std::string> all_gather(const std::string& mine);
  static void barrier();

  // Rank 0 only: sends `c` to every other rank (non-blocking).
  static void send_control(Control c);
  // Other ranks: the next control message from rank 0, or None if none has
  // arrived (poll) / waiting for one (wait).
  static Control poll_control();
  static Control wait_control();

  // Ends every rank of the job with `code` (MPI_Abort); in the default
  // build, std::exit. `why` is printed first.
  [[noreturn]] static void abort(const std::string& why, int code);
};

// Calls Comm::init in its constructor and Comm::finalize in its destructor.
struct CommSession {
  CommSession(int* argc, char*** argv) { Comm::init(argc, argv); }
  ~CommSession() { Comm::finalize(); }
  CommSession(const CommSession&) = delete;
  CommSession& operator=(const CommSession&) = delete;
};

}  // namespace quasar
