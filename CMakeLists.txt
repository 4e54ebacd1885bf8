cmake_minimum_required(VERSION 3.25)
project(tdes VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

# ccache, when installed, shares object files between build directories and rebuilds
find_program(TDES_CCACHE ccache)
if(TDES_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${TDES_CCACHE})
endif()

option(TDES_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TDES_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TDES_WERROR "Treat warnings as errors" OFF)
option(TDES_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(TDES_WITH_MPI "Build tdes-refine with OpenMPI for multi-process ES" ON)
option(TDES_NATIVE "Compile for the build machine's CPU (-march=native)" ON)
option(TDES_FUZZ "Build the libFuzzer targets of tests/fuzz (clang; scripts/fuzz.sh)" OFF)

# every object is instrumented for libFuzzer's coverage and the sanitizers; tests/fuzz links the
# fuzzer's main
if(TDES_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "TDES_FUZZ needs clang (CXX=clang++)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -g)
  add_link_options(-fsanitize=address,undefined)
endif()

# Eigen's GEMM kernels get AVX2/AVX-512 and FMA instead of SSE2: the PPO update runs about 2x
# faster (docs/benchmarks.md). Floating-point results then depend on the instruction set, so a
# checkpoint resumes bit-exactly only on a binary built for the same CPU (tdes-train's resume
# detects a mismatch and stops).
if(TDES_NATIVE)
  add_compile_options(-march=native)
endif()

# dependencies come only from Debian packages; mujoco is pinned to the 2.2 API
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(mujoco 2.2.2 REQUIRED)
if(NOT mujoco_VERSION VERSION_EQUAL 2.2.2)
  message(FATAL_ERROR "tdes targets the MuJoCo 2.2.2 API, found ${mujoco_VERSION}")
endif()
find_package(yaml-cpp REQUIRED)
find_package(CLI11 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenMP REQUIRED)

include(cmake/Warnings.cmake)

# the source revision is baked into checkpoints and reports: one generated file holds it, rewritten
# before every build when `git describe --dirty` changed, so a new commit recompiles only that file
set(TDES_REVISION_SOURCE ${CMAKE_BINARY_DIR}/generated/source_revision.cc)
set(TDES_REVISION_ARGS -DSRC=${CMAKE_SOURCE_DIR} -DOUT=${TDES_REVISION_SOURCE}
    -P ${CMAKE_SOURCE_DIR}/cmake/SourceRevision.cmake)
execute_process(COMMAND ${CMAKE_COMMAND} ${TDES_REVISION_ARGS})
add_custom_target(tdes_source_revision COMMAND ${CMAKE_COMMAND} ${TDES_REVISION_ARGS}
                  BYPRODUCTS ${TDES_REVISION_SOURCE} VERBATIM)

file(GLOB_RECURSE TDES_LIB_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/tdes/*.cc)
list(FILTER TDES_LIB_SOURCES EXCLUDE REGEX "/lib/tdes/viz/")
add_library(tdes STATIC ${TDES_LIB_SOURCES} ${TDES_REVISION_SOURCE})
add_library(tdes::tdes ALIAS tdes)
add_dependencies(tdes tdes_source_revision)
target_include_directories(tdes PUBLIC ${CMAKE_SOURCE_DIR}/lib)
# Eigen never forks its own OpenMP team: its GEMM costs more in fork/join than it gains at these
# sizes and its idle workers spin on the cores the envs need; tdes parallelizes over envs,
# candidates and loss chunks itself
target_compile_definitions(tdes PUBLIC
  TDES_ASSET_DIR="${CMAKE_SOURCE_DIR}/assets" EIGEN_DONT_PARALLELIZE)
target_link_libraries(tdes PUBLIC
  Eigen3::Eigen mujoco::mujoco yaml-cpp spdlog::spdlog nlohmann_json::nlohmann_json
  CLI11::CLI11 OpenMP::OpenMP_CXX)
tdes_set_warnings(tdes)
if(TDES_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  target_compile_definitions(tdes PUBLIC TDES_WITH_MPI)
  target_link_libraries(tdes PUBLIC MPI::MPI_CXX)
endif()

# rendering (headless EGL + MuJoCo's renderer, PNG and MP4 output) is its own library: only
# tdes-eval and the tests link it, so training and refinement can never render
find_package(OpenGL REQUIRED COMPONENTS EGL)
find_package(ZLIB REQUIRED)
file(GLOB TDES_VIZ_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/lib/tdes/viz/*.cc)
add_library(tdes_viz STATIC ${TDES_VIZ_SOURCES})
add_library(tdes::viz ALIAS tdes_viz)
target_link_libraries(tdes_viz PUBLIC tdes::tdes PRIVATE OpenGL::EGL ZLIB::ZLIB)
tdes_set_warnings(tdes_viz)

# thin apps: one folder each, one main.cc
file(GLOB TDES_APP_DIRS LIST_DIRECTORIES true ${CMAKE_SOURCE_DIR}/apps/*)
foreach(app_dir ${TDES_APP_DIRS})
  if(EXISTS ${app_dir}/main.cc)
    get_filename_component(app ${app_dir} NAME)
    add_executable(${app} ${app_dir}/main.cc)
    target_link_libraries(${app} PRIVATE tdes::tdes)
    tdes_set_warnings(${app})
  endif()
endforeach()
target_link_libraries(tdes-eval PRIVATE tdes::viz)

if(TDES_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TDES_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(TDES_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
