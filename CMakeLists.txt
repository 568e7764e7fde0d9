cmake_minimum_required(VERSION 3.25)
project(emadiag VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(EMADIAG_WERROR "Treat warnings as errors (on in CI)" OFF)
# Tests and benchmarks are emadiag's own: off when it is another project's subproject.
option(EMADIAG_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(EMADIAG_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(EMADIAG_FUZZ "Build the libFuzzer harnesses of tests/fuzz (clang; scripts/fuzz.sh)" OFF)
if(EMADIAG_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "EMADIAG_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=all -g)
  add_link_options(-fsanitize=address,undefined)
endif()
# AddressSanitizer and UndefinedBehaviorSanitizer on everything, tests included (scripts/sanitize.sh
# builds it into build-sanitize/ and runs the whole ctest suite; not part of CI: doc/performance.md
# has its times). Line tables only (-g1); GCC's flatten (an inlining hint of the identification's
# Jacobian passes) is off, as with the instrumentation it made that file take over 40 CPU minutes
# to compile. Any UB report is fatal, so a test cannot pass over it.
option(EMADIAG_SANITIZE "Build with -fsanitize=address,undefined (scripts/sanitize.sh)" OFF)
if(EMADIAG_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -O2 -g1)
  add_compile_definitions(EMADIAG_NO_FLATTEN)
  add_link_options(-fsanitize=address,undefined)
endif()

# The project's own warnings: linked PRIVATE by each of its targets, never a user's.
add_library(emadiag_warnings INTERFACE)
target_compile_options(emadiag_warnings INTERFACE -Wall -Wextra -Wpedantic)
if(EMADIAG_WERROR)
  target_compile_options(emadiag_warnings INTERFACE -Werror)
endif()

# emadiag is built where it runs (scripts/build.sh). Where the machine has AVX2 and FMA, Eigen's
# vectorized exp is 3x faster with them (the networks' transfer functions); off for a portable
# binary (-DEMADIAG_AVX2=OFF).
include(CheckCXXSourceRuns)
set(CMAKE_REQUIRED_FLAGS "-mavx2 -mfma")
check_cxx_source_runs("
  #include <immintrin.h>
  int main() {
    __m256d a = _mm256_set1_pd(1.0);
    a = _mm256_fmadd_pd(a, a, a);
    return _mm256_cvtsd_f64(a) == 2.0 ? 0 : 1;
  }" EMADIAG_MACHINE_HAS_AVX2)
unset(CMAKE_REQUIRED_FLAGS)
option(EMADIAG_AVX2 "Compile with -mavx2 -mfma (default: when this machine has them)"
       ${EMADIAG_MACHINE_HAS_AVX2})
# The instruction set, on emadiag's targets and on every target that links them (emadiag_lib
# carries it PUBLIC): Eigen's fixed-size types are aligned to 32 bytes with AVX and to 16 without,
# so code that shares them must be compiled alike. Not a global flag: a project that adds emadiag
# gets it through the targets it links.
add_library(emadiag_isa INTERFACE)
if(EMADIAG_AVX2)
  target_compile_options(emadiag_isa INTERFACE -mavx2 -mfma)
endif()
target_link_libraries(emadiag_warnings INTERFACE emadiag_isa)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fmt REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(Threads REQUIRED)

# Dependencies point one way: lib <- datasets, observers, estimation, classifier <- apps.
add_subdirectory(lib)
add_subdirectory(datasets)
add_subdirectory(observers)
add_subdirectory(estimation)
add_subdirectory(classifier)
add_subdirectory(study)
add_subdirectory(workbench)
add_subdirectory(apps)
if(EMADIAG_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
include(cmake/package.cmake)

if(EMADIAG_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(EMADIAG_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(tests/bench)
endif()
