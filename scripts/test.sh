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
# PoCL's own kernel cache likewise: with the user's ~/.cache/pocl a second
# checkout's run reads the first one's compiled kernels and its test time says
# nothing about a fresh CI machine (docs/performance.md, "Cold builds").
export POCL_CACHE_DIR="${POCL_CACHE_DIR:-$PWD/build/pocl-cache}"
# PoCL's two drivers, which CheckDevicesCommand.RunsEveryCheckAndPasses
# compares with each other (POCL_DEVICES="basic pthread"): listed for the log.
POCL_DEVICES="basic pthread" build/quasar devices || true
rc=0
# Tests run two at a time (QUASAR_TEST_JOBS): most of a render test's time
# on PoCL is the single-threaded kernel build (about 100 distinct programs,
# 5-20 s each cold), which a second test overlaps; no test's result depends
# on time (statistical tests fix their samples, not their seconds).
JOBS="${QUASAR_JOBS:-$(nproc)}"
(cd build && ctest --output-on-failure --timeout 900 -j"${QUASAR_TEST_JOBS:-2}" "$@") || rc=$?
if [ "${QUASAR_SKIP_MPI:-0}" != 1 ]; then
  cmake -S . -B build-mpi -DCMAKE_BUILD_TYPE=Release -DQUASAR_MPI=ON >/dev/null
  cmake --build build-mpi -j"$JOBS" --target quasar test_mpi
  (cd build-mpi && ctest --output-on-failure --timeout 900 -L mpi) || rc=$?
fi
exit $rc
