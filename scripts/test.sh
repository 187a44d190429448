#!/usr/bin/env bash
# Installs what is missing, builds everything, and runs every test through CTest,
# the `mpirun -np 2` tests of build/quasar-mpi included (docs/distributed.md).
# Extra arguments go to ctest (e.g. -L cpu, -R Layout); QUASAR_SKIP_MPI=1
# leaves the mpirun tests out.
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
# Features compiled into every program besides each scene's own
# (--features-always, docs/performance.md "Fewer programs"): the cheap bits,
# whose code adds under a second to a cold build and nothing measurable to a
# render, so that the render tests' ~40 scenes share about half as many
# programs. Features.AlwaysCompiledFeaturesKeepTheImage checks that the images
# are those of the specialised programs, bit for bit; the Features.* tests
# build the specialised programs themselves. QUASAR_FEATURES_ALWAYS= (empty)
# tests with every program specialised.
export QUASAR_FEATURES_ALWAYS="${QUASAR_FEATURES_ALWAYS-checker|texture|lobe|mirror|dielectric|point|directional|spot}"
# PoCL's two drivers, which CheckDevicesCommand.RunsEveryCheckAndPasses
# compares with each other (POCL_DEVICES="basic pthread"): listed for the log.
POCL_DEVICES="basic pthread" build/quasar devices || true
# Tests run two at a time (QUASAR_TEST_JOBS): most of a render test's time
# on PoCL is the single-threaded kernel build (about 100 distinct programs,
# 5-20 s each cold), which a second test overlaps; no test's result depends
# on time (statistical tests fix their samples, not their seconds).
# The mpirun tests (label mpi) run build/quasar-mpi, which the same build
# makes from the same objects; QUASAR_SKIP_MPI=1 leaves them out.
SKIP=()
if [ "${QUASAR_SKIP_MPI:-0}" = 1 ]; then
  SKIP=(-LE mpi)
elif [ ! -x build/quasar-mpi ]; then
  echo "error: build/quasar-mpi was not built (CMake found no Open MPI; scripts/setup.sh installs it):" \
       "the mpirun tests cannot run (QUASAR_SKIP_MPI=1 leaves them out)" >&2
  exit 1
fi
# A fresh build has no CTest cost data, and ctest would start the tests in
# file order: the longest, started last, would run alone. tests/data/ctest_cost.txt
# holds the costs ctest recorded in a fresh clone (2026-12-23, bcbc7f6), so the long tests start first.
mkdir -p build/Testing/Temporary
[ -e build/Testing/Temporary/CTestCostData.txt ] || cp tests/data/ctest_cost.txt build/Testing/Temporary/CTestCostData.txt
cd build
exec ctest --output-on-failure --timeout 900 -j"${QUASAR_TEST_JOBS:-2}" "${SKIP[@]}" "$@"
