cmake_minimum_required(VERSION 3.22)
project(demix VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")

# Floating point: every operation rounds on its own (no fused multiply-add), so
# the SIMD and the scalar contact kernels give the same bits, and so do builds
# with and without AVX2 (core/lanes.hpp).
add_compile_options(-ffp-contract=off)
# SIMD lanes for the batched contact law, the widest the build machine runs:
# AVX-512 (8 doubles), else AVX2 (4), else SSE2's 2. Every width gives the
# same results (core/lanes.hpp); on the dense-bed benchmark AVX-512 ran the
# one-thread dense stage 15 to 20 % faster than AVX2 (Zen 5, README's speed
# section). DEMIX_AVX512=OFF or DEMIX_AVX2=OFF narrow the lanes.
option(DEMIX_AVX2 "use AVX2 if the build machine supports it" ON)
option(DEMIX_AVX512 "use AVX-512 (F, DQ, VL, BW) if the build machine supports it" ON)
include(CheckCXXSourceRuns)
if(DEMIX_AVX2 AND DEMIX_AVX512)
  set(CMAKE_REQUIRED_FLAGS "-mavx512f -mavx512dq -mavx512vl -mavx512bw")
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx512f\") && __builtin_cpu_supports(\"avx512dq\") && __builtin_cpu_supports(\"avx512vl\") && __builtin_cpu_supports(\"avx512bw\") ? 0 : 1; }" DEMIX_HAS_AVX512)
  unset(CMAKE_REQUIRED_FLAGS)
endif()
if(DEMIX_AVX2)
  set(CMAKE_REQUIRED_FLAGS -mavx2)
  check_cxx_source_runs("int main() { return __builtin_cpu_supports(\"avx2\") ? 0 : 1; }" DEMIX_HAS_AVX2)
  unset(CMAKE_REQUIRED_FLAGS)
endif()
if(DEMIX_AVX2 AND DEMIX_AVX512 AND DEMIX_HAS_AVX512)
  add_compile_options(-mavx2 -mavx512f -mavx512dq -mavx512vl -mavx512bw)
elseif(DEMIX_AVX2 AND DEMIX_HAS_AVX2)
  add_compile_options(-mavx2)
endif()
# Eigen serves only the small least-squares fits (measure/statistics.cpp);
# unvectorised, they give the same bits whatever the lanes, and Eigen's
# AVX-512 path would also want FMA, which the rule above excludes.
add_compile_definitions(EIGEN_DONT_VECTORIZE)

find_package(fmt REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(Threads REQUIRED)

file(GLOB_RECURSE DEMIX_SOURCES CONFIGURE_DEPENDS src/*.cpp)
list(FILTER DEMIX_SOURCES EXCLUDE REGEX ".*/apps/.*")
add_library(demix_core STATIC ${DEMIX_SOURCES})
target_include_directories(demix_core PUBLIC src)
target_compile_options(demix_core PRIVATE -Wall -Wextra -Wpedantic)
target_compile_definitions(demix_core PUBLIC DEMIX_VERSION="${PROJECT_VERSION}")
target_link_libraries(demix_core PUBLIC fmt::fmt nlohmann_json::nlohmann_json PkgConfig::TOMLPP Eigen3::Eigen
                                        Threads::Threads)

# The command line: demix_main.cpp and one file per subcommand group.
file(GLOB DEMIX_APP_SOURCES CONFIGURE_DEPENDS src/apps/*.cpp)
add_executable(demix ${DEMIX_APP_SOURCES})
target_compile_definitions(demix PRIVATE DEMIX_SCRIPTS_DIR="${CMAKE_SOURCE_DIR}/scripts")
target_link_libraries(demix PRIVATE demix_core CLI11::CLI11)
set_target_properties(demix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

include(CTest)
if(BUILD_TESTING)
  add_subdirectory(tests)
endif()

# What a second core adds on this machine now (bench/compare.py prints it
# beside each 2-thread speed-up).
add_executable(demix_core_check bench/core_check.cpp)
target_link_libraries(demix_core_check PRIVATE Threads::Threads)
set_target_properties(demix_core_check PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)

# Inner-kernel benchmarks (Google Benchmark, Debian's libbenchmark-dev).
find_package(benchmark QUIET)
if(benchmark_FOUND)
  add_executable(demix_kernels_bench bench/kernels_bench.cpp)
  target_link_libraries(demix_kernels_bench PRIVATE demix_core benchmark::benchmark)
  set_target_properties(demix_kernels_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
  # The shape kernels (src/shape/): superquadric narrow phases against a sphere contact.
  add_executable(demix_shape_bench bench/shape_bench.cpp)
  target_link_libraries(demix_shape_bench PRIVATE demix_core benchmark::benchmark)
  set_target_properties(demix_shape_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()

# libFuzzer targets (clang++ only; scripts/fuzz_smoke.sh): see fuzz/CMakeLists.txt.
option(DEMIX_FUZZ "Build the libFuzzer targets in fuzz/ (needs clang++)" OFF)
if(DEMIX_FUZZ)
  include(fuzz/CMakeLists.txt)
endif()
