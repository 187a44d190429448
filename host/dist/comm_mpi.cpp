// Comm over MPI (Open MPI from Debian; any MPI-3 implementation works): the
// world communicator, a node-local split for device choice, and one tag for
// rank 0's control messages.
#include <mpi.h>

#include <algorithm>
#include <climits>
#include <cstdio>
#include <deque>
#include <stdexcept>

#include "dist/comm.h"

namespace quasar {
namespace {

constexpr int kControlTag = 17;
// MPI counts are int: large buffers go in chunks.
constexpr size_t kChunk = size_t(1) << 26;

struct State {
  bool initialised_here = false;
  int rank = 0, size = 1, local_rank = 0;
  // Non-blocking control sends stay alive until they complete.
  std::deque<int> control_values;
  std::vector<MPI_Request> control_requests;
};
State& state() {
  static State s;
  return s;
}

void check(int rc, const char* what) {
  if (rc == MPI_SUCCESS) return;
  char msg[MPI_MAX_ERROR_STRING];
  int len = 0;
  MPI_Error_string(rc, msg, &len);
  throw std::runtime_error(std::string("MPI ") + what + " failed: " + std::string(msg, len));
}

template <typename T>
void reduce(const T* send, T* recv, size_t n, MPI_Datatype type, MPI_Op op) {
  for (size_t off = 0; off < n; off += kChunk) {
    const int count = (int)std::min(kChunk, n - off);
    check(MPI_Reduce(send + off, state().rank == 0 ? recv + off : nullptr, count, type, op, 0, MPI_COMM_WORLD),
          "MPI_Reduce");
  }
}

}  // namespace

void Comm::init(int* argc, char*** argv) {
  int done = 0;
  MPI_Initialized(&done);
  if (!done) {
    check(MPI_Init(argc, argv), "MPI_Init");
    state().initialised_here = true;
  }
  // Errors come back as codes (check() turns them into exceptions) instead
  // of MPI's default of aborting without a word from us.
  MPI_Comm_set_errhandler(MPI_COMM_WORLD, MPI_ERRORS_RETURN);
  MPI_Comm_rank(MPI_COMM_WORLD, &state().rank);
  MPI_Comm_size(MPI_COMM_WORLD, &state().size);
  MPI_Comm node;
  check(MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, state().rank, MPI_INFO_NULL, &node),
        "MPI_Comm_split_type");
  MPI_Comm_rank(node, &state().local_rank);
  MPI_Comm_free(&node);
}

void Comm::finalize() {
  State& s = state();
  if (!s.initialised_here) return;
  int finalized = 0;
  MPI_Finalized(&finalized);
  if (finalized) return;
  if (!s.control_requests.empty())
    MPI_Waitall((int)s.control_requests.size(), s.control_requests.data(), MPI_STATUSES_IGNORE);
  MPI_Finalize();
}

int Comm::rank() { return state().rank; }
int Comm::size() { return state().size; }
int Comm::local_rank() { return state().local_rank; }
bool Comm::mpi_build() { return true; }

std::string Comm::node_name() {
  char name[MPI_MAX_PROCESSOR_NAME];
  int len = 0;
  if (MPI_Get_processor_name(name, &len) != MPI_SUCCESS) return "unknown";
  return std::string(name, len);
}

void Comm::reduce_sum(const double* send, double* recv, size_t n) { reduce(send, recv, n, MPI_DOUBLE, MPI_SUM); }
void Comm::reduce_sum(const long long* send, long long* recv, size_t n) {
  reduce(send, recv, n, MPI_LONG_LONG, MPI_SUM);
}
void Comm::reduce_max(const long long* send, long long* recv, size_t n) {
  reduce(send, recv, n, MPI_LONG_LONG, MPI_MAX);
}

void Comm::broadcast(long long* data, size_t n) {
  check(MPI_Bcast(data, (int)n, MPI_LONG_LONG, 0, MPI_COMM_WORLD), "MPI_Bcast");
}

std::vector<std::string> Comm::all_gather(const std::string& mine) {
  const int size = state().size;
  int len = (int)mine.size();
  std::vector<int> lens(size), offs(size, 0);
  check(MPI_Allgather(&len, 1, MPI_INT, lens.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  long long total = 0;
  for (int r = 0; r < size; ++r) {
    offs[r] = (int)total;
    total += lens[r];
  }
  if (total > INT_MAX) throw std::runtime_error("Comm::all_gather: messages too long");
  std::string all((size_t)total, '\0');
  check(MPI_Allgatherv(mine.data(), len, MPI_CHAR, all.data(), lens.data(), offs.data(), MPI_CHAR, MPI_COMM_WORLD),
        "MPI_Allgatherv");
  std::vector<std::string> out(size);
  for (int r = 0; r < size; ++r) out[r] = all.substr(offs[r], lens[r]);
  return out;
}

void Comm::barrier() { check(MPI_Barrier(MPI_COMM_WORLD), "MPI_Barrier"); }

void Comm::send_control(Control c) {
  State& s = state();
  for (int r = 1; r < s.size; ++r) {
    s.control_values.push_back((int)c);
    s.control_requests.emplace_back();
    check(MPI_Isend(&s.control_values.back(), 1, MPI_INT, r, kControlTag, MPI_COMM_WORLD,
                    &s.control_requests.back()),
          "MPI_Isend");
  }
}

Control Comm::poll_control() {
  int flag = 0;
  MPI_Status st;
  check(MPI_Iprobe(0, kControlTag, MPI_COMM_WORLD, &flag, &st), "MPI_Iprobe");
  if (!flag) return Control::None;
  return wait_control();
}

Control Comm::wait_control() {
  int v = 0;
  check(MPI_Recv(&v, 1, MPI_INT, 0, kControlTag, MPI_COMM_WORLD, MPI_STATUS_IGNORE), "MPI_Recv");
  return (Control)v;
}

void Comm::abort(const std::string& why, int code) {
  std::fprintf(stderr, "error: rank %d of %d (%s): %s\n", rank(), size(), node_name().c_str(), why.c_str());
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, code);
  std::exit(code);  // MPI_Abort does not return; this keeps [[noreturn]] honest
}

}  // namespace quasar
