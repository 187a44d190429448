#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test through CTest:
# the default build (build/, no MPI) and the MPI build (build-mpi/, its
# `mpirun -np 2` tests, docs/distributed.md). Extra arguments go to the first
# ctest (e.g. -L cpu, -R Layout); QUASAR_SKIP_MPI=1 leaves the MPI build out.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
scripts/build.sh
# A private program cache, so that the tests also exercise cold builds and
# never read binaries from an earlier checkout.
export QUASAR_CACHE_DIR="${QUASAR_CACHE_DIR:-$PWD/build/program-cache}"
# PoCL's two drivers, which CheckDevicesCommand.RunsEveryCheckAndPasses
# compares with each other (POCL_DEVICES="basic pthread"): listed for the log.
POCL_DEVICES="basic pthread" build/quasar devices || true
rc=0
(cd build && ctest --output-on-failure --timeout 900 "$@") || rc=$?
if [ "${QUASAR_SKIP_MPI:-0}" != 1 ]; then
  JOBS="${QUASAR_JOBS:-$(nproc)}"
  cmake -S . -B build-mpi -DCMAKE_BUILD_TYPE=Release -DQUASAR_MPI=ON >/dev/null
  cmake --build build-mpi -j"$JOBS" --target quasar test_mpi
  (cd build-mpi && ctest --output-on-failure --timeout 900 -L mpi) || rc=$?
fi
exit $rc
