cmake_minimum_required(VERSION 3.18)
project(quasar VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(QUASAR_FUZZ "Build the libFuzzer targets (needs clang)" OFF)
# Distributed rendering over MPI (docs/distributed.md). Off by default: then
# `quasar` is the single-process program and, where Open MPI is installed,
# `quasar-mpi` the MPI one (QUASAR_MPI_BINARY below).
option(QUASAR_MPI "Build quasar with MPI (Open MPI) for mpirun -np K quasar render" OFF)

find_package(OpenCL REQUIRED)
find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 CONFIG QUIET)
find_package(tinyobjloader CONFIG REQUIRED)
find_package(assimp CONFIG REQUIRED)  # PLY meshes (host/scene/mesh_io.cpp)
find_package(pugixml REQUIRED)  # Mitsuba XML import (host/scene/import_mitsuba.cpp)
find_package(GTest REQUIRED)
find_package(Threads REQUIRED)
find_package(OpenImageIO CONFIG REQUIRED)
# Debian 12's OpenImageIO config lists a missing opencv4 include folder, which
# makes CMake's generate step fail (../shared/notes/platform.md): drop it.
foreach(tgt OpenImageIO::OpenImageIO OpenImageIO::OpenImageIO_Util)
  if(TARGET ${tgt})
    get_target_property(dirs ${tgt} INTERFACE_INCLUDE_DIRECTORIES)
    if(dirs)
      list(FILTER dirs EXCLUDE REGEX "opencv")
      set_target_properties(${tgt} PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${dirs}")
    endif()
  endif()
endforeach()
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
# glTF import (host/scene/import_gltf.cpp compiles tinygltf's implementation
# itself, without stb_image: Debian's libtinygltf.so did not read files
# through the header's inline constructor here: "FS callback not set").
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)

# ---- Kernel sources embedded at build time ---------------------------------
# Every .cl and shared header, plus the Random123 headers the kernels include,
# becomes a string in the binary (host/cl/kernel_sources.cpp looks them up);
# QUASAR_KERNEL_DIR=<path to kernels/> loads them from disk instead.
file(GLOB_RECURSE QUASAR_KERNEL_FILES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/kernels/*.cl ${CMAKE_SOURCE_DIR}/kernels/*.h)
file(GLOB_RECURSE R123_FILES ${RANDOM123_INCLUDE_DIR}/Random123/*.h)
set(EMBED_OUT ${CMAKE_BINARY_DIR}/generated/embedded_kernels.cpp)
add_custom_command(
  OUTPUT ${EMBED_OUT}
  COMMAND ${CMAKE_COMMAND} -DOUT=${EMBED_OUT} -DKERNEL_ROOT=${CMAKE_SOURCE_DIR}/kernels
          -DR123_ROOT=${RANDOM123_INCLUDE_DIR} -P ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  DEPENDS ${QUASAR_KERNEL_FILES} ${CMAKE_SOURCE_DIR}/cmake/embed_kernels.cmake
  COMMENT "Embedding kernel sources")

file(GLOB_RECURSE QUASAR_HOST_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/*.cpp)
list(FILTER QUASAR_HOST_SOURCES EXCLUDE REGEX "host/cli/main\\.cpp$")
# The Comm implementations (host/dist/comm.h) are not in the core: each
# program links one of the two object libraries below, so that one build can
# make both the single-process quasar and the MPI one from the same objects.
list(FILTER QUASAR_HOST_SOURCES EXCLUDE REGEX "host/dist/comm_(local|mpi)\\.cpp$")
add_library(quasar_core STATIC ${QUASAR_HOST_SOURCES} ${EMBED_OUT})
target_include_directories(quasar_core PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/host
                           ${RANDOM123_INCLUDE_DIR} ${NANOFLANN_INCLUDE_DIR} ${TINYGLTF_INCLUDE_DIR})
target_compile_definitions(quasar_core PUBLIC
  CL_TARGET_OPENCL_VERSION=120 CL_HPP_TARGET_OPENCL_VERSION=120 CL_HPP_MINIMUM_OPENCL_VERSION=120 CL_HPP_ENABLE_EXCEPTIONS
  QUASAR_VERSION="${PROJECT_VERSION}" QUASAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_compile_options(quasar_core PRIVATE -Wall -Wextra -Wno-unused-parameter -Wno-unused-function)
option(QUASAR_PCH "Precompile the standard, JSON and OpenCL headers for the core (faster clean builds)" ON)
if(QUASAR_PCH)
  target_precompile_headers(quasar_core PRIVATE <algorithm> <cmath> <cstdio> <cstdlib> <cstring> <functional> <map>
    <memory> <sstream> <fstream> <stdexcept> <string> <vector> <nlohmann/json.hpp> <CL/opencl.hpp>)
endif()
target_link_libraries(quasar_core PUBLIC OpenCL::OpenCL embree TBB::tbb OpenSSL::Crypto
  nlohmann_json::nlohmann_json tinyobjloader::tinyobjloader assimp::assimp pugixml::pugixml OpenImageIO::OpenImageIO Threads::Threads)

add_library(quasar_comm_local OBJECT host/dist/comm_local.cpp)
target_include_directories(quasar_comm_local PRIVATE ${CMAKE_SOURCE_DIR}/host)
# With -DQUASAR_MPI=ON `quasar` itself is the MPI program (docs/distributed.md).
# Without it, a machine that has Open MPI also gets `quasar-mpi` beside
# `quasar` (QUASAR_MPI_BINARY, on by default), built from the same core
# objects: scripts/test.sh runs the mpirun tests against it with no second
# build directory.
option(QUASAR_MPI_BINARY "Also build quasar-mpi when Open MPI is installed" ON)
if(QUASAR_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
elseif(QUASAR_MPI_BINARY)
  find_package(MPI QUIET COMPONENTS CXX)
endif()
if(MPI_CXX_FOUND)
  add_library(quasar_comm_mpi OBJECT host/dist/comm_mpi.cpp)
  target_include_directories(quasar_comm_mpi PRIVATE ${CMAKE_SOURCE_DIR}/host)
  target_link_libraries(quasar_comm_mpi PUBLIC MPI::MPI_CXX)
endif()
if(QUASAR_MPI)
  set(QUASAR_COMM quasar_comm_mpi)
else()
  set(QUASAR_COMM quasar_comm_local)
endif()

add_executable(quasar host/cli/main.cpp)
target_link_libraries(quasar PRIVATE quasar_core ${QUASAR_COMM})
set_target_properties(quasar PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
set(QUASAR_MPI_PROGRAM "")
if(QUASAR_MPI)
  set(QUASAR_MPI_PROGRAM quasar)
elseif(MPI_CXX_FOUND)
  add_executable(quasar-mpi host/cli/main.cpp)
  target_link_libraries(quasar-mpi PRIVATE quasar_core quasar_comm_mpi)
  set_target_properties(quasar-mpi PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  set(QUASAR_MPI_PROGRAM quasar-mpi)
endif()

# ---- Tests, by layer (style.md pattern 7) -----------------------------------
enable_testing()
option(QUASAR_UNITY_TESTS "Compile the test files in batches (faster clean builds)" ON)
include(GoogleTest)
set(TEST_LAYERS cpu device render)
if(QUASAR_MPI_PROGRAM)
  list(APPEND TEST_LAYERS mpi)  # tests/mpi: mpirun -np 2 runs of this build's MPI program
endif()
# Files whose file-local helpers share names with another test file's: compiled alone.
set_source_files_properties(${CMAKE_SOURCE_DIR}/tests/cpu/test_bvh_stack.cpp ${CMAKE_SOURCE_DIR}/tests/cpu/test_rough_dielectric.cpp
                            ${CMAKE_SOURCE_DIR}/tests/cpu/test_scene_inputs.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
foreach(layer ${TEST_LAYERS})
  file(GLOB LAYER_TESTS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${layer}/*.cpp)
  if(LAYER_TESTS)
    add_executable(test_${layer} ${LAYER_TESTS})
    target_link_libraries(test_${layer} PRIVATE quasar_core ${QUASAR_COMM} GTest::gtest GTest::gtest_main)
    target_compile_definitions(test_${layer} PRIVATE QUASAR_BINARY_DIR="${CMAKE_BINARY_DIR}")
    # Test files compiled in batches of eight (each file alone parses gtest and
    # the host headers again): QUASAR_UNITY_TESTS, on by default.
    if(QUASAR_UNITY_TESTS)
      set_target_properties(test_${layer} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE 8)
    endif()
    if(layer STREQUAL "mpi")
      target_compile_definitions(test_${layer} PRIVATE QUASAR_MPIEXEC="${MPIEXEC_EXECUTABLE}"
                                 QUASAR_MPI_PROGRAM="$<TARGET_FILE:${QUASAR_MPI_PROGRAM}>")
      add_dependencies(test_${layer} ${QUASAR_MPI_PROGRAM} quasar)
    endif()
    gtest_discover_tests(test_${layer} PROPERTIES LABELS ${layer} DISCOVERY_TIMEOUT 120
                         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  endif()
endforeach()

# A few of the path tracer's render tests once more through the wavefront
# kernels (kernels/path_wavefront.cl; QUASAR_PT_KERNEL, host/render/render_options.h),
# as "wavefront:<test>", label render: furnaces, an environment and a spot
# light, the Cornell box and rough glass against Mitsuba, the checkpoint bit-identity. The rest need
# not run twice: PathWavefront.* checks that the wavefront image equals the
# megakernel's bit for bit (all 24 path-tracer tests through it took 1 640 s
# of test time on the loaded 2-core machine, beyond CI's budget).
# test_render's tests named in FILTER ("A.x:B.y"), once more as "PREFIX<test>" with ENV set.
function(quasar_rerun_render_tests prefix filter env)
  gtest_discover_tests(test_render TEST_PREFIX "${prefix}" TEST_FILTER "${filter}"
                       PROPERTIES LABELS render ENVIRONMENT "${env}" DISCOVERY_TIMEOUT 120
                       WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
endfunction()
quasar_rerun_render_tests("wavefront:" "PathTracer.WhiteFurnace:EnvironmentLight.WhiteFurnaceBox:SpotLight.OverLambertianPlane:MitsubaImport.CornellMatchesMitsuba:MitsubaImport.RoughDielectricBoxMatchesMitsuba:Production.CheckpointResumeIsBitIdenticalPathTracer"
                          QUASAR_PT_KERNEL=wavefront)

# Some photon-method tests once more with the photon pipeline on (photon/photon_map.h; on CPU
# devices it is off by default, QUASAR_PHOTON_PIPELINE turns it on), as "pipeline:<test>": a
# resumed standard render bit for bit, the quasi-specular split's absence, photon direct light,
# photons into a sensor sphere, the Cornell box against Mitsuba. PhotonPipeline.* (always on)
# checks that its images equal those of passes one after the other, bit for bit.
quasar_rerun_render_tests("pipeline:" "Production.CheckpointResumeIsBitIdenticalStandardMethod:QuasiSpecular.SameAsStandardWithoutSplit:StandardMethod.PhotonDirectAgreesWithNextEvent:SpotLight.PhotonsIntoSensorSphere:MitsubaImport.CornellPhotonsMatchMitsuba"
                          QUASAR_PHOTON_PIPELINE=on)

# Benchmarks are programs, not tests; scripts/bench-*.sh run them.
file(GLOB BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*.cpp)
foreach(src ${BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE quasar_core ${QUASAR_COMM})
endforeach()
include(${CMAKE_SOURCE_DIR}/cmake/fuzz.cmake)
