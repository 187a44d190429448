#include "cli/commands.h"
#include "dist/comm.h"

int main(int argc, char** argv) {
  quasar::CommSession session(&argc, &argv);  // MPI_Init/Finalize in an MPI build
  return quasar::cli_main(argc, argv);
}
