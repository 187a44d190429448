# libFuzzer targets for the scene loader, the Mitsuba importer and the mesh readers (tests/fuzz/,
# docs/production.md). Included from CMakeLists.txt; does nothing unless
# QUASAR_FUZZ=ON, which needs clang (scripts/fuzz.sh configures build-fuzz):
#   CC=clang-15 CXX=clang++-15 cmake -S . -B build-fuzz -DQUASAR_FUZZ=ON
#
# The host/scene sources are compiled a second time, instrumented, into
# quasar_scene_fuzz; tinyobjloader is compiled from its header into the same
# library so that the OBJ parser is instrumented too (the system library is not).
if(NOT QUASAR_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "QUASAR_FUZZ=ON needs clang (CXX=clang++-15); got ${CMAKE_CXX_COMPILER_ID}")
endif()

set(QUASAR_FUZZ_SANITIZERS "address,undefined" CACHE STRING "sanitizers for the fuzz targets")
set(QUASAR_FUZZ_FLAGS -fsanitize=${QUASAR_FUZZ_SANITIZERS} -fno-sanitize-recover=all -fno-omit-frame-pointer -g -O1)

file(GLOB QUASAR_SCENE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/host/scene/*.cpp)
# The file checks (input_file_problem, path_is_inside) and the sRGB helpers the
# scene sources call.
list(APPEND QUASAR_SCENE_SOURCES ${CMAKE_SOURCE_DIR}/host/io/files.cpp ${CMAKE_SOURCE_DIR}/host/image/image_io.cpp)
set(TINYOBJ_IMPL ${CMAKE_BINARY_DIR}/generated/tinyobj_impl.cpp)
# file(CONFIGURE) rewrites it only when the text changes: no rebuild per configure.
file(CONFIGURE OUTPUT ${TINYOBJ_IMPL} CONTENT "#define TINYOBJLOADER_IMPLEMENTATION\n#include <tiny_obj_loader.h>\n")
add_library(quasar_scene_fuzz STATIC ${QUASAR_SCENE_SOURCES} ${TINYOBJ_IMPL})
target_include_directories(quasar_scene_fuzz PUBLIC ${CMAKE_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/host)
target_compile_options(quasar_scene_fuzz PUBLIC ${QUASAR_FUZZ_FLAGS} -fsanitize=fuzzer-no-link)
target_link_options(quasar_scene_fuzz PUBLIC -fsanitize=${QUASAR_FUZZ_SANITIZERS})
target_link_libraries(quasar_scene_fuzz PUBLIC nlohmann_json::nlohmann_json assimp::assimp pugixml::pugixml OpenImageIO::OpenImageIO)

set(QUASAR_FUZZ_CORPUS ${CMAKE_SOURCE_DIR}/tests/fuzz/corpus)
foreach(target scene obj ply mitsuba)
  add_executable(fuzz_${target} ${CMAKE_SOURCE_DIR}/tests/fuzz/fuzz_${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE quasar_scene_fuzz)
  target_compile_definitions(fuzz_${target} PRIVATE QUASAR_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${target} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
  # Smoke test: 20 s of fuzzing from the seed corpus and the regressions; new
  # inputs go to a scratch folder, never into the source tree.
  set(scratch ${CMAKE_BINARY_DIR}/fuzz-smoke/${target})
  add_test(NAME fuzz_${target}_smoke
           COMMAND ${CMAKE_COMMAND} -E env ASAN_OPTIONS=detect_leaks=1
                   sh -c "rm -rf '${scratch}' && mkdir -p '${scratch}' && exec '$<TARGET_FILE:fuzz_${target}>' -max_total_time=20 -timeout=10 -rss_limit_mb=2048 -dict='${CMAKE_SOURCE_DIR}/tests/fuzz/${target}.dict' '${scratch}' '${QUASAR_FUZZ_CORPUS}/${target}' '${CMAKE_SOURCE_DIR}/tests/data/fuzz_regressions'"
           WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties(fuzz_${target}_smoke PROPERTIES LABELS fuzz TIMEOUT 120)
endforeach()
